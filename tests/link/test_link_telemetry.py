"""Telemetry into the controller's measurements: values, frames, cables, staleness."""

from __future__ import annotations

import math
import time

import numpy as np
from link_px4_peer import Px4Peer, TrackerPeer, pump_until
from pymavlink.dialects.v20 import common as mavlink
from support.blocking import BlockingLink
from support.ports import free_udp_port

from gcs.link import LinkConfig, LoadTrackerEndpoint, VehicleEndpoint


def test_snapshot_gives_vehicles_load_and_cables_in_one_frame() -> None:
    g0, g1, gt = free_udp_port(), free_udp_port(), free_udp_port()
    yaw = 0.3
    quat = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
    p0 = Px4Peer(1, 0, g0, telemetry_hz=50, position=(0.5, 0.0, -1.0), velocity=(0.2, 0, 0),
                 quat=quat, omega=(0.01, 0.02, 0.03)).start()
    p1 = Px4Peer(2, 0, g1, telemetry_hz=50, position=(0.0, 0.0, -1.0)).start()
    tracker = TrackerPeer(gt, x=(0.0, 0.0, 0.0), v=(0.0, 0.0, 0.1)).start()
    cfg = LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g0}"),
                               # this vehicle's local origin is 1 m west of the tracker's
                               VehicleEndpoint(f"udpin://:{g1}", local_origin_ned=(0, -1.0, 0))),
                     load_tracker=LoadTrackerEndpoint(f"udpin://:{gt}"),
                     telemetry_rates_hz={}, request_autopilot_version=False)
    link = BlockingLink(cfg)
    try:
        report = link.connect(timeout_s=3.0)
        assert report.ok, str(report)
        assert pump_until(link, lambda: link.snapshot().ok)
        m = link.snapshot()
        assert np.allclose(m.quat[0], quat) and np.allclose(m.omega[0], [0.01, 0.02, 0.03])
        assert np.allclose(m.x_Q, [[0.5, 0.0, -1.0], [0.0, -1.0, -1.0]])
        assert np.allclose(m.v_Q[0], [0.2, 0, 0]) and np.allclose(m.x_l, 0.0)
        assert set(m.ages) == {"vehicle 0.attitude", "vehicle 0.position", "vehicle 1.attitude",
                               "vehicle 1.position", "load"}
        state = m.controller_state()
        rel = m.x_l - m.x_Q
        assert np.allclose(state.q, rel / np.linalg.norm(rel, axis=1)[:, None])
        # dq: relative velocity over distance, projected on the tangent plane
        d0 = np.linalg.norm(rel[0])
        dr = (m.v_l - m.v_Q[0]) / d0
        assert np.allclose(state.dq[0], dr - (dr @ state.q[0]) * state.q[0])
        assert state.n == 2 and state.has_load
        assert np.allclose(state.R[0][:, 0], [math.cos(yaw), math.sin(yaw), 0.0])
    finally:
        link.close()
        for p in (p0, p1, tracker):
            p.stop()


def test_a_silent_vehicle_goes_stale_and_comes_back() -> None:
    g0, g1 = free_udp_port(), free_udp_port()
    p0, p1 = Px4Peer(1, 0, g0, telemetry_hz=50).start(), Px4Peer(2, 0, g1, telemetry_hz=50).start()
    cfg = LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g0}"), VehicleEndpoint(
        f"udpin://:{g1}")), telemetry_rates_hz={}, request_autopilot_version=False,
        telemetry_timeout_s=0.2)
    link = BlockingLink(cfg)
    try:
        assert link.connect(timeout_s=3.0).ok
        assert pump_until(link, lambda: link.snapshot().ok)
        p1.silent = True
        assert pump_until(link, lambda: not link.snapshot().ok, timeout_s=1.0)
        m = link.snapshot()
        assert set(m.stale) == {"vehicle 1.attitude", "vehicle 1.position"}
        assert m.ages["vehicle 1.position"] > 0.2 and m.ages["vehicle 0.position"] < 0.2
        p1.silent = False
        assert pump_until(link, lambda: link.snapshot().ok, timeout_s=1.0)
    finally:
        link.close()
        p0.stop()
        p1.stop()


def test_tracker_rejects_non_mocap_odometry_and_is_stale_without_it() -> None:
    g, gt = free_udp_port(), free_udp_port()
    peer = Px4Peer(1, 0, g, telemetry_hz=50).start()
    tracker = TrackerPeer(gt, estimator=mavlink.MAV_ESTIMATOR_TYPE_VIO).start()
    cfg = LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g}"),),
                     load_tracker=LoadTrackerEndpoint(f"udpin://:{gt}"),
                     telemetry_rates_hz={}, request_autopilot_version=False)
    link = BlockingLink(cfg)
    try:
        assert link.connect(timeout_s=3.0).ok  # its heartbeat/odometry was heard
        assert pump_until(link, lambda: link.load.rejected > 5)
        m = link.snapshot()
        assert "load" in m.stale and m.x_l is None and math.isinf(m.ages["load"])
        assert "MOCAP" in link.load.last_problem
    finally:
        link.close()
        peer.stop()
        tracker.stop()


def test_staleness_follows_the_given_clock_not_the_wall() -> None:
    from gcs.link import ManualClock

    g = free_udp_port()
    peer = Px4Peer(1, 0, g, telemetry_hz=50).start()
    clock = ManualClock(100.0)
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g}"),),
                                 telemetry_rates_hz={}, request_autopilot_version=False,
                                 telemetry_timeout_s=0.5), clock=clock)
    try:
        link.open()
        assert pump_until(link, lambda: link.vehicles[0].telemetry.position is not None)
        peer.silent = True
        time.sleep(0.05)
        link.poll()  # drain what was in flight
        assert link.snapshot().ok  # wall time passed, the given clock did not
        clock.advance(0.6)
        m = link.snapshot()
        assert not m.ok and abs(m.ages["vehicle 0.position"] - 0.6) < 1e-9
        assert link.lost() == []  # heartbeat timeout is 3 s
        clock.advance(3.0)
        assert link.lost() == ["vehicle 0"]
    finally:
        link.close()
        peer.stop()
