"""Hybrid cables and the load's ground contact, checked against physics that shares no
code with the plant: conservation through impacts, the two-body impact law, an
event-driven integrator in maximal coordinates (scipy), Coulomb friction in closed
form, and the lift-off force balance."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sim_bridge.physics import (
    CoupledSimulator,
    PhysicsParams,
    SystemState,
    load_ground_state,
)
from sim_bridge.physics.rotations import quat_to_matrix

from .conftest import GRAVITY, make_quad

LEVEL = np.array([1.0, 0.0, 0.0, 0.0])


def slack_state(x_l, v_l, x_q, v_q, quat=None, thrust=None, contact="airborne"):
    """Every cable slack: each body where it is given."""
    x_q, v_q = np.atleast_2d(x_q).astype(float), np.atleast_2d(v_q).astype(float)
    n = len(x_q)
    d = np.asarray(x_l) - x_q
    quat = np.tile(LEVEL, (n, 1)) if quat is None else np.atleast_2d(quat)
    motors = np.zeros((n, 4)) if thrust is None else np.tile(np.asarray(thrust)[:, None] / 4,
                                                             (1, 4))
    return SystemState(x_l=np.array(x_l, float), v_l=np.array(v_l, float),
                       q=d / np.linalg.norm(d, axis=1, keepdims=True), dq=np.zeros((n, 3)),
                       quat=quat, omega=np.zeros((n, 3)), motor_thrust=motors,
                       taut=np.zeros(n, bool), slack_x=x_q, slack_v=v_q,
                       load_contact=contact)


def momentum(sim):
    st, p = sim.state, sim.params
    v_q = st.quad_velocities(p.cable_lengths)
    return p.load_mass * st.v_l + (p.quad_masses[:, None] * v_q).sum(axis=0)


def free_fall_system(n, restitution):
    """Motors off in free space: every body falls alike, so the relative motion is
    inertial and the impacts are the only internal forces."""
    quads = tuple(make_quad(cable_length=1.0 + 0.1 * i) for i in range(n))
    params = PhysicsParams(quads=quads, load_mass=0.7, ground=False,
                           cable_restitution=restitution)
    az = 2 * np.pi * np.arange(n) / n
    x_q = np.column_stack([0.3 * np.cos(az), 0.3 * np.sin(az), np.full(n, -0.5)])
    v_q = np.column_stack([np.cos(az), np.sin(az), np.full(n, -1.0 - 0.3 * az)])  # outwards
    return params, slack_state([0.0, 0.0, 0.0], [0.2, 0.0, 1.5], x_q, v_q)


@pytest.mark.parametrize("n,restitution", [(1, 0.0), (3, 0.0), (3, 0.6), (2, 1.0)])
def test_impacts_conserve_momentum_and_keep_cables_within_length(n, restitution):
    params, state = free_fall_system(n, restitution)
    sim = CoupledSimulator(params, state)
    p0, m_total = momentum(sim), params.load_mass + params.quad_masses.sum()
    reached = np.zeros(n, bool)
    for _ in range(1500):
        sim.step(np.zeros((n, 4)), 1)
        st = sim.state
        dist = np.linalg.norm(st.x_l - st.quad_positions(params.cable_lengths), axis=1)
        assert np.all(dist <= params.cable_lengths + 1e-12)
        reached |= dist > params.cable_lengths - 1e-12
        expected = p0 + m_total * np.array([0.0, 0.0, GRAVITY]) * sim.time
        np.testing.assert_allclose(momentum(sim), expected, atol=1e-9)
    assert reached.all()  # every cable met its length (an impact) at least once
    if restitution == 0.0:
        assert sim.mode_changes >= n and sim.state.taut.all()


def test_an_inelastic_impact_loses_the_two_body_energy_and_an_elastic_one_none():
    """One cable: the closing speed w along it is destroyed (e = 0) or reversed (e = 1);
    the energy lost is (1 - e^2) mu w^2 / 2 with the reduced mass mu."""
    for e in (0.0, 0.5, 1.0):
        params = PhysicsParams(quads=(make_quad(),), load_mass=0.5, ground=False,
                               cable_restitution=e)
        x_q, v_q = np.array([[0.0, 0.0, -0.999]]), np.array([[0.3, 0.0, -2.0]])
        v_l = np.array([0.0, 0.5, 1.0])
        sim = CoupledSimulator(params, slack_state([0.0, 0.0, 0.0], v_l, x_q, v_q))
        n = (np.zeros(3) - x_q[0]) / np.linalg.norm(x_q[0])
        w = n @ (v_l - v_q[0])
        sim.step(np.zeros((1, 4)), 1)  # the cable reaches its length within this step
        mu = 0.5 * 1.5 / 2.0
        # both bodies fall alike: only the impact changes their relative velocity
        st = sim.state
        v_rel = st.v_l - st.quad_velocities(params.cable_lengths)[0]
        w_after = n @ v_rel
        assert w_after == pytest.approx(-e * w if e * w > 0.05 else 0.0, abs=2e-3)
        rel_before = 0.5 * mu * (v_l - v_q[0]) @ (v_l - v_q[0])
        rel_after = 0.5 * mu * v_rel @ v_rel
        assert rel_before - rel_after == pytest.approx(0.5 * (1 - e**2) * mu * w**2, rel=1e-2)
        assert sim.state.taut[0] == (e == 0.0)


def test_several_cables_going_taut_in_one_step_share_one_impulse_problem():
    n = 3
    quads = tuple(make_quad() for _ in range(n))
    params = PhysicsParams(quads=quads, load_mass=0.9, ground=False)
    az = 2 * np.pi * np.arange(n) / n
    d = np.column_stack([np.cos(az) * np.sin(0.5), np.sin(az) * np.sin(0.5),
                         np.full(n, np.cos(0.5))])
    x_q = -0.9995 * d  # every cable 0.5 mm short of taut
    v_q = np.tile([0.0, 0.0, -1.0], (n, 1))  # the quads rising together, the load at rest
    sim = CoupledSimulator(params, slack_state(np.zeros(3), np.zeros(3), x_q, v_q))
    p0 = momentum(sim)
    sim.step(np.zeros((n, 4)), 1)
    st = sim.state
    assert st.taut.all() and sim.mode_changes == n
    np.testing.assert_allclose(momentum(sim), p0 + (0.9 + 4.5) * np.array([0, 0, GRAVITY]) *
                               sim.time, atol=1e-9)
    # symmetric: the load and the quads move on together, vertically
    np.testing.assert_allclose(st.v_l[:2], 0.0, atol=1e-12)
    v_q_after = st.quad_velocities(params.cable_lengths)
    np.testing.assert_allclose(st.q @ st.v_l, np.sum(st.q * v_q_after, axis=1), atol=1e-9)


def _event_driven_reference(params, x_l, v_l, x_q, v_q, thrust_force, t_end):
    """One quad and the load in maximal coordinates (scipy, tight tolerances): ballistic
    while slack, the tension as a Lagrange multiplier while taut, the inelastic two-body
    impact at the cable's length, and the switch to slack when the multiplier reaches 0."""
    m_l, m_q, length, g = params.load_mass, params.quads[0].mass, params.cable_lengths[0], GRAVITY
    grav = np.array([0.0, 0.0, g])

    def tension(y):
        d, v = y[0:3] - y[6:9], y[3:6] - y[9:12]
        rel_force = grav - (thrust_force / m_q + grav)  # (F_l / m_l - F_q / m_q), no cable
        return (d @ rel_force + v @ v) / (np.linalg.norm(d) * (1 / m_l + 1 / m_q))

    def rhs(taut):
        def f(_t, y):
            u = (y[0:3] - y[6:9]) / np.linalg.norm(y[0:3] - y[6:9])
            T = tension(y) if taut else 0.0
            return np.concatenate([y[3:6], grav - T * u / m_l, y[9:12],
                                   thrust_force / m_q + grav + T * u / m_q])
        return f

    def reach(_t, y):
        return np.linalg.norm(y[0:3] - y[6:9]) - length
    reach.terminal, reach.direction = True, 1

    def release(_t, y):
        return tension(y)
    release.terminal, release.direction = True, -1

    y, t, taut, impacts = np.concatenate([x_l, v_l, x_q, v_q]), 0.0, False, 0
    while t < t_end - 1e-12:
        sol = solve_ivp(rhs(taut), (t, t_end), y, method="DOP853", rtol=1e-11, atol=1e-12,
                        events=[release] if taut else [reach])
        t, y = sol.t[-1], sol.y[:, -1].copy()
        if sol.status == 1:
            if not taut:  # inelastic impact along the cable: the closing speed goes
                u = (y[0:3] - y[6:9]) / length
                w = u @ (y[3:6] - y[9:12])
                lam = w * m_l * m_q / (m_l + m_q)
                y[3:6] -= lam * u / m_l
                y[9:12] += lam * u / m_q
                impacts += 1
            taut = not taut
    return y[0:3], y[6:9], impacts


