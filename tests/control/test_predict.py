"""Latency prediction against an integration of the plant contract (sim_bridge)."""

import numpy as np
import pytest
from coop_closed_loop import M_L, G, config

from gcs.control import ControllerState, make_controller
from gcs.control.model import rotate_body
from gcs.control.predict import predict
from gcs.trajectory import Circle
from sim_bridge.physics import translational_accelerations

RNG = np.random.default_rng(3)


def _plant_rk4(x_l, v_l, x_Q, v_Q, R, thrust, rates, mQ, l, dt, steps=400):
    """Integrate the sim_bridge contract in (x_l, v_l, x_Q, v_Q), attitude turning."""
    h = dt / steps

    def d(tau, y):
        f = thrust[:, None] * rotate_body(R, rates, tau)[:, :, 2]
        a_l, a_Q, _ = translational_accelerations(y[0], y[1], y[2], y[3], -f, M_L, mQ, l)
        return [y[1], a_l, y[3], a_Q]

    y, tau = [x_l, v_l, x_Q, v_Q], 0.0
    for _ in range(steps):
        k1 = d(tau, y)
        k2 = d(tau + h / 2, [a + h / 2 * b for a, b in zip(y, k1, strict=True)])
        k3 = d(tau + h / 2, [a + h / 2 * b for a, b in zip(y, k2, strict=True)])
        k4 = d(tau + h, [a + h * b for a, b in zip(y, k3, strict=True)])
        y = [a + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
             for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4, strict=True)]
        # project the quads back onto their cables (RK4 drifts by O(h^5))
        rel = y[0][None, :] - y[2]
        rel *= (l / np.linalg.norm(rel, axis=1))[:, None]
        y[2] = y[0][None, :] - rel
        tau += h
    return y


def test_prediction_matches_the_plant_over_a_control_period():
    n = 2
    mQ, l = np.array([1.5, 1.3]), np.array([1.0, 1.2])
    q = np.array([[0.0, 0.6, 0.8], [0.1, -0.6, 0.79]])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    dq = 0.5 * RNG.normal(size=(n, 3))
    dq -= np.einsum("ij,ij->i", dq, q)[:, None] * q
    R = rotate_body(np.stack([np.eye(3)] * n), 0.3 * RNG.normal(size=(n, 3)), 1.0)
    st = ControllerState.from_cables(2.0, np.array([0.1, 0.2, -1.0]), np.array([0.5, 0, 0.2]),
                                     q, dq, R, np.zeros((n, 3)), l)
    thrust = np.array([18.0, 21.0])
    rates = np.array([[0.5, -0.3, 0.2], [-0.2, 0.4, 0.0]])
    dt = 0.015
    pred = predict(st, dt, load_mass=M_L, quad_masses=mQ, cable_lengths=l, gravity=G,
                   thrust_n=thrust, body_rates=rates)
    ref = _plant_rk4(st.x_l, st.v_l, st.x_Q, st.v_Q, R, thrust, rates, mQ, l, dt)
    assert pred.t == pytest.approx(2.015)
    np.testing.assert_allclose(pred.x_l, ref[0], atol=1e-8)
    np.testing.assert_allclose(pred.v_l, ref[1], atol=1e-6)
    np.testing.assert_allclose(pred.x_Q, ref[2], atol=1e-7)
    np.testing.assert_allclose(pred.v_Q, ref[3], atol=1e-5)
    np.testing.assert_allclose(pred.R, rotate_body(R, rates, dt), atol=1e-12)
    # and the motion is real: the prediction differs from the measurement
    assert np.linalg.norm(pred.x_l - st.x_l) > 1e-3


def test_free_quad_prediction_is_ballistic_plus_thrust():
    R = np.stack([np.eye(3)])
    st = ControllerState.from_vehicles(0.0, np.zeros((1, 3)), np.array([[1.0, 0, 0]]), R,
                                       np.zeros((1, 3)))
    pred = predict(st, 0.1, load_mass=None, quad_masses=np.array([2.0]), cable_lengths=None,
                   gravity=G, thrust_n=np.array([2.0 * G + 4.0]), body_rates=np.zeros((1, 3)))
    np.testing.assert_allclose(pred.x_Q[0], [0.1, 0.0, -0.5 * 2.0 * 0.01], atol=1e-12)
    np.testing.assert_allclose(pred.v_Q[0], [1.0, 0.0, -0.2], atol=1e-12)


def test_controller_evaluates_on_the_predicted_state():
    cfg = config("cooperative", prediction_horizon_s=0.012)
    ctl = make_controller(cfg, Circle(2.0, np.pi / 2))
    q = np.array([[0.0, np.sqrt(0.5), np.sqrt(0.5)], [0.0, -np.sqrt(0.5), np.sqrt(0.5)]])
    R = np.stack([np.eye(3)] * 2)
    st = ControllerState.from_cables(1.0, np.array([2.0, 0, 0]), np.array([0, -3.0, 0]), q,
                                     np.zeros((2, 3)), R, np.zeros((2, 3)), np.ones(2))
    first = ctl.compute(st)
    assert first.t_eval == 1.0  # no command in effect yet: nothing to predict with
    pred = ctl.predict(st, 0.012)  # under the command now in effect (``first``)
    second = ctl.compute(st)
    assert second.t_eval == pytest.approx(1.012)
    plain = make_controller(config("cooperative"), Circle(2.0, np.pi / 2))
    np.testing.assert_allclose(second.thrust_vectors, plain.compute(pred).thrust_vectors)
    ctl.reset()
    assert ctl.compute(st).t_eval == 1.0
