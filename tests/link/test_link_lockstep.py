"""The ground side of the lockstep protocol (docs/bridge.md) against the real bridge,
and against a peer that does not speak it."""

from __future__ import annotations

import time

import pytest
from link_px4_peer import Px4Peer
from support.blocking import BlockingLink
from support.lockstep_client import Lockstep, LockstepClock, LockstepSettings
from support.ports import free_udp_port

from gcs.link import LinkConfig, LoadTrackerEndpoint, VehicleEndpoint

bridge_mod = pytest.importorskip("sim_bridge.bridge")
presets = pytest.importorskip("sim_bridge.runtime.presets")


def _base(n: int) -> int:
    while True:
        b = free_udp_port()
        if b < 65000 - 2 * n:
            return b


@pytest.fixture
def lockstep_pair():
    base = _base(2)
    setup = presets.ground_vehicles(2, port_base=base + 2, remote_base=base)
    bridge = bridge_mod.Bridge(*setup.args(), clock_mode=bridge_mod.LOCKSTEP).start()
    clock = LockstepClock()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{base}"),
                                           VehicleEndpoint(f"udpin://:{base + 1}")),
                                 telemetry_rates_hz={"LOCAL_POSITION_NED": 100.0,
                                                     "ATTITUDE_QUATERNION": 100.0},
                                 telemetry_timeout_s=0.05), clock=clock)
    ls = Lockstep(link, clock)
    yield bridge, link, ls, clock
    link.close()
    bridge.stop()


def test_steps_advance_simulated_time_by_exactly_one_period(lockstep_pair) -> None:
    _, link, ls, clock = lockstep_pair
    report = link.connect(timeout_s=5.0)
    assert report.ok, str(report)
    assert all(r.accepted for r in ls.enable())
    times = []
    for _ in range(50):
        link.send_rates_thrust(0, (0.0, 0.0, 0.0), 0.0)  # vehicle 0 ticked by a setpoint
        r = ls.step()  # vehicle 1 by a step command
        assert r.ok, r
        times.append(r.t)
    steps = [round(b - a, 6) for a, b in zip(times, times[1:], strict=False)]
    assert set(steps) == {0.01}
    assert clock.now() == times[-1]
    m = link.snapshot()
    assert m.ok, m.ages  # telemetry at 100 Hz of simulated time: fresh at every step
    pos = link.vehicles[1].telemetry.position
    assert abs(pos.t_source - clock.now()) <= 0.0101  # the state at the marker's time


def test_offboard_loss_failsafe_after_exactly_com_of_loss_t_of_simulated_time(
        lockstep_pair) -> None:
    _, link, ls, clock = lockstep_pair
    assert link.connect(timeout_s=5.0).ok
    assert link.set_mode(0, "OFFBOARD").accepted

    def stream() -> None:  # setpoints to both vehicles are the ticks of a step
        link.send_rates_thrust(0, (0.0, 0.0, 0.0), 0.3)
        link.send_rates_thrust(1, (0.0, 0.0, 0.0), 0.0)

    t0 = clock.now()
    assert link.wait_until(lambda: clock.now() >= t0 + 0.3, 5.0, while_waiting=stream)
    assert link.vehicles[0].heartbeat.system_status == 3  # a fresh stream: ready to arm

    def stream_and_step() -> None:
        link.send_rates_thrust(0, (0.0, 0.0, 0.0), 0.55)
        link.send_rates_thrust(1, (0.0, 0.0, 0.0), 0.0)
        assert ls.step().ok

    for _ in range(30):
        stream_and_step()
    res = link.arm(0, while_waiting=stream_and_step)
    assert res.accepted, str(res)
    for _ in range(100):  # 1 s of simulated flight
        t_last = clock.now()  # the bridge receives these setpoints at this simulated time
        stream_and_step()
    assert link.vehicles[0].armed and link.vehicles[0].mode == "OFFBOARD"
    wall0 = time.monotonic()
    while clock.now() < t_last + 2.0:  # keep stepping, stop vehicle 0's stream
        link.send_rates_thrust(1, (0.0, 0.0, 0.0), 0.0)
        assert ls.step().ok
    failsafe = [s for s in link.vehicles[0].texts if s.text == "Failsafe activated"]
    assert failsafe, [s.text for s in link.vehicles[0].texts]
    # COM_OF_LOSS_T = 1.0 s of simulated time (+ at most one 10 ms control tick); a frame
    # is stamped with the step's start (the last marker), so it reads up to one step early
    assert 0.99 - 1e-9 <= failsafe[0].t - t_last <= 1.01 + 1e-9, failsafe[0].t - t_last
    assert link.vehicles[0].mode == "POSCTL"
    assert time.monotonic() - wall0 < 10.0


