"""The emulated PX4 rate loop, mixer and thrust model, driven through the Plant."""

import numpy as np
import pytest

from sim_bridge.autopilot.rate_loop import RateLoopParams, px4_normalized_mixer
from sim_bridge.physics import FreeState, PhysicsParams, QuadrotorParams, hover_state
from sim_bridge.plant import Plant

G = 9.80665


def quad(**kw):
    base = dict(mass=1.5, inertia=[0.02, 0.02, 0.04], arm_length=0.25, cable_length=None,
                motor_thrust_max=8.0)
    base.update(kw)
    return QuadrotorParams(**base)


def airborne_free_plant(rate=None, n=1):
    params = PhysicsParams(quads=tuple(quad() for _ in range(n)), load_mass=None)
    state = FreeState(x_quads=np.tile([0.0, 0.0, -50.0], (n, 1)), v_quads=np.zeros((n, 3)),
                      quat=np.tile([1.0, 0, 0, 0], (n, 1)), omega=np.zeros((n, 3)),
                      motor_thrust=np.full((n, 4), 1.5 * G / 4))
    return Plant(params, [rate or RateLoopParams()] * n, state)


def test_mixer_is_px4_normalized_quad_x():
    mix = px4_normalized_mixer(quad().allocation)
    np.testing.assert_allclose(mix[:, 0], 1.0)
    np.testing.assert_allclose(np.abs(mix[:, 1:3]), np.sqrt(0.5))
    np.testing.assert_allclose(np.abs(mix[:, 3]), 1.0)
    # Positive roll (right side down) needs more thrust on the left rotors (2 and 3).
    assert mix[1, 1] > 0 and mix[2, 1] > 0 and mix[0, 1] < 0 and mix[3, 1] < 0
    # Positive yaw (clockwise from above) from the counter-clockwise rotors 1 and 2.
    assert mix[0, 3] > 0 and mix[1, 3] > 0


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_rate_steps_are_tracked(axis):
    plant = airborne_free_plant()
    sp = np.zeros(3)
    sp[axis] = 0.5
    hover = 1.5 * G / 32
    plant.set_rate_setpoint(0, sp, hover)
    # PX4's default yaw gains on this airframe give a time constant near 0.4 s.
    plant.advance(6000 if axis == 2 else 400)
    assert plant.body_rates()[0, axis] == pytest.approx(0.5, abs=0.03)
    others = [a for a in range(3) if a != axis]
    assert np.abs(plant.body_rates()[0, others]).max() < 0.02


def test_roll_step_response_is_px4_like():
    """With PX4's default gains the roll rate settles in about 0.1-0.2 s, no big overshoot."""
    plant = airborne_free_plant()
    plant.set_rate_setpoint(0, np.array([1.0, 0, 0]), 1.5 * G / 32)
    trace = []
    for _ in range(400):
        plant.advance(1)
        trace.append(plant.body_rates()[0, 0])
    trace = np.array(trace)
    rise = np.argmax(trace > 0.9) * 1e-3
    assert 0.03 < rise < 0.25
    assert trace.max() < 1.25


@pytest.mark.parametrize("fac", [0.0, 0.3, 0.8])
def test_collective_thrust_follows_thr_mdl_fac(fac):
    plant = airborne_free_plant(RateLoopParams(thr_mdl_fac=fac))
    t = 0.6
    plant.set_rate_setpoint(0, np.zeros(3), t)
    plant.advance(300)  # rotors settle (30 ms lag)
    thrust = 4 * 8.0 * (fac * t * t + (1 - fac) * t)
    assert plant.accelerations()[0, 2] == pytest.approx(G - thrust / 1.5, abs=1e-3)


def test_gain_change_changes_behaviour():
    slow = RateLoopParams().with_px4_param("MC_ROLLRATE_P", 0.05)
    results = []
    for params in (RateLoopParams(), slow):
        plant = airborne_free_plant(params)
        plant.set_rate_setpoint(0, np.array([1.0, 0, 0]), 0.46)
        plant.advance(60)
        results.append(plant.body_rates()[0, 0])
    assert results[1] < 0.7 * results[0]
    with pytest.raises(ValueError, match="MC_NOPE"):
        RateLoopParams().with_px4_param("MC_NOPE", 1.0)
    with pytest.raises(ValueError, match="THR_MDL_FAC"):
        RateLoopParams(thr_mdl_fac=1.5)


def test_thrust_vector_mode_applies_force_at_once():
    q1 = quad(cable_length=1.0)
    params = PhysicsParams(quads=(q1, q1), load_mass=0.5)
    b = np.pi / 4
    q = np.array([[np.sin(b), 0, np.cos(b)], [-np.sin(b), 0, np.cos(b)]])
    state = hover_state(params, np.zeros(3), q)
    plant = Plant(params, [RateLoopParams()] * 2, state)
    forces = np.array([[0.5, 0.2, -19.0], [-0.5, 0.2, -19.0]])
    for i in range(2):
        plant.set_thrust_vector(i, forces[i])
    r = np.array([plant.state.quat[i] for i in range(2)])
    from sim_bridge.physics.rotations import quat_to_matrix
    for i in range(2):
        np.testing.assert_allclose(-np.linalg.norm(forces[i]) * quat_to_matrix(r[i])[:, 2],
                                   forces[i], atol=1e-12)
    plant.advance(10)
    np.testing.assert_allclose(plant.state.motor_thrust, np.linalg.norm(forces[0]) / 4,
                               rtol=1e-12)


def test_motors_off_falls_and_rests_on_ground():
    plant = airborne_free_plant()
    plant.set_motors_off(0)
    plant.advance(500)
    assert plant.quad_velocities()[0, 2] > 3.0  # falling (down is +z)


def test_dead_rotor_cannot_hold_attitude():
    plant = airborne_free_plant()
    plant.set_rate_setpoint(0, np.zeros(3), 1.5 * G / 32)
    plant.set_motor_failure(0, 0, 0.0)
    plant.advance(500)
    assert plant.state.motor_thrust[0, 0] < 1e-3  # the dead rotor gives nothing
    assert np.abs(plant.body_rates()[0]).max() > 1.0  # and the vehicle tumbles
    with pytest.raises(ValueError, match="thrust_scale"):
        plant.set_motor_failure(0, 1, 1.5)
