"""flight.tlog (both directions, readable by pymavlink and mavlogdump.py) and MAVLink 2
signing against a peer holding the same key."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from link_px4_peer import Px4Peer
from pymavlink import mavutil
from support.blocking import BlockingLink
from support.ports import free_udp_port

from gcs.link import GroundLink, LinkConfig, VehicleEndpoint

KEY = bytes(range(32))


def _fly_a_little(link: GroundLink, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        link.send_rates_thrust(0, (0.0, 0.0, 0.1), 0.4)
        link.poll()
        link.wait_readable(0.01)


def test_tlog_holds_every_frame_in_and_out_and_reads_back(tmp_path: Path) -> None:
    g = free_udp_port()
    peer = Px4Peer(1, 0, g, telemetry_hz=50).start()
    tlog = tmp_path / "run" / "flight.tlog"
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g}"),),
                                 telemetry_rates_hz={}, tlog_path=tlog))
    try:
        assert link.connect(timeout_s=3.0).ok
        _fly_a_little(link, 0.3)
        assert link.set_mode(0, "OFFBOARD").accepted
        size_before_close = tlog.stat().st_size  # flushed as written
    finally:
        link.close()
        peer.stop()
    assert size_before_close == tlog.stat().st_size > 0
    log = mavutil.mavlink_connection(str(tlog))
    seen: dict[tuple[int, str], int] = {}
    stamps = []
    while (m := log.recv_match()) is not None:
        assert m.get_type() != "BAD_DATA"
        key = (m.get_srcSystem(), m.get_type())
        seen[key] = seen.get(key, 0) + 1
        stamps.append(m._timestamp)
    for key in [(255, "HEARTBEAT"), (255, "SET_ATTITUDE_TARGET"), (255, "COMMAND_LONG"),
                (1, "HEARTBEAT"), (1, "COMMAND_ACK"), (1, "AUTOPILOT_VERSION"),
                (1, "LOCAL_POSITION_NED")]:
        assert seen.get(key, 0) > 0, key
    assert seen[(1, "COMMAND_ACK")] >= 3  # AUTOPILOT_VERSION request + DO_SET_MODE twice
    assert abs(stamps[0] - time.time()) < 60 and stamps == sorted(stamps)
    out = subprocess.run([sys.executable, str(Path(sys.executable).parent / "mavlogdump.py"),
                          "--types", "COMMAND_ACK", str(tlog)], capture_output=True, text=True,
                         timeout=60, env={**os.environ, "MAVLINK20": "1"})
    assert out.returncode == 0 and out.stdout.count("COMMAND_ACK") >= 3


def test_signed_link_talks_to_a_keyed_peer_and_drops_unsigned_telemetry(tmp_path: Path) -> None:
    g1, g2 = free_udp_port(), free_udp_port()
    keyed = Px4Peer(1, 0, g1, telemetry_hz=50, signing_key=KEY).start()
    plain = Px4Peer(2, 0, g2, telemetry_hz=50).start()
    tlog = tmp_path / "flight.tlog"
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g1}"),
                                           VehicleEndpoint(f"udpin://:{g2}")),
                                 telemetry_rates_hz={}, request_autopilot_version=False,
                                 signing_key=KEY, tlog_path=tlog))
    try:
        report = link.connect(timeout_s=3.0)
        assert report.ok  # unsigned HEARTBEATs are allowed, as PX4 allows them
        _fly_a_little(link, 0.3)
        assert link.set_mode(0, "POSCTL").accepted
        assert keyed.setpoints > 0 and keyed.unsigned_rejected == 0
        assert link.vehicles[0].telemetry.position is not None
        # the unkeyed vehicle's unsigned telemetry is refused
        assert link.vehicles[1].telemetry.position is None
        assert link.channels[next(k for k in link.channels if str(g2) in k)].bad_frames > 0
    finally:
        link.close()
        keyed.stop()
        plain.stop()
    with open(tlog, "rb") as f:
        data = f.read()
    # our frames carry the signed flag (incompat_flags bit 0) after the 8-byte stamp
    log = mavutil.mavlink_connection(str(tlog))
    ours = 0
    while (m := log.recv_match()) is not None:
        if m.get_srcSystem() == 255:
            ours += 1
            assert m.get_msgbuf()[2] & 0x01
    assert ours > 5 and len(data) > 0


def test_signing_timestamps_are_monotonic_and_follow_calendar_time() -> None:
    import socket

    from gcs.link import ManualClock

    vehicle = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    vehicle.bind(("127.0.0.1", 0))
    vehicle.settimeout(2.0)
    unix = ManualClock(1.8e9)
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(
        f"udpout://127.0.0.1:{vehicle.getsockname()[1]}", sysid=1),), signing_key=KEY),
        unix_clock=unix)

    def stamp() -> int:
        data = vehicle.recv(4096)
        assert data[2] & 0x01  # signed
        return int.from_bytes(data[-12:-6], "little")

    try:
        link.open()  # sends a heartbeat
        first = stamp()
        assert first == int((1.8e9 - 1420070400) * 100_000)
        link.send_rates_thrust(0, (0, 0, 0), 0.1)
        assert stamp() == first + 1  # same calendar time: one tick later
        unix.advance(100.0)
        link.send_rates_thrust(0, (0, 0, 0), 0.1)
        assert stamp() == first + 100 * 100_000  # caught up with calendar time
    finally:
        link.close()
        vehicle.close()
