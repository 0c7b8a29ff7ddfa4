"""Ground to ground over MAVLink: the embedded bridge starts the load mission disarmed
on the ground, cooplift fly arms every vehicle and flies the whole plan (take-off,
pick-up, carry, set-down, release, landing), then disarms; and a cable that goes
slack in flight is the monitor's to report, not the simulator's end."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import MISSIONS, fly_mission, load

from gcs.app.simulate import build_sim_views, simulate
from gcs.control.pickup import PHASES


def test_paper_ground_to_ground_flies_from_the_ground_to_the_ground(tmp_path) -> None:
    path = MISSIONS / "paper-ground-to-ground.yaml"
    out = fly_mission(path, tmp_path / "fly")
    r, m = out.result, out.metrics
    assert r.exit_code == 0 and m["completed"], r.abort_reason
    phases = [e["phase"] for e in out.events.of_kind("phase")]
    assert phases == ["CONNECT", "PREFLIGHT", "STREAM", "OFFBOARD", "ARM", "FLY", "END",
                      "DISARM", "DONE"]
    assert [e["phase"] for e in out.events.of_kind("mission_phase")] == list(PHASES)
    assert out.events.of_kind("arming")[0]["vehicles"] == [0, 1]  # both stood disarmed
    assert m["set_down_error_m"] < 0.05 and 0.0 < m["touchdown_speed_mps"] <= 0.3
    assert all(not ap.armed for ap in out.bridge.engine.autopilots)
    state = out.bridge.engine.plant.state
    assert state.load_contact == "resting" and not state.taut.any()
    # the same mission in sim: the same flight to within 2 mm
    spec = load(path)
    sim = simulate(spec, build_sim_views(spec), None, plots=False)
    assert abs(m["mean_load_error_m"] - sim.metrics["mean_load_error_m"]) < 0.002
    assert abs(m["set_down_error_m"] - sim.metrics["set_down_error_m"]) < 0.002


def test_a_cable_slack_in_flight_is_reported_and_the_plant_flies_on(tmp_path) -> None:
    """Vehicle 0's rotors die at 2 s: it drops, its cable slack and taut by turns as it
    swings under the load, which the hybrid plant simulates (before, the bridge froze
    at the first negative tension); the ground station aborts on vehicle 0 (its cable,
    where it falls, or how close it swings to vehicle 1) and the simulation goes on."""
    def rotors_die(runner) -> None:
        for rotor in range(4):
            runner.bridge.engine.plant.set_motor_failure(0, rotor, 0.0)

    seen = []

    def hook(runner) -> None:
        if not seen and runner.t_engage is not None and runner.tau >= 2.0:
            seen.append(runner.tau)
            rotors_die(runner)

    out = fly_mission(MISSIONS / "paper-circle.yaml", tmp_path, duration_s=8.0, on_cycle=hook)
    r = out.result
    assert seen and r.exit_code == 1 and r.tau < 4.0
    # its cable, where it falls, or how close it swings to vehicle 1: the first monitor
    assert r.abort_reason.startswith(("cable 0", "vehicle 0", "vehicles 0 and 1")), \
        r.abort_reason
    engine = out.bridge.engine
    assert engine.fault is None  # the simulation never stopped
    assert engine.plant.sim.mode_changes > 0  # cable 0 went slack (and perhaps taut again)
    assert np.all(np.isfinite(engine.plant.sim.state_vector))


@pytest.mark.parametrize("name", ["three-quad-pickup", "four-quad-pickup",
                                  "px4-sitl-paper-circle"])
def test_the_other_pickup_missions_fly_from_the_ground_to_the_ground(tmp_path, name) -> None:
    out = fly_mission(MISSIONS / f"{name}.yaml", tmp_path)
    m = out.metrics
    assert out.result.exit_code == 0 and m["completed"], out.result.abort_reason
    assert [e["phase"] for e in out.events.of_kind("mission_phase")] == list(PHASES)
    assert m["set_down_error_m"] < 0.05 and 0.0 < m["touchdown_speed_mps"] <= 0.3
    assert all(not ap.armed for ap in out.bridge.engine.autopilots)
