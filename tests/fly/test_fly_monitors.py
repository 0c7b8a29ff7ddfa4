"""Each monitor of `cooplift fly` trips on the fault that it watches for, the abort
goes to every vehicle, and the vehicles end in the abort mode (AUTO.LAND by
default, after AUTO.LOITER). Faults are made in the real bridge mid-flight."""

from __future__ import annotations

from conftest import MISSIONS, fly_mission, mission_variant

from gcs.runner.abort import AbortSettings
from sim_bridge.autopilot.modes import Mode


def _at(tau: float, fault):
    """An on_cycle hook that applies ``fault(runner)`` once, at mission time tau."""
    done = []

    def hook(runner) -> None:
        if not done and runner.t_engage is not None and runner.tau >= tau:
            done.append(runner.tau)
            fault(runner)

    return hook, done


def _abort_sent_to_all(out, n: int) -> None:
    cmds = out.events.of_kind("abort_command")
    assert [c["command"] for c in cmds] == ["AUTO.LOITER", "AUTO.LAND"]
    assert all(c["vehicles"] == list(range(n)) for c in cmds)


def test_silent_vehicle_aborts_and_every_vehicle_lands(tmp_path) -> None:
    def kill(runner) -> None:  # vehicle 1's radio stops sending (it still hears us)
        runner.bridge.runtime.endpoints.vehicles[1][0].send = lambda msgs: None

    hook, done = _at(1.0, kill)
    out = fly_mission(MISSIONS / "paper-circle.yaml", tmp_path, duration_s=10.0, on_cycle=hook,
                      plan_overrides={"abort": AbortSettings(stage_timeout_s=1.0, hold_s=0.5)})
    assert done
    r = out.result
    assert r.exit_code == 1 and not r.completed
    assert r.abort_reason.startswith("quad2: telemetry lost"), r.abort_reason
    assert "quad1" not in r.abort_reason
    assert 1.45 < r.tau < 1.6  # the 0.5 s limit after the last sample, on the bridge clock
    _abort_sent_to_all(out, 2)
    results = out.events.of_kind("abort_result")
    assert "quad1: DO_SET_MODE accepted" in results[-1]["results"]
    assert any("quad2" in x and "accepted" not in x for x in results[-1]["results"])
    # the silent vehicle still got the commands: both land
    assert all(ap.mode is Mode.AUTO_LAND for ap in out.bridge.engine.autopilots)
    assert out.metrics["abort_reason"] == r.abort_reason


def test_dead_link_in_lockstep_does_not_hang(tmp_path) -> None:
    def kill(runner) -> None:  # vehicle 1 neither hears nor speaks: the bridge cannot step
        ep = runner.bridge.runtime.endpoints.vehicles[1][0]
        ep.send = lambda msgs: None
        real_receive = ep.receive
        ep.receive = lambda limit=4096: (real_receive(limit), [])[1]

    hook, done = _at(1.0, kill)
    out = fly_mission(MISSIONS / "paper-circle.yaml", tmp_path, duration_s=10.0, on_cycle=hook,
                      plan_overrides={"abort": AbortSettings(stage_timeout_s=1.0, hold_s=0.5)})
    r = out.result
    assert done and r.exit_code == 1 and "quad2: telemetry lost" in r.abort_reason
    assert out.metrics["pacing"]["stalls"] > 0  # the clock went on without the bridge
    _abort_sent_to_all(out, 2)
    assert out.bridge.engine.autopilots[0].mode is Mode.AUTO_LAND


def test_stopped_load_tracker_aborts_every_vehicle_to_land(tmp_path) -> None:
    def stop_tracker(runner) -> None:
        runner.bridge.runtime.endpoints.mocap.send = lambda msgs: None

    hook, done = _at(1.0, stop_tracker)
    out = fly_mission(MISSIONS / "paper-circle.yaml", tmp_path, duration_s=10.0, on_cycle=hook)
    assert done
    r = out.result
    assert r.exit_code == 1 and r.abort_reason.startswith("load tracker: data lost"), r
    assert 1.4 < r.tau < 1.7
    _abort_sent_to_all(out, 2)
    assert all(ap.mode is Mode.AUTO_LAND for ap in out.bridge.engine.autopilots)


def test_sustained_thrust_saturation_aborts(tmp_path) -> None:
    # 3.5 m below the reference with 20 N per vehicle: the climb saturates the thrust
    path = mission_variant(tmp_path, "paper-circle", duration_s=5.0,
                           safety={"max_thrust_n": 20.0},
                           initial={"offset": [0.0, 0.0, 3.5]},
                           monitor={"saturation_time_s": 0.3})
    out = fly_mission(path, tmp_path / "out")
    r = out.result
    assert r.exit_code == 1 and "thrust saturated" in r.abort_reason, r.abort_reason
    assert 0.25 < r.tau < 0.5
    _abort_sent_to_all(out, 2)
    assert all(ap.mode is Mode.AUTO_LAND for ap in out.bridge.engine.autopilots)


