"""The plant against an independent Newton + constraint-force formulation."""

import numpy as np
import pytest

from sim_bridge.physics import (
    CoupledSimulator,
    PhysicsParams,
    SystemState,
    translational_accelerations,
)
from sim_bridge.physics.kernel import LOAD_WIDTH, QUAD_WIDTH, evaluate
from sim_bridge.physics.rotations import quat_to_matrix

from .conftest import GRAVITY, make_quad
from .reference_model import newton_constraint_accelerations


def random_unit(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def random_tangent(rng, q, scale):
    w = rng.normal(size=q.shape) * scale
    return w - np.sum(w * q, axis=1, keepdims=True) * q


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_translational_accelerations_match_newton_constraint_model(n, rng):
    for _ in range(50):
        m_l = rng.uniform(0.1, 3.0)
        m_q = rng.uniform(0.5, 3.0, size=n)
        L = rng.uniform(0.3, 3.0, size=n)
        x_l = rng.normal(size=3) * 5
        v_l = rng.normal(size=3) * 2
        q = random_unit(rng, n)
        dq = random_tangent(rng, q, 2.0)
        x_q = x_l - L[:, None] * q
        v_q = v_l - L[:, None] * dq
        thrust = rng.normal(size=(n, 3)) * 20
        a_l, a_q, T = translational_accelerations(x_l, v_l, x_q, v_q, thrust, m_l, m_q, L)
        F_quads = thrust + np.outer(m_q, [0, 0, GRAVITY])
        ref_al, ref_aq, ref_T = newton_constraint_accelerations(
            x_l, v_l, x_q, v_q, F_quads, np.array([0, 0, m_l * GRAVITY]), m_l, m_q)
        scale = 1.0 + np.abs(ref_aq).max()
        np.testing.assert_allclose(a_l, ref_al, atol=1e-9 * scale, rtol=0)
        np.testing.assert_allclose(a_q, ref_aq, atol=1e-9 * scale, rtol=0)
        np.testing.assert_allclose(T, ref_T, atol=1e-9 * (1 + np.abs(ref_T).max()), rtol=0)


def test_paper_model_3_as_printed(rng):
    """Model (3): M_q (v_l' - g e3) = -sum alpha_i q_i,
    alpha_i = q_i.T_Qi r_i + m_i l_i |q_i'|^2."""
    n = 2
    m_l, m_q, L = 0.5, np.array([1.5, 1.2]), np.array([1.0, 0.8])
    q = random_unit(rng, n)
    dq = random_tangent(rng, q, 1.0)
    x_l, v_l = np.zeros(3), rng.normal(size=3)
    thrust_mag = np.array([18.0, 15.0])
    r = random_unit(rng, n)
    a_l, a_q, _ = translational_accelerations(x_l, v_l, x_l - L[:, None] * q,
                                              v_l - L[:, None] * dq, -thrust_mag[:, None] * r,
                                              m_l, m_q, L)
    M_q = m_l * np.eye(3) + sum(m_q[i] * np.outer(q[i], q[i]) for i in range(n))
    alpha = np.array([q[i] @ (thrust_mag[i] * r[i]) + m_q[i] * L[i] * dq[i] @ dq[i]
                      for i in range(n)])
    expected = GRAVITY * np.array([0, 0, 1]) - np.linalg.solve(M_q, (alpha[:, None] * q).sum(0))
    np.testing.assert_allclose(a_l, expected, atol=1e-12)
    ddq = (a_l[None, :] - a_q) / L[:, None]
    for i in range(n):
        Pi = np.eye(3) - np.outer(q[i], q[i])
        printed = (-(dq[i] @ dq[i]) * q[i] + Pi @ (thrust_mag[i] * r[i] / m_q[i]
                   - np.linalg.solve(M_q, (alpha[:, None] * q).sum(0))) / L[i])
        np.testing.assert_allclose(ddq[i], printed, atol=1e-10)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_full_kernel_derivative_matches_reference(n, rng):
    """The compiled derivative (thrust from attitude and rotor thrusts, drag, wind)."""
    quads = tuple(make_quad(cable_length=float(rng.uniform(0.5, 2)), drag_coeff=0.1)
                  for _ in range(n))
    wind = np.array([1.0, -2.0, 0.3])
    params = PhysicsParams(quads=quads, load_mass=0.7, load_drag_coeff=0.05, wind_velocity=wind)
    q = random_unit(rng, n)
    quat = random_unit(rng, n)
    quat = np.column_stack([np.abs(rng.normal(size=n)), rng.normal(size=(n, 3))])
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    state = SystemState(x_l=rng.normal(size=3), v_l=rng.normal(size=3), q=q,
                        dq=random_tangent(rng, q, 1.5), quat=quat,
                        omega=rng.normal(size=(n, 3)), motor_thrust=rng.uniform(1, 7, (n, 4)))
    sim = CoupledSimulator(params, state)
    out = np.empty_like(sim.state_vector)
    tensions = np.empty(n)
    scal, qp = params.packed()
    evaluate(state.to_vector(), state.motor_thrust, scal, qp, True, out, tensions,
             np.empty((n + 1, 3)))
    L = params.cable_lengths
    x_q, v_q = state.quad_positions(L), state.quad_velocities(L)
    F_quads = np.empty((n, 3))
    for i, quad in enumerate(quads):
        r = quat_to_matrix(quat[i])[:, 2]
        F_quads[i] = (-state.motor_thrust[i].sum() * r + quad.mass * GRAVITY * np.array([0, 0, 1])
                      - 0.1 * (v_q[i] - wind))
    F_load = 0.7 * GRAVITY * np.array([0, 0, 1]) - 0.05 * (state.v_l - wind)
    ref_al, ref_aq, ref_T = newton_constraint_accelerations(
        state.x_l, state.v_l, x_q, v_q, F_quads, F_load, 0.7, params.quad_masses)
    np.testing.assert_allclose(out[3:6], ref_al, atol=1e-9 * (1 + np.abs(ref_al).max()))
    np.testing.assert_allclose(tensions, ref_T, atol=1e-9 * (1 + np.abs(ref_T).max()))
    # Rigid-body rotation: J omega' = tau - omega x J omega, tau from the quad-X geometry.
    for i, quad in enumerate(quads):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        wrench = quad.allocation @ state.motor_thrust[i]
        w = state.omega[i]
        expected = np.linalg.solve(quad.inertia, wrench[1:] - np.cross(w, quad.inertia @ w))
        np.testing.assert_allclose(out[b + 10 : b + 13], expected, atol=1e-10)
        ddq = (out[3:6] - ref_aq[i]) / L[i]
        np.testing.assert_allclose(out[b + 3 : b + 6], ddq, atol=1e-8 * (1 + np.abs(ddq).max()))
