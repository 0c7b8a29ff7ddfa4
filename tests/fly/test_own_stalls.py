"""The ground station's own stalls (swapped out, suspended, a slow disk) are not its
vehicles going silent: frames are stamped as the link reads them, and a lockstep
clock jumps when the bridge ran on without it (``pacing.OwnStallWatch``)."""

from __future__ import annotations

import time

import numpy as np
from conftest import MISSIONS, fly_mission

from gcs.link import Measurements
from gcs.runner.events import EventLog
from gcs.runner.fly_monitors import FlyMonitor, FlyMonitorSettings
from gcs.runner.pacing import OwnStallWatch, PacingStats


def _stall_at(tau: float, seconds: float):
    done: list[float] = []

    def hook(runner) -> None:
        if not done and runner.t_engage is not None and runner.tau >= tau:
            done.append(runner.tau)
            time.sleep(seconds)

    return hook, done


class _Manual:
    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


def test_watch_records_a_stall_and_when_the_ground_station_looked_again() -> None:
    wall, clock, stats = _Manual(), _Manual(), PacingStats()
    watch = OwnStallWatch(0.25, wall, clock, stats)
    for _ in range(3):  # ordinary cycles: 10 ms of own work each
        watch.cycle_starts()
        wall.t += 0.001
        watch.cycle_ends()
        wall.t += 0.01
        clock.t += 0.01
    assert watch.resumed_at is None and stats.own_stalls == []
    wall.t += 7.0  # stopped for 7 s
    watch.cycle_starts()
    clock.t += 7.0  # a lockstep clock catching up on the bridge
    watch.cycle_ends()
    assert watch.resumed_at == clock.t
    assert stats.own_stalls == [(clock.t, 7.01)] or abs(stats.own_stalls[0][1] - 7.01) < 1e-9


def test_link_monitor_judges_silence_only_over_the_time_it_was_looking(tmp_path) -> None:
    mon = FlyMonitor(FlyMonitorSettings(telemetry_timeout_s=0.5), EventLog(tmp_path / "e"))
    m = Measurements(10.0, np.tile([1.0, 0, 0, 0], (1, 1)), np.zeros((1, 3)), np.zeros((1, 3)),
                     np.zeros((1, 3)), np.zeros(3), np.zeros(3), None,
                     {"load": 7.0, "a.attitude": 7.0, "a.position": 7.0})

    class _V:
        name = "a"

        @staticmethod
        def heartbeat_age(_now: float) -> float:
            return 7.0

    class _L:
        vehicles = [_V()]

    assert "heartbeat lost" in mon.check_link(10.0, m, _L())
    assert mon.check_link(10.0, m, _L(), looking_since=9.8) is None  # looked for 0.2 s only
    late = mon.check_link(10.0, m, _L(), looking_since=9.0)  # looked for 1 s: silent
    assert "telemetry lost (attitude 1.00 s old" in late and "load tracker" in late


def test_a_short_stall_in_lockstep_is_noted_and_the_flight_completes(tmp_path) -> None:
    hook, done = _stall_at(1.0, 1.5)
    out = fly_mission(MISSIONS / "paper-circle.yaml", tmp_path, duration_s=3.0, on_cycle=hook)
    assert done and out.result.completed, out.result.abort_reason
    stalls = out.events.of_kind("ground_station_stall")
    assert len(stalls) == 1 and 1.4 < stalls[0]["wall_s"] < 3.0
    # lockstep: a stall below the bridge's patience changes nothing of the flight, to
    # the last bit (tests/fly/test_lockstep_determinism.py)
    calm = fly_mission(MISSIONS / "paper-circle.yaml", tmp_path / "calm", duration_s=3.0)
    assert out.metrics["final_load_error_m"] == calm.metrics["final_load_error_m"]


def test_a_stall_past_the_bridges_patience_names_the_ground_station(tmp_path) -> None:
    """6 s without a step: the lockstep bridge runs on in real time (docs/bridge.md), so
    the vehicles' offboard failsafe fires; the abort must say whose stall it was, and
    no vehicle is reported silent."""
    hook, done = _stall_at(1.0, 6.5)
    out = fly_mission(MISSIONS / "paper-circle.yaml", tmp_path, duration_s=4.0, on_cycle=hook)
    r = out.result
    assert done and not r.completed
    assert "its own stall, not the vehicles'" in r.abort_reason, r.abort_reason
    assert "heartbeat lost" not in r.abort_reason and "telemetry lost" not in r.abort_reason