def test_geofence_breach_and_operator_abort_hold(tmp_path) -> None:
    # the fence holds the reference (checked by preflight) but not the offset start
    path = mission_variant(tmp_path, "paper-circle", duration_s=5.0,
                           safety={"geofence": {"min": [-3.5, -3.5, -8.0],
                                                "max": [2.5, 3.5, 0.0]}},
                           abort={"action": "hold"})
    out = fly_mission(path, tmp_path / "fence")
    assert out.result.exit_code == 1 and "outside the geofence" in out.result.abort_reason
    assert [c["command"] for c in out.events.of_kind("abort_command")] == ["AUTO.LOITER"]
    assert all(ap.mode is Mode.AUTO_LOITER for ap in out.bridge.engine.autopilots)

    def ctrl_c(runner) -> None:
        runner.operator_abort = True  # what the SIGINT handler sets

    hook, _ = _at(0.5, ctrl_c)
    out = fly_mission(MISSIONS / "single-quad-slung-load.yaml", tmp_path / "op", duration_s=5.0,
                      on_cycle=hook)
    assert out.result.exit_code == 1 and out.result.abort_reason == "operator abort (Ctrl-C)"
    assert out.bridge.engine.autopilots[0].mode is Mode.AUTO_LAND


def test_vehicle_leaving_offboard_by_itself_aborts(tmp_path) -> None:
    def take_over(runner) -> None:  # as a failsafe (or a pilot) would, on the vehicle
        eng = runner.bridge.engine
        eng.autopilots[0].set_mode(Mode.POSCTL, eng.now, user=False)

    hook, done = _at(1.0, take_over)
    out = fly_mission(MISSIONS / "single-quad-slung-load.yaml", tmp_path, duration_s=6.0,
                      on_cycle=hook)
    r = out.result
    assert done and r.exit_code == 1
    assert r.abort_reason.startswith("quad1: left OFFBOARD (now POSCTL"), r.abort_reason
    assert r.tau < 2.1  # seen on the next 1 Hz heartbeat
    assert out.bridge.engine.autopilots[0].mode is Mode.AUTO_LAND


def test_slack_cable_seen_by_the_tracker_aborts(tmp_path) -> None:
    def load_rises(runner) -> None:  # the tracked load jumps 0.2 m up: the cables cannot be taut
        tracker = runner.bridge.engine.tracker
        update = tracker.update

        def shifted(now_us, x_l, v_l):
            return update(now_us, None if x_l is None else x_l + [0.0, 0.0, -0.2], v_l)

        tracker.update = shifted

    hook, done = _at(2.0, load_rises)
    out = fly_mission(MISSIONS / "paper-circle.yaml", tmp_path, duration_s=6.0, on_cycle=hook)
    r = out.result
    assert done and r.exit_code == 1
    assert r.abort_reason.startswith("cable ") and "slack" in r.abort_reason, r.abort_reason
    assert 2.2 < r.tau < 2.3  # held for slack_time_s (0.2 s)
    _abort_sent_to_all(out, 2)


def test_arm_refusal_is_reported_in_px4_words(tmp_path) -> None:
    path = mission_variant(tmp_path, "free-flying-quad", duration_s=3.0,
                           initial={"ground_start": True})

    def unhealthy(runner) -> None:  # just before the ARM goes out: pre-arm checks fail
        if runner.phase.value == "ARM" and runner.arm_todo:
            ap = runner.bridge.engine.autopilots[0]
            assert ap.params.set("COM_OF_LOSS_T", 0.001)  # every keep-alive is now stale

    out = fly_mission(path, tmp_path / "out", on_cycle=unhealthy)
    r = out.result
    assert r.exit_code == 1
    assert r.abort_reason.startswith("ARM refused: quad1: COMPONENT_ARM_DISARM refused "
                                     "(TEMPORARILY_REJECTED: Arming denied: Resolve system "
                                     "health failures first)"), r.abort_reason
    assert not out.bridge.engine.autopilots[0].armed


def test_load_error_beyond_the_limit_aborts(tmp_path) -> None:
    # the paper's start is 4.1 m from the reference: a 3 m limit trips at once
    path = mission_variant(tmp_path, "paper-circle", duration_s=3.0,
                           monitor={"max_load_error_m": 3.0})
    out = fly_mission(path, tmp_path / "out")
    r = out.result
    assert r.exit_code == 1 and r.abort_reason.startswith("load error 4.123 m above"), r
    assert r.tau == 0.0  # on the engaging cycle
    _abort_sent_to_all(out, 2)
