"""The mission's two views: the simulator's parameters and initial state, the
controller's config; and the GCS thrust model against the emulated PX4 mixer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gcs.app import sim_views
from gcs.app import views as run_views
from gcs.link.thrust_model import ThrustModel
from gcs.mission import load_mission, views
from sim_bridge.autopilot.rate_loop import RateLoopParams, rate_loop_step
from sim_bridge.physics import CoupledSimulator

ROOT = Path(__file__).resolve().parents[2]


def _spec(name: str):
    return load_mission(ROOT / "mission_configs" / f"{name}.yaml")


def test_physics_view_carries_the_mission_values() -> None:
    spec = _spec("paper-circle")
    p = sim_views.physics_params(spec)
    assert p.n == 2 and p.load_mass == 0.5 and p.dt == pytest.approx(1e-3)
    assert np.allclose(p.cable_lengths, [1.0, 1.0])
    assert p.quads[0].motor_thrust_max == 8.0
    assert np.allclose(np.diag(p.quads[0].inertia), spec.vehicles[0].airframe.inertia)


def test_rate_loop_view_applies_overrides(tmp_path: Path) -> None:
    text = (ROOT / "mission_configs" / "paper-circle.yaml").read_text().replace(
        "airframe: x500, cable",
        "airframe: {profile: x500-quadratic, rate_loop: {MC_ROLLRATE_P: 0.25}}, cable", 1)
    path = tmp_path / "m.yaml"
    path.write_text(text)
    loops = sim_views.rate_loop_params(load_mission(path))
    assert loops[0].mc_rollrate_p == 0.25 and loops[0].thr_mdl_fac == 1.0
    assert loops[1].mc_rollrate_p == 0.2  # the x500 profile's own tuning
    assert loops[1].mc_rollrate_i == RateLoopParams().mc_rollrate_i  # PX4 default kept
    assert loops[1].thr_mdl_fac == 0.0


@pytest.mark.parametrize("name", ["paper-circle", "paper-helix", "single-quad-slung-load"])
def test_initial_state_is_a_hover_at_the_offset_start(name: str) -> None:
    spec = _spec(name)
    params = sim_views.physics_params(spec)
    state = sim_views.initial_state(spec, params)
    start = views.trajectory(spec).jet(0.0)[0] + np.array(spec.initial.offset)
    assert np.allclose(state.x_l, start)
    sim = CoupledSimulator(params, state)
    sim.step(state.motor_thrust, steps=200)  # held hover thrust: nothing moves
    assert np.linalg.norm(sim.state.x_l - start) < 1e-9
    assert np.all(sim.tensions > 0)


def test_initial_cables_follow_the_schedule() -> None:
    spec = _spec("paper-circle")
    q = views.hover_cable_directions(spec)
    beta = spec.schedule.beta
    # each cable at beta_i from the vertical (q_t = e3 at rest)
    assert np.allclose(np.arccos(q[:, 2]), beta)
    # and the two on opposite sides of it
    assert np.dot(q[0, :2], q[1, :2]) < 0


def test_free_flying_quad_starts_free_and_hovering() -> None:
    spec = _spec("free-flying-quad")
    params = sim_views.physics_params(spec)
    assert not params.has_load
    state = sim_views.initial_state(spec, params)
    assert np.allclose(state.x_quads[0], views.trajectory(spec).jet(0.0)[0] + spec.initial.offset)
    assert np.sum(state.motor_thrust) == pytest.approx(1.5 * params.gravity)


def test_controller_view() -> None:
    spec = _spec("paper-circle")
    cfg = views.controller_config(spec)
    assert cfg.kind == "cooperative" and cfg.n == 2
    assert cfg.load.mass == 0.5
    assert cfg.schedule.beta == tuple(spec.schedule.beta)
    assert cfg.vehicles[0].max_thrust_n == 32.0
    # the ground station predicts (response model), so the controller does not
    assert cfg.prediction_horizon_s == 0.0
    resp = run_views.response_model(spec)
    # half the command hold plus the airframe's rate response
    assert resp.horizon_s == pytest.approx(0.005 + 0.03)
    assert resp.thrust_time_constant_s == 0.025 and resp.load_mass == 0.5


def test_prediction_can_be_left_to_the_controller(tmp_path: Path) -> None:
    text = (ROOT / "mission_configs" / "paper-circle.yaml").read_text().replace(
        "  kind: cooperative\n", "  kind: cooperative\n  latency_compensation: controller\n")
    path = tmp_path / "m.yaml"
    path.write_text(text)
    spec = load_mission(path)
    assert run_views.response_model(spec) is None
    assert views.controller_config(spec).prediction_horizon_s == pytest.approx(0.035)


@pytest.mark.parametrize("fac", [0.0, 0.35, 1.0])
def test_thrust_model_inverts_the_emulated_mixer(fac: float) -> None:
    """Newtons -> normalized (GCS) -> PX4 mixer (simulator) gives the newtons back."""
    spec = _spec("paper-circle")
    quad = sim_views.physics_params(spec).quads[0]
    model = ThrustModel(max_thrust_n=4 * quad.motor_thrust_max, thr_mdl_fac=fac)
    row = RateLoopParams(thr_mdl_fac=fac).packed(quad.allocation, quad.motor_thrust_max)
    for T in [0.0, 3.0, 14.7, 20.0, 31.9]:
        cmd = np.zeros(4)
        rate_loop_step(row, np.zeros(9), np.zeros(3), model.normalized(T), np.zeros(3), 1e-3,
                       False, cmd)
        assert cmd.sum() == pytest.approx(T, abs=1e-9)


def test_thrust_model_clips_and_round_trips() -> None:
    model = ThrustModel(max_thrust_n=32.0, thr_mdl_fac=0.5)
    t = np.linspace(0, 1, 11)
    assert np.allclose(model.normalized(model.newtons(t)), t)
    assert model.normalized(-5.0) == 0.0 and model.normalized(100.0) == 1.0
    with pytest.raises(ValueError, match="thr_mdl_fac"):
        ThrustModel(32.0, 1.5)
