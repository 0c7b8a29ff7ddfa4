"""The lifecycle's parts on their own: the take-off segment, the cable and link
monitors on given measurements, the event log as a killed run leaves it."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from gcs.link import Measurements
from gcs.runner.events import EventLog
from gcs.runner.fly_monitors import FlyMonitor, FlyMonitorSettings
from gcs.runner.takeoff import AnchoredTrajectory, TakeoffParams
from gcs.trajectory import Circle


def test_takeoff_segment_starts_at_rest_and_joins_the_reference_c5() -> None:
    ref = Circle(radius=1.5, angular_rate=0.5, center=np.array([0.0, 0.0, -3.0]))
    x0 = np.array([0.5, 1.0, 0.0])
    a = AnchoredTrajectory(ref, x0, TakeoffParams(max_speed=1.5))
    T = a.takeoff_s
    start = a.jet(0.0)
    assert np.allclose(start[0], x0) and np.allclose(start[1:], 0.0)
    assert np.allclose(a.jet(T - 1e-9), ref.jet(0.0), atol=1e-6)  # position .. 5th derivative
    assert np.allclose(a.jet(T + 2.0), ref.jet(2.0))
    ts = np.linspace(0.0, T, 400)
    speeds = [np.linalg.norm(a.jet(t)[1]) for t in ts]
    assert max(speeds) <= 1.5 + 1e-9
    # the shortest segment that keeps the bound: one growth step shorter breaks it
    shorter = AnchoredTrajectory(ref, x0, TakeoffParams(max_speed=1.5, min_duration_s=T / 1.25,
                                                        growth=1.25, max_duration_s=T / 1.25))
    assert max(np.linalg.norm(shorter.jet(t)[1]) for t in np.linspace(0, T / 1.25, 400)) > 1.5
    assert a.duration == math.inf


def _meas(x_l, x_Q, ages=None) -> Measurements:
    n = len(x_Q)
    return Measurements(0.0, np.tile([1.0, 0, 0, 0], (n, 1)), np.zeros((n, 3)), np.array(x_Q),
                        np.zeros((n, 3)), np.array(x_l), np.zeros(3), None,
                        ages or {"load": 0.0, "a.position": 0.0, "b.position": 0.0})


def test_slack_cable_by_length_on_fresh_data_and_by_tension_both_sustained() -> None:
    mon = FlyMonitor(FlyMonitorSettings(cable_lengths=(1.0, 1.0), min_tension_n=0.5,
                                        slack_time_s=0.2, gap_s=0.05), EventLog())
    names = ["a", "b"]
    taut = _meas([0, 0, 0], [[0, 0, -1.0], [0, 0.6, -0.8]])
    assert mon.check_cables(0.0, taut, np.array([5.0, 5.0]), names) is None
    slack = _meas([0, 0, 0], [[0, 0, -1.0], [0, 0.5, -0.7]])  # 0.86 m apart on a 1 m cable
    assert mon.check_cables(0.0, slack, None, names) is None  # not yet sustained
    assert mon.check_cables(0.1, slack, None, names) is None
    msg = mon.check_cables(0.21, slack, None, names)
    assert msg.startswith("cable 1: slack (vehicle-load distance 0.860 m, cable 1 m)"), msg
    # a vehicle climbing at 3 m/s, sampled 20 ms before the load: 6 cm short as
    # received, taut once both are brought to the same instant
    mon = FlyMonitor(FlyMonitorSettings(cable_lengths=(1.0,), slack_length_ratio=0.97,
                                        slack_time_s=0.0, gap_s=0.05), EventLog())
    lagging = Measurements(0.0, np.array([[1.0, 0, 0, 0]]), np.zeros((1, 3)),
                           np.array([[0.0, 0.0, -0.94]]), np.array([[0.0, 0.0, -3.0]]),
                           np.zeros(3), np.zeros(3), None,
                           {"load": 0.0, "a.position": 0.02})
    assert mon.check_cables(0.0, lagging, None, ["a"]) is None
    stale = Measurements(0.0, np.array([[1.0, 0, 0, 0]]), np.zeros((1, 3)),
                         np.array([[0.0, 0.0, -0.7]]), np.zeros((1, 3)), np.zeros(3),
                         np.zeros(3), None, {"load": 0.0, "a.position": 0.3})
    assert mon.check_cables(0.0, stale, None, ["a"]) is None  # the link monitor's job
    mon = FlyMonitor(FlyMonitorSettings(cable_lengths=(1.0, 1.0), min_tension_n=0.5,
                                        slack_time_s=0.2, gap_s=0.05), EventLog())
    low = np.array([5.0, 0.1])
    assert mon.check_cables(1.0, taut, low, names) is None
    assert mon.check_cables(1.1, taut, np.array([5.0, 5.0]), names) is None  # recovered
    assert mon.check_cables(1.2, taut, low, names) is None
    assert mon.check_cables(1.39, taut, low, names) is None
    assert "cable 1: estimated tension 0.100 N" in mon.check_cables(1.41, taut, low, names)


def test_gaps_are_counted_once_per_episode_and_the_log_survives_a_kill(tmp_path) -> None:
    path = tmp_path / "events.jsonl"
    log = EventLog(path)
    mon = FlyMonitor(FlyMonitorSettings(gap_s=0.05), log)
    for t, age in [(0.0, 0.0), (0.1, 0.08), (0.2, 0.18), (0.3, 0.0), (0.4, 0.1)]:
        mon.observe(t, _meas([0, 0, 0], [[0, 0, -1.0]], {"load": age}))
    mon.finish(0.5)
    assert mon.gaps == 2
    # not closed (a killed process): every line is already on disk and parses
    events = [json.loads(x) for x in path.read_text().splitlines()]
    assert [e["event"] for e in events] == ["telemetry_gap", "telemetry_gap"]
    assert events[0]["duration_s"] == pytest.approx(0.28, abs=1e-6)
    assert events[1].get("open") is True


def test_a_vehicle_on_the_ground_is_anchored_once_its_estimate_is_at_rest() -> None:
    """PX4 SIH just booted: its EKF reports the standing vehicle rising at 1.5 m/s, a
    metre up, for a second or two; anchoring the take-off there flew into the fence."""
    from types import SimpleNamespace

    from gcs.runner.lifecycle_types import FlyPlan
    from gcs.runner.phases import _standing_still

    run = SimpleNamespace(plan=FlyPlan(mission="m", n=1, has_load=False, duration_s=1.0,
                                       control_period_s=0.01), still_since={})

    def at(vz: float) -> Measurements:
        return Measurements(0.0, np.array([[1.0, 0, 0, 0]]), np.zeros((1, 3)),
                            np.zeros((1, 3)), np.array([[0.0, 0.0, vz]]))

    assert not _standing_still(run, at(-1.5), 0.0, 0)
    assert not _standing_still(run, at(-0.1), 0.5, 0)  # at rest from 0.5 s on
    assert not _standing_still(run, at(0.05), 1.4, 0)
    assert _standing_still(run, at(0.0), 1.5, 0)  # a second at rest
    assert not _standing_still(run, at(0.5), 1.6, 0)  # moved again: start over
    assert not _standing_still(run, at(0.0), 2.0, 0)


def test_missing_heartbeats_end_the_flight_later_while_telemetry_still_flows(tmp_path
                                                                             ) -> None:
    """On a 10 % lossy link three 1 Hz heartbeats in a row go missing every few minutes
    of flight; a vehicle whose 50 Hz telemetry still arrives is not lost until twice
    the heartbeat timeout. Silent in every way, it is lost at the timeout."""
    mon = FlyMonitor(FlyMonitorSettings(telemetry_timeout_s=0.5, heartbeat_timeout_s=3.0),
                     EventLog(tmp_path / "e"))

    def link(hb_age: float):
        class _V:
            name = "a"

            @staticmethod
            def heartbeat_age(_now: float) -> float:
                return hb_age

        class _L:
            vehicles = [_V()]

        return _L()

    def meas(age: float) -> Measurements:
        return Measurements(10.0, np.tile([1.0, 0, 0, 0], (1, 1)), np.zeros((1, 3)),
                            np.zeros((1, 3)), np.zeros((1, 3)), None, None, None,
                            {"a.attitude": age, "a.position": age})

    assert mon.check_link(10.0, meas(0.02), link(4.0)) is None
    late = mon.check_link(10.0, meas(0.02), link(6.5))
    assert "heartbeat lost (last one 6.50 s ago, its telemetry still arriving" in late
    silent = mon.check_link(10.0, meas(3.5), link(3.5))
    assert "heartbeat lost (last one 3.50 s ago, limit 3 s)" in silent