def test_tracker_frames_precede_the_markers() -> None:
    base = _base(3)
    mocap = free_udp_port()
    setup = presets.carrying_formation(2, port_base=base + 2, remote_base=base,
                                       mocap_port=mocap)
    bridge = bridge_mod.Bridge(*setup.args(), clock_mode=bridge_mod.LOCKSTEP).start()
    clock = LockstepClock()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{base}"),
                                           VehicleEndpoint(f"udpin://:{base + 1}")),
                                 load_tracker=LoadTrackerEndpoint(f"udpin://:{base}"),
                                 telemetry_rates_hz={}), clock=clock)
    ls = Lockstep(link, clock)
    try:
        assert not link.connect(timeout_s=1.5).ok  # time stands still: the tracker is silent
        report = ls.connect(timeout_s=5.0)  # steps until it speaks
        assert report.ok, str(report)
        assert 0.0 < clock.now() < 0.1
        for _ in range(20):
            r = ls.step()
            assert r.ok
            # the tracker samples at 100 Hz of simulated time: one per 10 ms step
            assert link.load.position is not None
            assert abs(link.load.position.t_source - r.t) <= 0.0101
    finally:
        link.close()
        bridge.stop()


def test_a_peer_without_lockstep_is_reported_not_waited_for_forever() -> None:
    g = free_udp_port()
    peer = Px4Peer(1, 0, g).start()
    clock = LockstepClock()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g}"),),
                                 telemetry_rates_hz={}, request_autopilot_version=False),
                      clock=clock)
    ls = Lockstep(link, clock, LockstepSettings(marker_timeout_s=0.3))
    try:
        assert link.connect(timeout_s=3.0).ok
        [res] = ls.enable()
        assert res.result_name == "UNSUPPORTED"  # as PX4 answers an unknown command
        assert ls.gated == {0}  # the bridge gates at start; nothing learned otherwise
        t0 = time.monotonic()
        r = ls.step()
        assert not r.ok and r.missing == ("vehicle 0",)
        assert 0.25 < time.monotonic() - t0 < 1.5
        assert clock.now() == 0.0
    finally:
        link.close()
        peer.stop()


def test_lockstep_resumes_after_the_bridge_fell_back_to_real_time() -> None:
    from dataclasses import replace

    from sim_bridge.runtime.config import LockstepConfig

    base = _base(2)
    setup = presets.ground_vehicles(1, port_base=base + 1, remote_base=base)
    setup.config = replace(setup.config, lockstep=LockstepConfig(client_timeout_s=0.5))
    bridge = bridge_mod.Bridge(*setup.args(), clock_mode=bridge_mod.LOCKSTEP).start()
    clock = LockstepClock()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{base}"),),
                                 telemetry_rates_hz={}), clock=clock)
    ls = Lockstep(link, clock, LockstepSettings(marker_timeout_s=0.3))
    try:
        assert ls.connect(timeout_s=5.0).ok
        for _ in range(5):
            link.send_rates_thrust(0, (0.0, 0.0, 0.0), 0.0)
            assert ls.step().ok
        t_paused = clock.now()
        time.sleep(0.8)  # longer than the bridge's client timeout: it runs in real time
        link.send_rates_thrust(0, (0.0, 0.0, 0.0), 0.0)
        r = ls.step()
        assert r.ok
        assert r.t > t_paused + 0.2  # real time ran meanwhile (after the 0.5 s timeout)
        for _ in range(5):  # and lockstep holds again: one period per step
            link.send_rates_thrust(0, (0.0, 0.0, 0.0), 0.0)
            t0 = clock.now()
            r = ls.step()
            assert r.ok and abs(r.t - t0 - 0.01) < 1e-9
    finally:
        link.close()
        bridge.stop()