def test_slack_taut_cycles_match_an_event_driven_maximal_coordinate_model():
    """A tilted quad at constant thrust yanks a load it was thrown towards: slack, an
    impact, a swing on the taut cable, slack again and a second impact."""
    params = PhysicsParams(quads=(make_quad(),), load_mass=0.6, ground=False)
    tilt = 0.35
    quat = np.array([np.cos(tilt / 2), np.sin(tilt / 2), 0.0, 0.0])
    thrust = 1.3 * (1.5 + 0.6) * GRAVITY
    force = -thrust * quat_to_matrix(quat)[:, 2]
    x_l, v_l = np.zeros(3), np.array([0.5, 0.0, 0.0])
    x_q, v_q = np.array([0.2, 0.1, -0.6]), np.array([0.0, 0.8, 0.5])
    sim = CoupledSimulator(params, slack_state(x_l, v_l, x_q[None], v_q[None], quat=quat,
                                               thrust=np.array([thrust])))
    sim.step(sim.state.motor_thrust, 3000)
    ref_l, ref_q, impacts = _event_driven_reference(params, x_l, v_l, x_q, v_q, force, 3.0)
    assert impacts >= 1 and sim.mode_changes >= 1
    st = sim.state
    # event times are located to the 1 ms step: agreement to millimetres after 3 s
    np.testing.assert_allclose(st.x_l, ref_l, atol=5e-3)
    np.testing.assert_allclose(st.quad_positions(params.cable_lengths)[0], ref_q, atol=5e-3)


