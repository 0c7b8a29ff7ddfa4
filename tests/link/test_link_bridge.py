"""The link against the real emulated autopilots of ``sim_bridge`` (real time, loopback)."""

from __future__ import annotations

import time

import numpy as np
import pytest
from link_px4_peer import pump_until
from support.blocking import BlockingLink
from support.ports import free_port_bases, free_udp_port

from gcs.link import LinkConfig, LoadTrackerEndpoint, VehicleEndpoint

bridge_mod = pytest.importorskip("sim_bridge.bridge")
presets = pytest.importorskip("sim_bridge.runtime.presets")


def _ports(n: int) -> list[int]:
    return [free_udp_port() for _ in range(n)]


@pytest.fixture
def two_on_ground():
    # PX4 convention: vehicle i binds port_base + i and sends to remote_base + i
    base = free_port_bases(1, span=4)[0]
    setup = presets.ground_vehicles(2, port_base=base + 2, remote_base=base)
    bridge = bridge_mod.Bridge(*setup.args(), clock_mode=bridge_mod.REALTIME).start()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{base}"),
                                           VehicleEndpoint(f"udpin://:{base + 1}")),
                                 telemetry_timeout_s=0.3))
    yield bridge, link
    link.close()
    bridge.stop()


def test_bridge_two_vehicles_discovered_and_streams_raised(two_on_ground) -> None:
    _, link = two_on_ground
    report = link.connect(timeout_s=5.0)
    assert report.ok, str(report)
    assert [v.sysid for v in report.vehicles] == [1, 2]
    assert all(v.mode == "AUTO.LOITER" and v.armed is False for v in report.vehicles)
    assert all(v.autopilot.flight_sw == "1.16.0" for v in report.vehicles)
    assert all(r.accepted for v in report.vehicles for r in v.setup), str(report)
    assert pump_until(link, lambda: link.snapshot().ok, 2.0)
    m = link.snapshot()
    assert np.allclose(m.x_Q[:, :2], [[0.0, 0.0], [0.0, 2.0]], atol=0.05)
    # ATTITUDE_QUATERNION raised to 100 Hz: count over half a second
    n0 = link.vehicles[0].telemetry.counts.get("ATTITUDE_QUATERNION", 0)
    t0 = time.monotonic()
    pump_until(link, lambda: False, 0.5)
    rate = (link.vehicles[0].telemetry.counts["ATTITUDE_QUATERNION"] - n0) / (
        time.monotonic() - t0)
    assert rate > 70.0, rate


def test_bridge_arm_refused_without_stream_then_offboard_flight_starts(two_on_ground) -> None:
    _, link = two_on_ground
    assert link.connect(timeout_s=5.0).ok
    assert link.set_mode(0, "OFFBOARD").accepted
    refused = link.arm(0)
    assert refused.result_name == "TEMPORARILY_REJECTED"
    assert "Arming denied" in refused.reason, str(refused)

    def stream() -> None:
        link.send_rates_thrust(0, (0.0, 0.0, 0.0), 0.3)

    pump_until(link, lambda: False, 0.5, each=stream)  # a fresh offboard keep-alive
    res = link.arm(0, while_waiting=stream)
    assert res.accepted, str(res)
    assert link.wait_armed(0, True, 2.5, while_waiting=stream)
    assert link.wait_mode(0, "offboard", 0.5, while_waiting=stream)
    assert not link.wait_mode(1, "OFFBOARD", 0.3)  # vehicle 1 stays in AUTO.LOITER
    assert link.vehicles[1].armed is False  # the other vehicle was not touched


def test_bridge_silent_vehicle_is_detected_stale(two_on_ground) -> None:
    bridge, link = two_on_ground
    assert link.connect(timeout_s=5.0).ok
    assert pump_until(link, lambda: link.snapshot().ok, 2.0)
    ep = bridge.runtime.endpoints.vehicles[1][0]
    ep.send = lambda msgs: None  # vehicle 1's socket stops sending (the peer, not the link)
    both = {"vehicle 1.attitude", "vehicle 1.position"}
    assert pump_until(link, lambda: set(link.snapshot().stale) >= both, 1.5)
    m = link.snapshot()
    assert set(m.stale) == both, m.stale  # vehicle 0 still fresh
    assert m.ages["vehicle 1.position"] > 0.3 > m.ages["vehicle 0.position"]


def test_bridge_load_tracker_shares_vehicle_0_port_and_cables_match() -> None:
    base = free_port_bases(1, span=6)[0]
    mocap = free_udp_port()
    setup = presets.carrying_formation(3, port_base=base + 3, remote_base=base, mocap_port=mocap,
                                       tilt_deg=30.0)
    bridge = bridge_mod.Bridge(*setup.args(), clock_mode=bridge_mod.REALTIME).start()
    url = f"udpin://:{base}"
    link = BlockingLink(LinkConfig(
        vehicles=tuple(VehicleEndpoint(f"udpin://:{base + i}") for i in range(3)),
        load_tracker=LoadTrackerEndpoint(url), telemetry_rates_hz={}))
    try:
        report = link.connect(timeout_s=5.0)
        assert report.ok, str(report)
        assert pump_until(link, lambda: link.snapshot().ok, 2.0)
        m = link.snapshot()
        tilt = np.deg2rad(30.0)
        az = 2 * np.pi * np.arange(3) / 3
        q_expected = np.column_stack([-np.sin(tilt) * np.cos(az), -np.sin(tilt) * np.sin(az),
                                      np.full(3, np.cos(tilt))])
        state = m.controller_state()
        assert np.allclose(state.q, q_expected, atol=0.02), state.q
        assert np.allclose(np.linalg.norm(m.x_l - m.x_Q, axis=1), 1.0, atol=0.02)
        assert np.all(np.abs(state.dq) < 0.2)
        assert link.load.found and link.load.rejected == 0
    finally:
        link.close()
        bridge.stop()


def test_bridge_signed_link() -> None:
    key = bytes(range(1, 33))
    base = free_port_bases(1, span=6)[0]
    setup = presets.ground_vehicles(1, port_base=base + 1, remote_base=base, signing_key=key)
    bridge = bridge_mod.Bridge(*setup.args(), clock_mode=bridge_mod.REALTIME).start()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{base}"),),
                                 signing_key=key))
    try:
        report = link.connect(timeout_s=5.0)
        assert report.ok and all(r.accepted for r in report.vehicles[0].setup), str(report)
        assert link.set_mode(0, "OFFBOARD").accepted
        assert pump_until(link, lambda: link.vehicles[0].mode == "OFFBOARD", 2.5)
        assert link.vehicles[0].telemetry.position is not None
    finally:
        link.close()
        bridge.stop()
