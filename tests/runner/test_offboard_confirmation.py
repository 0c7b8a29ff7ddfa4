"""Leaving OFFBOARD, as the fly monitor judges it from the vehicles' heartbeats: one
heartbeat of the old mode just after the switch is PX4's status lagging its ACK (seen
on real PX4), not a vehicle leaving; one that showed OFFBOARD and then another mode,
or a mode that never became OFFBOARD, is."""

from __future__ import annotations

from types import SimpleNamespace

from gcs.link.px4_modes import custom_mode
from gcs.link.vehicle import HeartbeatState
from gcs.runner.events import EventLog
from gcs.runner.fly_monitors import OFFBOARD_CONFIRM_S, FlyMonitor, FlyMonitorSettings


def _link(*modes: tuple[float, str]) -> SimpleNamespace:
    vehicles = [SimpleNamespace(index=i, name=f"quad{i + 1}",
                                heartbeat=HeartbeatState(t, 2, 12, 1, custom_mode(mode), 4))
                for i, (t, mode) in enumerate(modes)]
    return SimpleNamespace(vehicles=vehicles)


def _monitor(tmp_path) -> FlyMonitor:
    return FlyMonitor(FlyMonitorSettings(), EventLog(tmp_path / "events.jsonl"))


def test_a_stale_heartbeat_right_after_the_switch_is_not_leaving(tmp_path) -> None:
    mon = _monitor(tmp_path)
    since = 10.0
    assert mon.check_offboard(_link((10.01, "AUTO.LOITER"), (10.0, "OFFBOARD")), since) is None
    assert mon.check_offboard(_link((10.9, "OFFBOARD"), (10.9, "OFFBOARD")), since) is None


def test_leaving_after_offboard_was_seen_is_caught_at_once(tmp_path) -> None:
    mon = _monitor(tmp_path)
    since = 10.0
    assert mon.check_offboard(_link((10.2, "OFFBOARD"), (10.2, "OFFBOARD")), since) is None
    reason = mon.check_offboard(_link((10.3, "POSCTL"), (10.3, "OFFBOARD")), since)
    assert reason == "quad1: left OFFBOARD (now POSCTL, armed False)"


def test_a_mode_that_never_becomes_offboard_is_caught_after_the_grace(tmp_path) -> None:
    mon = _monitor(tmp_path)
    since = 10.0
    late = since + OFFBOARD_CONFIRM_S + 0.01
    assert mon.check_offboard(_link((10.5, "OFFBOARD"), (10.5, "AUTO.LOITER")), since) is None
    reason = mon.check_offboard(_link((late, "OFFBOARD"), (late, "AUTO.LOITER")), since)
    assert reason is not None and reason.startswith("quad2: left OFFBOARD (now AUTO.LOITER")
    # a new switch starts over: what was seen before it does not count
    assert mon.check_offboard(_link((20.01, "AUTO.LOITER"), (20.0, "OFFBOARD")), 20.0) is None