def ground_params(**overrides):
    base = dict(quads=(make_quad(),), load_mass=0.5)
    base.update(overrides)
    return PhysicsParams(**base)


def test_a_load_resting_on_the_ground_stays_and_the_vehicles_stay_beside_it():
    params = PhysicsParams(quads=(make_quad(), make_quad()), load_mass=0.5)
    state = load_ground_state(params, [1.0, 2.0, 0.0], [[1.6, 2.0, 0.0], [0.4, 2.0, 0.0]])
    sim = CoupledSimulator(params, state)
    sim.step(np.zeros((2, 4)), 5000)
    st = sim.state
    np.testing.assert_array_equal(st.x_l, [1.0, 2.0, 0.0])
    np.testing.assert_array_equal(st.quad_positions(params.cable_lengths),
                                  [[1.6, 2.0, 0.0], [0.4, 2.0, 0.0]])
    assert st.load_contact == "resting" and not st.taut.any() and sim.mode_changes == 0
    with pytest.raises(ValueError, match=r"vehicles\[1\]: stands 1.20 m from the load"):
        load_ground_state(params, [1.0, 2.0, 0.0], [[1.6, 2.0, 0.0], [-0.2, 2.0, 0.0]])


def test_a_load_slides_to_rest_as_coulomb_friction_says():
    mu, v0 = 0.4, 1.2
    params = ground_params(ground_friction=mu)
    state = slack_state([0.0, 0.0, 0.0], [v0, 0.0, 0.0], [[-0.5, 0.0, 0.0]], [[0.0, 0.0, 0.0]],
                        contact="sliding")
    sim = CoupledSimulator(params, state)
    sim.step(np.zeros((1, 4)), 100)
    # decelerating at mu g
    assert sim.state.v_l[0] == pytest.approx(v0 - mu * GRAVITY * 0.1, abs=1e-9)
    sim.step(np.zeros((1, 4)), 1000)
    st = sim.state
    assert st.load_contact == "resting" and np.all(st.v_l == 0.0)
    assert st.x_l[0] == pytest.approx(v0**2 / (2 * mu * GRAVITY), abs=2e-3)


def test_the_load_lifts_off_when_the_cable_carries_its_weight():
    """A quad above the load on a just-taut vertical cable, its thrust ramped: the load
    leaves the ground when thrust - m_q g exceeds m_l g, not before."""
    params = ground_params()
    m_q, m_l = 1.5, 0.5
    state = SystemState(x_l=np.zeros(3), v_l=np.zeros(3), q=np.array([[0.0, 0.0, 1.0]]),
                        dq=np.zeros((1, 3)), quat=LEVEL[None], omega=np.zeros((1, 3)),
                        motor_thrust=np.full((1, 4), m_q * GRAVITY / 4), load_contact="resting")
    sim = CoupledSimulator(params, state)
    ramp = 2.0  # N/s
    lift = None
    for k in range(6000):
        thrust = m_q * GRAVITY + ramp * k * 1e-3
        sim.step(np.full((1, 4), thrust / 4), 1)
        if lift is None and sim.state.load_contact == "airborne":
            lift = k * 1e-3
        if lift is None and k > 200:
            assert sim.state.x_l[2] == 0.0
            # the rotors lag a ramp by their time constant (0.03 s)
            assert sim.tensions[0] == pytest.approx(thrust - ramp * 0.03 - m_q * GRAVITY,
                                                    abs=2e-3)
    assert lift == pytest.approx(m_l * GRAVITY / ramp + 0.03, abs=0.005)
    assert sim.state.x_l[2] < -0.01


