"""Ground-to-ground missions in ``cooplift sim``: the load picked up from the ground and
set down again (gcs.control.pickup on the hybrid plant), held to the issue's marks:
the load back on the ground at the target within 5 cm, touching down at 0.3 m/s or
less, the pick-up's peak tension at most 1.5 hover shares, no two vehicles closer than
their rotors allow, every phase entered in order."""

from __future__ import annotations

import numpy as np
import pytest
from sim_helpers import mission, run

from gcs.control.pickup import PHASES, smoothstep
from gcs.mission import views

MISSIONS = ("paper-ground-to-ground", "three-quad-pickup", "four-quad-pickup",
            "px4-sitl-paper-circle")


@pytest.mark.parametrize("name", MISSIONS)
def test_a_ground_to_ground_mission_meets_its_marks(name: str) -> None:
    spec = mission(name)
    out = run(spec)
    m = out.metrics
    assert m["completed"], m["abort_reason"]
    assert m["set_down_error_m"] < 0.05
    assert 0.0 < m["touchdown_speed_mps"] <= 0.3
    assert m["peak_pickup_tension_ratio"] <= 1.5
    assert [p["phase"] for p in m["phases"]] == list(PHASES)
    footprint = spec.vehicles[0].airframe.arm_length + spec.vehicles[0].airframe.rotor_radius
    assert m["min_separation_m"] > 2 * footprint + spec.safety.separation_margin_m
    # the load rests at the target and every vehicle stands on the ground beside it
    data = out.recorder.array()
    col = out.recorder.header.index
    plan = views.pickup_plan(spec)
    np.testing.assert_allclose(data[-1, [col(f"x_l_{a}") for a in "xyz"]], plan.load_target,
                               atol=0.05)
    for i in range(spec.n):
        x_q = data[-1, [col(f"x_Q_{i}_{a}") for a in "xyz"]]
        assert abs(x_q[2]) < 1e-9
        assert np.linalg.norm(x_q - plan.load_target) < spec.vehicles[i].cable_length


def test_the_load_leaves_the_ground_only_once_the_cables_carry_it() -> None:
    """Through the tension ramp the load stays on the ground; it rises only on the lift
    segment (no snap: the tension ramp is a smoothstep, the lift starts at rest)."""
    spec = mission("paper-ground-to-ground")
    out = run(spec)
    data = out.recorder.array()
    col = out.recorder.header.index
    t, z = data[:, col("t")], data[:, col("x_l_z")]
    plan = views.pickup_plan(spec)
    before = t < plan.starts["lift"]
    # resting: at most a sub-millimetre rise as the last of its weight goes to the cables
    assert np.all(np.abs(z[before]) < 1e-3)
    tension = data[:, [col("T_0"), col("T_1")]]
    p0, p1 = plan.starts["pickup"], plan.starts["lift"]
    # the ramp in: a nearly unloaded rigid cable chatters (slack and taut by turns) at
    # its start, so the means over its first and last half seconds are compared
    first = (t >= p0) & (t < p0 + 0.5)
    last = (t >= p1 - 0.5) & (t < p1)
    assert np.all(tension[first].mean(axis=0) < 0.2 * plan.hover_tensions)
    assert np.all(tension[last].mean(axis=0) > 0.8 * plan.hover_tensions)
    ramp = (t >= p0) & (t < plan.starts["carry"])
    assert np.all(tension[ramp] <= 1.5 * plan.hover_tensions)
    assert smoothstep(0.0) == (0.0, 0.0) and smoothstep(1.0) == (1.0, 0.0)


def test_the_plan_puts_the_vehicles_within_reach_of_the_load() -> None:
    for name in MISSIONS:
        spec = mission(name)
        plan = views.pickup_plan(spec)
        lengths = np.array([v.cable_length for v in spec.vehicles])
        assert np.all(plan.stands[:, 2] == 0.0) and np.all(plan.landings[:, 2] > 0.0)
        assert np.all(np.linalg.norm(plan.stands - plan.load_start, axis=1) < lengths)
        assert np.all(np.linalg.norm(plan.landings[:, :2] - plan.load_target[:2], axis=1)
                      < lengths)
        starts = [plan.starts[p] for p in PHASES]
        assert starts == sorted(starts) and plan.duration > starts[-1]


def test_the_latency_prediction_knows_each_cable_s_planned_pull() -> None:
    """Outside the carry the vehicles are predicted as free bodies under their thrust
    and their cable's planned pull s(t) T_i0 q_i0 (found in review: without it the
    prediction overestimated their acceleration by the pull over their mass)."""
    from gcs.control import ControllerState
    from gcs.control.predict import predict

    spec = mission("paper-ground-to-ground")
    views_ = __import__("gcs.app.simulate", fromlist=["build_sim_views"]).build_sim_views(spec)
    ctl, plan = views_.controller, views_.controller.plan
    ramp_end = plan.starts["lift"] - 0.01
    ctl.prepare(ramp_end)
    s, _ = plan.pull_share(ramp_end)
    np.testing.assert_allclose(ctl.known_forces,
                               s * plan.hover_tensions[:, None] * plan.cable_directions)
    assert ctl.load_mass is None
    ctl.prepare(plan.starts["carry"])
    assert ctl.known_forces is None and ctl.load_mass == spec.load.mass
    # a free quad whose thrust holds its weight, pulled by 3 N east: a = 3 N / m east
    m_q = spec.vehicles[0].airframe.mass
    st = ControllerState.trusted(0.0, np.tile(np.eye(3), (2, 1, 1)), np.zeros((2, 3)), None,
                                 None, None, None, np.zeros((2, 3)), np.zeros((2, 3)))
    pull = np.array([[0.0, 3.0, 0.0], [0.0, 0.0, 0.0]])
    out = predict(st, 0.1, load_mass=None, quad_masses=np.full(2, m_q), cable_lengths=None,
                  gravity=spec.simulation.gravity, thrust_n=np.full(2, m_q * 9.80665),
                  body_rates=np.zeros((2, 3)), external_forces=pull)
    np.testing.assert_allclose(out.v_Q, pull / m_q * 0.1 * (spec.simulation.gravity / 9.80665),
                               atol=1e-9)
