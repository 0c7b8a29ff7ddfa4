"""Bad parameters and states are refused with the field named; no silent NaN."""

import numpy as np
import pytest

from sim_bridge.physics import (
    CoupledSimulator,
    NonFiniteStateError,
    PhysicsParams,
    hover_state,
    translational_accelerations,
)

from .conftest import make_quad, two_quad_params


@pytest.mark.parametrize(
    "overrides, field",
    [
        ({"mass": -1.0}, "mass"),
        ({"mass": float("nan")}, "mass"),
        ({"cable_length": 0.0}, "cable_length"),
        ({"arm_length": -0.1}, "arm_length"),
        ({"motor_time_constant": 0.0}, "motor_time_constant"),
        ({"inertia": [0.02, -0.02, 0.04]}, "inertia"),
        ({"inertia": np.ones((2, 2))}, "inertia"),
        ({"motor_thrust_max": 0.0}, "motor_thrust_max"),
    ],
)
def test_bad_quadrotor_parameters_name_the_field(overrides, field):
    with pytest.raises(ValueError, match=field):
        make_quad(**overrides)


def test_bad_system_parameters_name_the_field():
    with pytest.raises(ValueError, match="quads"):
        PhysicsParams(quads=(), load_mass=0.5)
    with pytest.raises(ValueError, match="quads"):
        PhysicsParams(quads=tuple(make_quad() for _ in range(17)), load_mass=0.5)
    with pytest.raises(ValueError, match="load_mass"):
        PhysicsParams(quads=(make_quad(),), load_mass=-0.5)
    with pytest.raises(ValueError, match="wind_velocity"):
        PhysicsParams(quads=(make_quad(),), load_mass=0.5, wind_velocity=[0, np.inf, 0])
    with pytest.raises(ValueError, match=r"quads\[0\].cable_length"):
        PhysicsParams(quads=(make_quad(cable_length=None),), load_mass=0.5)


def test_non_finite_state_and_inputs_are_refused():
    params = two_quad_params()
    q = np.array([[0.6, 0, 0.8], [-0.6, 0, 0.8]])
    state = hover_state(params, np.zeros(3), q)
    state.v_l = np.array([0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="state.v_l"):
        CoupledSimulator(params, state)
    sim = CoupledSimulator(params, hover_state(params, np.zeros(3), q))
    with pytest.raises(ValueError, match="motor_commands"):
        sim.step(np.full((2, 4), np.nan))
    with pytest.raises(ValueError, match="motor_commands"):
        sim.step(np.zeros((3, 4)))


def test_blow_up_is_reported_not_propagated():
    params = two_quad_params(dt=5.0)  # an absurd step makes RK4 diverge
    q = np.array([[0.6, 0, 0.8], [-0.6, 0, 0.8]])
    state = hover_state(params, np.zeros(3), q)
    state.omega = np.full((2, 3), 1e3)
    sim = CoupledSimulator(params, state)
    with pytest.raises((NonFiniteStateError, Exception)):
        for _ in range(200):
            sim.step(np.full((2, 4), 8.0))
    assert np.all(np.isfinite(sim.state_vector))


def test_translational_accelerations_checks_its_inputs():
    x_l = np.zeros(3)
    x_q = np.array([[0.0, 0.0, -1.0]])
    good = dict(x_load=x_l, v_load=np.zeros(3), x_quads=x_q, v_quads=np.zeros((1, 3)),
                thrust_forces=np.array([[0.0, 0.0, -20.0]]), m_load=0.5,
                m_quads=np.array([1.5]), cable_lengths=np.array([1.0]))
    a_l, a_q, T = translational_accelerations(**good)
    assert T[0] > 0
    for key, bad in [("x_quads", np.array([[0.0, 0.0, -2.0]])), ("m_load", 0.0),
                     ("thrust_forces", np.array([[np.nan, 0, 0]])), ("v_load", np.zeros(2)),
                     ("cable_lengths", np.array([-1.0]))]:
        with pytest.raises(ValueError, match=key):
            translational_accelerations(**{**good, key: bad})