def test_set_down_without_a_bounce():
    """Lowered onto the ground, the load stops there (e = 0) and rests."""
    params = ground_params()
    state = SystemState(x_l=np.array([0.0, 0.0, -0.05]), v_l=np.array([0.0, 0.0, 0.4]),
                        q=np.array([[0.0, 0.0, 1.0]]), dq=np.zeros((1, 3)), quat=LEVEL[None],
                        omega=np.zeros((1, 3)),
                        motor_thrust=np.full((1, 4), 0.98 * (1.5 + 0.5) * GRAVITY / 4))
    sim = CoupledSimulator(params, state)
    sim.step(sim.state.motor_thrust, 300)
    st = sim.state
    assert st.load_contact == "resting" and st.x_l[2] == 0.0 and np.all(st.v_l == 0.0)


def test_a_cable_chattering_about_zero_tension_is_survived():
    """The quad above a resting load holds about its own weight, its thrust dithering
    +-0.2 N at 50 Hz: its cable goes slack and taut by turns, and nothing drifts."""
    params = ground_params()
    m_q = 1.5
    state = SystemState(x_l=np.zeros(3), v_l=np.zeros(3), q=np.array([[0.0, 0.0, 1.0]]),
                        dq=np.zeros((1, 3)), quat=LEVEL[None], omega=np.zeros((1, 3)),
                        motor_thrust=np.full((1, 4), m_q * GRAVITY / 4), load_contact="resting")
    sim = CoupledSimulator(params, state)
    for k in range(2000):
        thrust = m_q * GRAVITY + 0.2 * np.sin(2 * np.pi * 50 * k * 1e-3)
        sim.step(np.full((1, 4), thrust / 4), 1)
        st = sim.state
        assert np.all(np.isfinite(sim.state_vector)) and sim.tensions[0] >= 0.0
        x_q = st.quad_positions(params.cable_lengths)[0]
        assert np.linalg.norm(st.x_l - x_q) <= 1.0 + 1e-12
        assert -1e-3 < st.x_l[2] <= 0.0  # hops of the rigid cable's jerks stay sub-mm
        assert abs(x_q[2] + 1.0) < 5e-3
    assert sim.mode_changes >= 4


def test_a_quad_on_a_taut_cable_reaching_the_ground_lets_its_cable_go() -> None:
    """Lowered with its load still in the air (the load 1 m below on a vertical cable
    would be under the ground), the quad stands on the ground and the cable goes slack."""
    params = ground_params()
    state = SystemState(x_l=np.array([0.0, 0.0, -0.02]), v_l=np.array([0.0, 0.0, 0.5]),
                        q=np.array([[0.6, 0.0, 0.8]]), dq=np.zeros((1, 3)), quat=LEVEL[None],
                        omega=np.zeros((1, 3)), motor_thrust=np.zeros((1, 4)))
    sim = CoupledSimulator(params, state)
    sim.step(np.zeros((1, 4)), 500)
    st = sim.state
    assert st.load_contact == "resting" and not st.taut[0]
    assert st.quad_positions(params.cable_lengths)[0, 2] == 0.0  # standing, not sunk
    assert np.all(np.isfinite(sim.state_vector))


def test_painleve_s_case_lifts_the_load_rather_than_dividing_by_zero() -> None:
    """A light load slid away from a quad on a taut 30 deg cable with strong friction:
    Coulomb friction and the constraint have no consistent contact force; the load
    leaves the ground instead (found in review: N flipped from -47 to +42 N)."""
    params = PhysicsParams(quads=(make_quad(),), load_mass=0.5, ground_friction=1.4)
    q = np.array([[np.sin(np.radians(30)), 0.0, np.cos(np.radians(30))]])
    state = SystemState(x_l=np.zeros(3), v_l=np.array([0.3, 0.0, 0.0]), q=q,
                        dq=np.zeros((1, 3)), quat=LEVEL[None], omega=np.zeros((1, 3)),
                        motor_thrust=np.full((1, 4), 7.5), load_contact="sliding")
    sim = CoupledSimulator(params, state)
    sim.step(np.full((1, 4), 7.5), 50)
    st = sim.state
    assert np.all(np.isfinite(sim.state_vector))
    assert st.load_contact == "airborne" and st.x_l[2] < 0.0
    assert np.abs(st.v_l).max() < 5.0  # no +-70 m/s^2 of a singular solve


def test_states_the_hybrid_plant_cannot_hold_are_refused() -> None:
    params = ground_params()
    far = slack_state([0.0, 0.0, 0.0], np.zeros(3), [[1.5, 0.0, 0.0]], [[0.0, 0.0, 0.0]],
                      contact="resting")
    with pytest.raises(ValueError, match=r"state.slack_x\[0\]: 1.500 m from the load"):
        CoupledSimulator(params, far)
    near = slack_state([0.0, 0.0, 0.0], np.zeros(3), [[0.5, 0.0, 0.0]], [[0.0, 0.0, 0.0]],
                       contact="resting")
    with pytest.raises(ValueError, match="needs ground=True"):
        CoupledSimulator(ground_params(ground=False), near)
