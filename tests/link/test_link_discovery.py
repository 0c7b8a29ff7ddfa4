"""Discovery over real loopback UDP against scripted PX4-like peers."""

from __future__ import annotations

import time

import pytest
from link_px4_peer import Px4Peer
from pymavlink.dialects.v20 import common as mavlink
from support.blocking import BlockingLink
from support.ports import free_udp_port

from gcs.link import GroundLink, LinkConfig, LinkError, VehicleEndpoint


def _link(*vehicles: VehicleEndpoint, **kw) -> GroundLink:
    return BlockingLink(LinkConfig(vehicles=vehicles, **kw))


def test_two_vehicles_on_their_own_ports_are_discovered_and_set_up() -> None:
    g0, g1 = free_udp_port(), free_udp_port()
    peers = [Px4Peer(1, 0, g0, telemetry_hz=20).start(), Px4Peer(2, 0, g1, telemetry_hz=20).start()]
    link = _link(VehicleEndpoint(f"udpin://127.0.0.1:{g0}"), VehicleEndpoint(f"udpin://:{g1}"),
                 telemetry_rates_hz={"ATTITUDE_QUATERNION": 100.0, "HEARTBEAT": 2.0})
    try:
        report = link.connect(timeout_s=3.0)
        assert report.ok, str(report)
        assert [v.sysid for v in report.vehicles] == [1, 2]
        for v in report.vehicles:
            assert v.mode == "AUTO.LOITER" and v.armed is False
            assert v.autopilot is not None and v.autopilot.flight_sw == "1.16.0"
            assert v.autopilot.has(mavlink.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET)
        # the rate request reached each peer; HEARTBEAT's is refused, as PX4 does
        assert all(abs(p.telemetry_period - 0.01) < 1e-9 for p in peers)
        refused = [r for v in report.vehicles for r in v.setup if not r.accepted]
        assert [(r.command, r.result_name) for r in refused] == [
            (mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, "FAILED")] * 2
        assert any("FAILED" in p for p in report.problems)
    finally:
        link.close()
        for p in peers:
            p.stop()


def test_a_vehicle_that_never_appears_is_named() -> None:
    g0, g1 = free_udp_port(), free_udp_port()
    peer = Px4Peer(1, 0, g0).start()
    link = _link(VehicleEndpoint(f"udpin://:{g0}", name="left"),
                 VehicleEndpoint(f"udpin://:{g1}", sysid=2, name="right"))
    try:
        t0 = time.monotonic()
        report = link.connect(timeout_s=1.5)  # > the 1 s heartbeat period
        assert 1.4 < time.monotonic() - t0 < 3.5
        assert not report.ok and report.missing == ["right"]
        assert any(p.startswith(f"right (udpin://:{g1}, sysid 2) sent no HEARTBEAT")
                   for p in report.problems)
        with pytest.raises(LinkError, match="right"):
            report.raise_for_missing()
        assert report.vehicles[0].found and report.vehicles[0].sysid == 1
        assert report.unknown == ()  # telemetry before its heartbeat is not "unknown"
    finally:
        link.close()
        peer.stop()


def test_several_vehicles_on_one_port_are_told_apart_by_sysid() -> None:
    g = free_udp_port()
    peers = [Px4Peer(s, 0, g, telemetry_hz=20, position=(float(s), 0.0, -1.0)).start()
             for s in (3, 2)]
    link = _link(VehicleEndpoint(f"udpin://:{g}", sysid=2), VehicleEndpoint(f"udpin://:{g}",
                                                                            sysid=3),
                 telemetry_rates_hz={})
    try:
        report = link.connect(timeout_s=3.0)
        assert report.ok, str(report)
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            link.poll()
            if all(v.telemetry.position is not None for v in link.vehicles):
                break
            link.wait_readable(0.01)
        assert [v.telemetry.position.x[0] for v in link.vehicles] == [2.0, 3.0]
        # a command to one reaches only that one, at the address it spoke from
        res = link.set_mode(1, "POSCTL")
        assert res.accepted and peers[0].custom_mode == 3 << 16
        assert peers[1].custom_mode != 3 << 16 and not peers[1].commands[2:]
    finally:
        link.close()
        for p in peers:
            p.stop()


def test_udpout_reaches_a_peer_that_waits_to_be_spoken_to() -> None:
    port = free_udp_port()
    peer = Px4Peer(1, port, None).start()  # knows no GCS: answers whoever speaks first
    link = _link(VehicleEndpoint(f"udpout://127.0.0.1:{port}"), telemetry_rates_hz={})
    try:
        report = link.connect(timeout_s=3.0)
        assert report.ok and report.vehicles[0].sysid == 1
        assert peer.locked is not None and peer.locked[0] == "127.0.0.1"
    finally:
        link.close()
        peer.stop()


def test_port_in_use_is_a_link_error() -> None:
    g = free_udp_port()
    first = _link(VehicleEndpoint(f"udpin://:{g}"))
    first.open()
    try:
        with pytest.raises(LinkError, match=f"cannot listen on udpin://127.0.0.1:{g}"):
            _link(VehicleEndpoint(f"udpin://:{g}")).open()
    finally:
        first.close()


def test_px4_messages_outside_the_dialect_are_logged_not_taken_for_a_system(tmp_path) -> None:
    import socket
    import struct

    g = free_udp_port()
    peer = Px4Peer(1, 0, g).start()
    link = _link(VehicleEndpoint(f"udpin://:{g}"), telemetry_rates_hz={},
                 request_autopilot_version=False, tlog_path=tmp_path / "f.tlog")
    try:
        assert link.connect(timeout_s=3.0).ok
        # EVENT (410) as PX4 sends it: unknown to the common dialect
        frame = struct.pack("<BBBBBBBHB", 0xFD, 4, 0, 0, 9, 1, 1, 410, 0) + b"abcd\x00\x00"
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.sendto(frame, ("127.0.0.1", g))
        s.close()
        end = time.monotonic() + 2.0
        ch = link.vehicles[0].channel
        while not ch.unknown_ids and time.monotonic() < end:
            link.poll()
            link.wait_readable(0.01)
        assert ch.unknown_ids == {410: 1}
        assert link.unknown_sources() == [] and 0 not in ch.peer_of
    finally:
        link.close()
        peer.stop()
    assert (tmp_path / "f.tlog").read_bytes().count(b"abcd") == 1
