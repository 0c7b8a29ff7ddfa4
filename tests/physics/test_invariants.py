"""Invariants of the integrated plant: lengths, energy, symmetry, equilibrium, slack."""

import numpy as np
import pytest

from sim_bridge.physics import (
    CoupledSimulator,
    PhysicsParams,
    SystemState,
    ground_state,
    hover_state,
)

from .conftest import GRAVITY, cone_directions, make_quad, two_quad_params


def level_state(params, q, dq, yaw_rate=0.0, x_l=(0.0, 0.0, -10.0)):
    """Every quad level with rotors giving exactly m_i g: thrust cancels its own weight."""
    n = params.n
    return SystemState(
        x_l=np.array(x_l), v_l=np.zeros(3), q=q, dq=dq,
        quat=np.tile([1.0, 0, 0, 0], (n, 1)),
        omega=np.tile([0.0, 0.0, yaw_rate], (n, 1)),
        motor_thrust=np.array([[quad.mass * GRAVITY / 4] * 4 for quad in params.quads]),
    )


def swinging_pendulum():
    # falling (the thrust holds the quad alone) in free space, the paper's model
    params = PhysicsParams(quads=(make_quad(),), load_mass=0.5, ground=False)
    q = np.array([[np.sin(0.4), 0.0, np.cos(0.4)]])
    dq = np.array([[0.0, 0.8, 0.0]])
    return params, level_state(params, q, dq, yaw_rate=0.5)


def test_cable_length_kept_over_ten_minutes():
    params, state = swinging_pendulum()
    sim = CoupledSimulator(params, state)
    worst = 0.0
    for _ in range(60):
        sim.step(state.motor_thrust, 10_000)
        st = sim.state
        x_q = st.quad_positions(params.cable_lengths)
        worst = max(worst, abs(np.linalg.norm(st.x_l - x_q[0]) - 1.0))
        assert abs(st.q[0] @ st.dq[0]) < 1e-9  # the rate stays tangent to S^2
    assert sim.time == pytest.approx(600.0)
    assert worst < 1e-6


def mechanical_energy(sim):
    """Thrust exactly cancels each quad's weight, so only the load's potential counts."""
    st = sim.state
    L = sim.params.cable_lengths
    v_q = st.quad_velocities(L)
    e = 0.5 * sim.params.load_mass * st.v_l @ st.v_l - sim.params.load_mass * GRAVITY * st.x_l[2]
    for i, quad in enumerate(sim.params.quads):
        e += 0.5 * quad.mass * v_q[i] @ v_q[i] + 0.5 * st.omega[i] @ quad.inertia @ st.omega[i]
    return e


@pytest.mark.parametrize("n", [1, 3])
def test_energy_conserved_without_drag(n):
    quads = tuple(make_quad(cable_length=1.0 + 0.2 * i) for i in range(n))
    params = PhysicsParams(quads=quads, load_mass=0.5, ground=False)  # falling, in free space
    q = cone_directions(n, 0.3) if n > 1 else np.array([[np.sin(0.5), 0, np.cos(0.5)]])
    dq = np.cross(np.array([0.0, 0.0, 1.0]), q) * 0.7  # swirl around the vertical
    state = level_state(params, q, dq, yaw_rate=1.0)
    sim = CoupledSimulator(params, state)
    e0 = mechanical_energy(sim)
    for _ in range(20):
        sim.step(state.motor_thrust, 250)
        assert mechanical_energy(sim) == pytest.approx(e0, rel=1e-9, abs=1e-8)


def test_two_identical_quads_mirror_each_other():
    params = two_quad_params()
    q = np.array([[0.6, 0.1, 0.8], [-0.6, 0.1, 0.8]])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    dq = np.array([[0.2, 0.5, -0.1], [-0.2, 0.5, -0.1]])
    dq -= np.sum(dq * q, axis=1, keepdims=True) * q
    state = level_state(params, q, dq)
    state.v_l = np.array([0.0, 0.3, -0.2])
    sim = CoupledSimulator(params, state)
    mirror = np.array([-1.0, 1.0, 1.0])
    for _ in range(10):
        sim.step(state.motor_thrust, 500)
        x_q = sim.state.quad_positions(params.cable_lengths)
        np.testing.assert_allclose(x_q[1], mirror * x_q[0], atol=1e-10)
        assert abs(sim.state.x_l[0]) < 1e-10
        assert sim.tensions[0] == pytest.approx(sim.tensions[1], abs=1e-9)


@pytest.mark.parametrize("n", [1, 2, 4])
def test_hover_equilibrium_stays_at_rest_for_a_minute(n):
    quads = tuple(make_quad() for _ in range(n))
    params = PhysicsParams(quads=quads, load_mass=0.5)
    q = cone_directions(n, np.pi / 4) if n > 1 else np.array([[0.0, 0.0, 1.0]])
    state = hover_state(params, np.array([1.0, 2.0, -5.0]), q, yaw=np.linspace(0, 1, n))
    sim = CoupledSimulator(params, state)
    sim.step(state.motor_thrust, 60_000)
    st = sim.state
    assert np.abs(st.x_l - [1.0, 2.0, -5.0]).max() < 1e-8
    assert np.abs(st.v_l).max() < 1e-9
    assert np.abs(st.q - state.q).max() < 1e-9
    assert np.abs(st.omega).max() < 1e-9
    assert np.all(sim.tensions > 0)


def test_a_cable_that_would_push_goes_slack_and_the_bodies_fly_free():
    params, state = swinging_pendulum()
    # Upside down, the rotors push the quad towards the load: the cable would push.
    state.quat = np.array([[0.0, 1.0, 0.0, 0.0]])
    state.motor_thrust = np.full((1, 4), 8.0)
    sim = CoupledSimulator(params, state)
    sim.step(state.motor_thrust, 100)
    st = sim.state
    assert not st.taut[0] and sim.tensions[0] == 0.0 and sim.mode_changes == 1
    x_q = st.quad_positions(params.cable_lengths)[0]
    assert np.linalg.norm(st.x_l - x_q) < params.cable_lengths[0]
    # the load falls freely (no drag): x_l(t) = x_l0 + v_l0 t + g t^2 / 2
    t = sim.time
    expected = state.x_l + state.v_l * t + 0.5 * np.array([0, 0, params.gravity]) * t * t
    np.testing.assert_allclose(st.x_l, expected, atol=1e-9)


def test_runs_are_deterministic():
    def run():
        params, state = swinging_pendulum()
        sim = CoupledSimulator(params, state)
        sim.step(state.motor_thrust * 1.01, 3000)
        return sim.state.to_vector(), sim.noise.normal(size=4)

    (a, na), (b, nb) = run(), run()
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(na, nb)


def test_load_free_vehicle_rests_on_ground_and_takes_off():
    params = PhysicsParams(quads=(make_quad(cable_length=None),), load_mass=None)
    sim = CoupledSimulator(params, ground_state(params, [[1.0, 2.0, 0.0]]))
    sim.step(np.zeros((1, 4)), 2000)
    np.testing.assert_allclose(sim.state.x_quads, [[1.0, 2.0, 0.0]])
    sim.step(np.full((1, 4), 6.0), 1000)  # 24 N against 14.7 N of weight
    assert sim.state.x_quads[0, 2] < -1.0  # climbing (z up is negative)
    assert sim.state.v_quads[0, 2] < 0.0
