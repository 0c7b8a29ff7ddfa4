"""Compiled core of the plant: the reduced model (3) of the paper plus rigid-body
attitude and motor lag, integrated with RK4 on a flat state vector.

Why hand-written scalar code under Numba: the plant is a few dozen flops per body
and per step; NumPy's per-call overhead (about 1 us an operation) would cap the
1 kHz simulator far below the 200x real-time target, and no maintained library
integrates a cable-constrained multibody on S^2 x SO(3) (bench/physics.py has the
measurements).

State layout (``state_width(n)`` floats): ``x_l(3) v_l(3)`` then per quadrotor
``q(3) dq(3) quat(4: w x y z, body FRD -> NED) omega(3, body FRD) f(4, motor N)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .params import (
    Q_ALLOC,
    Q_CABLE,
    Q_DRAG,
    Q_FMAX,
    Q_FMIN,
    Q_J,
    Q_JINV,
    Q_MASS,
    Q_MOTOR_TAU,
    S_GRAVITY,
    S_LOAD_DRAG,
    S_LOAD_MASS,
)

LOAD_WIDTH = 6
QUAD_WIDTH = 17
OFF_Q, OFF_DQ, OFF_QUAT, OFF_OMEGA, OFF_F = 0, 3, 6, 10, 13

_J0, _JINV0, _A0 = Q_J.start, Q_JINV.start, Q_ALLOC.start
_FMIN0, _FMAX0 = Q_FMIN.start, Q_FMAX.start
_W0 = 3  # wind offset in the scalar block


def state_width(n: int) -> int:
    return LOAD_WIDTH + QUAD_WIDTH * n


def scratch(n: int) -> np.ndarray:
    """Work space for ``rk4_step``: four stages, a trial state, tensions, forces."""
    return np.empty((7, state_width(n)))


@njit(cache=True)
def reduced_accelerations(q, dq, F_quads, F_load, m_l, m_q, l, a_l, ddq, T):
    """Reduced model (3) generalised to arbitrary external forces.

    With ``F_i`` the non-cable force on quad i (thrust ``-T_Qi r_i``, weight, drag)
    and ``F_l`` that on the load, the taut constraint ``x_Qi = x_l - l_i q_i`` (1)
    gives ``M_q a_l = F_l + sum_i (q_i.F_i - m_i l_i |dq_i|^2) q_i`` with
    ``M_q = m_l I + sum_i m_i q_i q_i^T``; for thrust plus gravity this is exactly
    (3)'s ``M_q (a_l - g e3) = -sum_i alpha_i q_i``. The tension follows from quad
    i's equation along its cable, ``T_i = m_i (q_i.a_l + l_i |dq_i|^2) - q_i.F_i``,
    and ``q_i'' = (a_l - a_i)/l_i`` with ``a_i = (F_i + T_i q_i)/m_i``.

    Writes a_l (3,), ddq (n, 3) and the tensions T (n,) in place (scalar code: no
    temporaries, this runs four times per step).
    """
    n = q.shape[0]
    m00, m01, m02, m11, m12, m22 = m_l, 0.0, 0.0, m_l, 0.0, m_l
    r0, r1, r2 = F_load[0], F_load[1], F_load[2]
    for i in range(n):
        q0, q1, q2 = q[i, 0], q[i, 1], q[i, 2]
        w2 = dq[i, 0] * dq[i, 0] + dq[i, 1] * dq[i, 1] + dq[i, 2] * dq[i, 2]
        c = q0 * F_quads[i, 0] + q1 * F_quads[i, 1] + q2 * F_quads[i, 2] - m_q[i] * l[i] * w2
        r0 += c * q0
        r1 += c * q1
        r2 += c * q2
        m = m_q[i]
        m00 += m * q0 * q0
        m01 += m * q0 * q1
        m02 += m * q0 * q2
        m11 += m * q1 * q1
        m12 += m * q1 * q2
        m22 += m * q2 * q2
    # M_q is symmetric positive definite: solve by its adjugate.
    c00 = m11 * m22 - m12 * m12
    c01 = m12 * m02 - m01 * m22
    c02 = m01 * m12 - m11 * m02
    c11 = m00 * m22 - m02 * m02
    c12 = m01 * m02 - m00 * m12
    c22 = m00 * m11 - m01 * m01
    det = m00 * c00 + m01 * c01 + m02 * c02
    a_l[0] = (c00 * r0 + c01 * r1 + c02 * r2) / det
    a_l[1] = (c01 * r0 + c11 * r1 + c12 * r2) / det
    a_l[2] = (c02 * r0 + c12 * r1 + c22 * r2) / det
    for i in range(n):
        q0, q1, q2 = q[i, 0], q[i, 1], q[i, 2]
        w2 = dq[i, 0] * dq[i, 0] + dq[i, 1] * dq[i, 1] + dq[i, 2] * dq[i, 2]
        qa = q0 * a_l[0] + q1 * a_l[1] + q2 * a_l[2]
        qF = q0 * F_quads[i, 0] + q1 * F_quads[i, 1] + q2 * F_quads[i, 2]
        T[i] = m_q[i] * (qa + l[i] * w2) - qF
        for a in range(3):
            a_qa = (F_quads[i, a] + T[i] * q[i, a]) / m_q[i]
            ddq[i, a] = (a_l[a] - a_qa) / l[i]


@njit(cache=True)
def rotor_and_attitude_rates(s, b, motor_cmd, qp, i, out):
    """Rotational and motor part of quad i's derivative (its block starts at ``b``).

    Writes quat', omega' and f' into ``out``; returns the body z axis r_i in NED
    and the collective thrust T_Qi of the actual rotor thrusts, ``[T, tau] = B f``.
    """
    f0, f1, f2, f3 = s[b + OFF_F], s[b + OFF_F + 1], s[b + OFF_F + 2], s[b + OFF_F + 3]
    A = _A0
    thrust = qp[i, A] * f0 + qp[i, A + 1] * f1 + qp[i, A + 2] * f2 + qp[i, A + 3] * f3
    tx = qp[i, A + 4] * f0 + qp[i, A + 5] * f1 + qp[i, A + 6] * f2 + qp[i, A + 7] * f3
    ty = qp[i, A + 8] * f0 + qp[i, A + 9] * f1 + qp[i, A + 10] * f2 + qp[i, A + 11] * f3
    tz = qp[i, A + 12] * f0 + qp[i, A + 13] * f1 + qp[i, A + 14] * f2 + qp[i, A + 15] * f3
    o = b + OFF_QUAT
    qw, qx, qy, qz = s[o], s[o + 1], s[o + 2], s[o + 3]
    rz0 = 2.0 * (qx * qz + qw * qy)
    rz1 = 2.0 * (qy * qz - qw * qx)
    rz2 = 1.0 - 2.0 * (qx * qx + qy * qy)
    # Attitude: quat' = 1/2 quat (x) (0, omega); J omega' = tau - omega x J omega.
    w0, w1, w2 = s[b + OFF_OMEGA], s[b + OFF_OMEGA + 1], s[b + OFF_OMEGA + 2]
    out[o] = 0.5 * (-qx * w0 - qy * w1 - qz * w2)
    out[o + 1] = 0.5 * (qw * w0 + qy * w2 - qz * w1)
    out[o + 2] = 0.5 * (qw * w1 + qz * w0 - qx * w2)
    out[o + 3] = 0.5 * (qw * w2 + qx * w1 - qy * w0)
    J = _J0
    Jw0 = qp[i, J] * w0 + qp[i, J + 1] * w1 + qp[i, J + 2] * w2
    Jw1 = qp[i, J + 3] * w0 + qp[i, J + 4] * w1 + qp[i, J + 5] * w2
    Jw2 = qp[i, J + 6] * w0 + qp[i, J + 7] * w1 + qp[i, J + 8] * w2
    n0 = tx - (w1 * Jw2 - w2 * Jw1)
    n1 = ty - (w2 * Jw0 - w0 * Jw2)
    n2 = tz - (w0 * Jw1 - w1 * Jw0)
    K = _JINV0
    out[b + OFF_OMEGA] = qp[i, K] * n0 + qp[i, K + 1] * n1 + qp[i, K + 2] * n2
    out[b + OFF_OMEGA + 1] = qp[i, K + 3] * n0 + qp[i, K + 4] * n1 + qp[i, K + 5] * n2
    out[b + OFF_OMEGA + 2] = qp[i, K + 6] * n0 + qp[i, K + 7] * n1 + qp[i, K + 8] * n2
    # Motors: first-order lag towards the command clipped to the rotor's range.
    for k in range(4):
        cmd = min(max(motor_cmd[i, k], qp[i, _FMIN0 + k]), qp[i, _FMAX0 + k])
        out[b + OFF_F + k] = (cmd - s[b + OFF_F + k]) / qp[i, Q_MOTOR_TAU]
    return rz0, rz1, rz2, thrust


@njit(cache=True)
def derivative_free(s, motor_cmd, scal, qp, out, tensions):
    """ds/dt with no load: each quad a free rigid body; the translational block of
    quad i holds its position and velocity instead of q_i, dq_i."""
    n = qp.shape[0]
    g = scal[S_GRAVITY]
    for a in range(6):
        out[a] = 0.0
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        tensions[i] = 0.0
        rz0, rz1, rz2, thrust = rotor_and_attitude_rates(s, b, motor_cmd, qp, i, out)
        c = qp[i, Q_DRAG]
        m = qp[i, Q_MASS]
        for a in range(3):
            out[b + OFF_Q + a] = s[b + OFF_DQ + a]
        out[b + OFF_DQ] = (-thrust * rz0 - c * (s[b + OFF_DQ] - scal[_W0])) / m
        out[b + OFF_DQ + 1] = (-thrust * rz1 - c * (s[b + OFF_DQ + 1] - scal[_W0 + 1])) / m
        out[b + OFF_DQ + 2] = (-thrust * rz2 - c * (s[b + OFF_DQ + 2] - scal[_W0 + 2])) / m + g


@njit(cache=True)
def ground_contact(s, n):
    """Flat rigid ground at z = 0 (NED) for load-free bodies: no sinking, and a body
    pressed onto the ground stays at rest (no bounce, full friction)."""
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        if s[b + OFF_Q + 2] >= 0.0:
            s[b + OFF_Q + 2] = 0.0
            if s[b + OFF_DQ + 2] >= 0.0:
                for a in range(3):
                    s[b + OFF_DQ + a] = 0.0
                    s[b + OFF_OMEGA + a] = 0.0


@njit(cache=True)
def derivative(s, motor_cmd, scal, qp, out, tensions, F):
    """ds/dt for the flat state ``s`` with motor thrust commands held (N per motor).

    Writes the derivative into ``out`` and the cable tensions into ``tensions``;
    ``F`` (n, 3) is scratch for the non-cable forces on the quads.
    """
    n = qp.shape[0]
    m_l = scal[S_LOAD_MASS]
    g = scal[S_GRAVITY]
    c_l = scal[S_LOAD_DRAG]
    blocks = s[LOAD_WIDTH:].reshape((n, QUAD_WIDTH))
    d_blocks = out[LOAD_WIDTH:].reshape((n, QUAD_WIDTH))
    q = blocks[:, OFF_Q : OFF_Q + 3]
    dq = blocks[:, OFF_DQ : OFF_DQ + 3]
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        rz0, rz1, rz2, thrust = rotor_and_attitude_rates(s, b, motor_cmd, qp, i, out)
        c = qp[i, Q_DRAG]
        l_i = qp[i, Q_CABLE]
        F[i, 0] = -thrust * rz0 - c * (s[3] - l_i * dq[i, 0] - scal[_W0])
        F[i, 1] = -thrust * rz1 - c * (s[4] - l_i * dq[i, 1] - scal[_W0 + 1])
        F[i, 2] = -thrust * rz2 - c * (s[5] - l_i * dq[i, 2] - scal[_W0 + 2]) + qp[i, Q_MASS] * g
        for a in range(3):
            out[b + OFF_Q + a] = dq[i, a]
    F_l0 = -c_l * (s[3] - scal[_W0])
    F_l1 = -c_l * (s[4] - scal[_W0 + 1])
    F_l2 = -c_l * (s[5] - scal[_W0 + 2]) + m_l * g
    for a in range(3):
        out[a] = s[3 + a]
    reduced_accelerations(q, dq, F, (F_l0, F_l1, F_l2), m_l, qp[:, Q_MASS], qp[:, Q_CABLE],
                          out[3:6], d_blocks[:, OFF_DQ : OFF_DQ + 3], tensions)


@njit(cache=True)
def project_to_manifold(s, n, has_load):
    """Put q_i back on S^2, dq_i in its tangent plane, and quaternions at unit norm."""
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        if has_load:
            nq = np.sqrt(s[b] ** 2 + s[b + 1] ** 2 + s[b + 2] ** 2)
            for a in range(3):
                s[b + a] /= nq
            radial = s[b] * s[b + 3] + s[b + 1] * s[b + 4] + s[b + 2] * s[b + 5]
            for a in range(3):
                s[b + OFF_DQ + a] -= radial * s[b + a]
        o = b + OFF_QUAT
        nquat = np.sqrt(s[o] ** 2 + s[o + 1] ** 2 + s[o + 2] ** 2 + s[o + 3] ** 2)
        sign = 1.0 if s[o] >= 0.0 else -1.0  # keep w >= 0: one quaternion per attitude
        for a in range(4):
            s[o + a] *= sign / nquat


@njit(cache=True)
def evaluate(s, motor_cmd, scal, qp, has_load, out, tensions, F):
    """The derivative of whichever model the params describe (``F``: (n, 3) scratch)."""
    if has_load:
        derivative(s, motor_cmd, scal, qp, out, tensions, F)
    else:
        derivative_free(s, motor_cmd, scal, qp, out, tensions)


@njit(cache=True)
def rk4_step(s, motor_cmd, scal, qp, dt, has_load, tensions, work):
    """One RK4 step of length dt in place; ``tensions`` gets the values at the step's start.

    ``work`` is scratch space of shape (7, len(s)) (``scratch(n)``). Returns -1 after a step, or,
    without stepping, the index of the first cable whose tension is negative at
    the step's start.
    """
    n = qp.shape[0]
    w = s.shape[0]
    k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4]
    t_stage = work[5, :n]
    F = work[6, : 3 * n].reshape((n, 3))
    evaluate(s, motor_cmd, scal, qp, has_load, k1, tensions, F)
    for i in range(n):
        if tensions[i] < 0.0:
            return i  # the taut model no longer holds: do not step
    for j in range(w):
        tmp[j] = s[j] + 0.5 * dt * k1[j]
    evaluate(tmp, motor_cmd, scal, qp, has_load, k2, t_stage, F)
    for j in range(w):
        tmp[j] = s[j] + 0.5 * dt * k2[j]
    evaluate(tmp, motor_cmd, scal, qp, has_load, k3, t_stage, F)
    for j in range(w):
        tmp[j] = s[j] + dt * k3[j]
    evaluate(tmp, motor_cmd, scal, qp, has_load, k4, t_stage, F)
    for j in range(w):
        s[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    project_to_manifold(s, n, has_load)
    if not has_load:
        ground_contact(s, n)
    return -1


@njit(cache=True)
def advance(s, motor_cmd, scal, qp, dt, steps, has_load, tensions):
    """``steps`` RK4 steps with the motor command held; stops before a slack cable.

    Returns (steps taken, slack cable index or -1).
    """
    work = np.empty((7, s.shape[0]))
    for k in range(steps):
        slack = rk4_step(s, motor_cmd, scal, qp, dt, has_load, tensions, work)
        if slack >= 0:
            return k, slack
    return steps, -1
