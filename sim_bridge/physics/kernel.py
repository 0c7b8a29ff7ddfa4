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


@njit(cache=True)
def solve3(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve a 3x3 system by the adjugate (M is symmetric positive definite here)."""
    c00 = M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1]
    c01 = M[1, 2] * M[2, 0] - M[1, 0] * M[2, 2]
    c02 = M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]
    c10 = M[0, 2] * M[2, 1] - M[0, 1] * M[2, 2]
    c11 = M[0, 0] * M[2, 2] - M[0, 2] * M[2, 0]
    c12 = M[0, 1] * M[2, 0] - M[0, 0] * M[2, 1]
    c20 = M[0, 1] * M[1, 2] - M[0, 2] * M[1, 1]
    c21 = M[0, 2] * M[1, 0] - M[0, 0] * M[1, 2]
    c22 = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    det = M[0, 0] * c00 + M[0, 1] * c01 + M[0, 2] * c02
    x = np.empty(3)
    x[0] = (c00 * b[0] + c10 * b[1] + c20 * b[2]) / det
    x[1] = (c01 * b[0] + c11 * b[1] + c21 * b[2]) / det
    x[2] = (c02 * b[0] + c12 * b[1] + c22 * b[2]) / det
    return x


@njit(cache=True)
def reduced_accelerations(q, dq, F_quads, F_load, m_l, m_q, l):
    """Reduced model (3) generalised to arbitrary external forces.

    With ``F_i`` the non-cable force on quad i (thrust ``-T_Qi r_i``, weight, drag)
    and ``F_l`` that on the load, the taut constraint ``x_Qi = x_l - l_i q_i`` (1)
    gives ``M_q a_l = F_l + sum_i (q_i.F_i - m_i l_i |dq_i|^2) q_i`` with
    ``M_q = m_l I + sum_i m_i q_i q_i^T``; for thrust plus gravity this is exactly
    (3)'s ``M_q (a_l - g e3) = -sum_i alpha_i q_i``. The tension follows from quad
    i's equation along its cable, ``T_i = m_i (q_i.a_l + l_i |dq_i|^2) - q_i.F_i``,
    and ``q_i'' = (a_l - a_i)/l_i``.

    Returns (a_l (3,), a_quads (n, 3), ddq (n, 3), tensions (n,)).
    """
    n = q.shape[0]
    M = np.zeros((3, 3))
    rhs = np.empty(3)
    for k in range(3):
        M[k, k] = m_l
        rhs[k] = F_load[k]
    for i in range(n):
        w2 = dq[i, 0] ** 2 + dq[i, 1] ** 2 + dq[i, 2] ** 2
        qF = q[i, 0] * F_quads[i, 0] + q[i, 1] * F_quads[i, 1] + q[i, 2] * F_quads[i, 2]
        s = qF - m_q[i] * l[i] * w2
        for a in range(3):
            rhs[a] += s * q[i, a]
            for b in range(3):
                M[a, b] += m_q[i] * q[i, a] * q[i, b]
    a_l = solve3(M, rhs)
    a_q = np.empty((n, 3))
    ddq = np.empty((n, 3))
    T = np.empty(n)
    for i in range(n):
        w2 = dq[i, 0] ** 2 + dq[i, 1] ** 2 + dq[i, 2] ** 2
        qa = q[i, 0] * a_l[0] + q[i, 1] * a_l[1] + q[i, 2] * a_l[2]
        qF = q[i, 0] * F_quads[i, 0] + q[i, 1] * F_quads[i, 1] + q[i, 2] * F_quads[i, 2]
        T[i] = m_q[i] * (qa + l[i] * w2) - qF
        for a in range(3):
            a_q[i, a] = (F_quads[i, a] + T[i] * q[i, a]) / m_q[i]
            ddq[i, a] = (a_l[a] - a_q[i, a]) / l[i]
    return a_l, a_q, ddq, T


@njit(cache=True)
def body_z_axis(quat):
    """Third column of R(quat): the body z axis r = R e3 in NED."""
    w, x, y, z = quat[0], quat[1], quat[2], quat[3]
    r = np.empty(3)
    r[0] = 2.0 * (x * z + w * y)
    r[1] = 2.0 * (y * z - w * x)
    r[2] = 1.0 - 2.0 * (x * x + y * y)
    return r


@njit(cache=True)
def rotor_and_attitude_rates(s, b, motor_cmd, qp, i, out):
    """Rotational and motor part of quad i's derivative (its block starts at ``b``).

    Writes quat', omega' and f' into ``out``; returns (body z axis r_i in NED,
    collective thrust T_Qi) from the actual rotor thrusts, ``[T, tau] = B f``.
    """
    wrench = np.zeros(4)
    for r in range(4):
        for c in range(4):
            wrench[r] += qp[i, _A0 + 4 * r + c] * s[b + OFF_F + c]
    quat = s[b + OFF_QUAT : b + OFF_QUAT + 4]
    rz = body_z_axis(quat)
    # Attitude: quat' = 1/2 quat (x) (0, omega); J omega' = tau - omega x J omega.
    w0, w1, w2 = s[b + OFF_OMEGA], s[b + OFF_OMEGA + 1], s[b + OFF_OMEGA + 2]
    qw, qx, qy, qz = quat[0], quat[1], quat[2], quat[3]
    out[b + OFF_QUAT + 0] = 0.5 * (-qx * w0 - qy * w1 - qz * w2)
    out[b + OFF_QUAT + 1] = 0.5 * (qw * w0 + qy * w2 - qz * w1)
    out[b + OFF_QUAT + 2] = 0.5 * (qw * w1 + qz * w0 - qx * w2)
    out[b + OFF_QUAT + 3] = 0.5 * (qw * w2 + qx * w1 - qy * w0)
    Jw = np.zeros(3)
    for r in range(3):
        Jw[r] = qp[i, _J0 + 3 * r] * w0 + qp[i, _J0 + 3 * r + 1] * w1 + qp[i, _J0 + 3 * r + 2] * w2
    net = np.empty(3)
    net[0] = wrench[1] - (w1 * Jw[2] - w2 * Jw[1])
    net[1] = wrench[2] - (w2 * Jw[0] - w0 * Jw[2])
    net[2] = wrench[3] - (w0 * Jw[1] - w1 * Jw[0])
    for r in range(3):
        out[b + OFF_OMEGA + r] = (
            qp[i, _JINV0 + 3 * r] * net[0]
            + qp[i, _JINV0 + 3 * r + 1] * net[1]
            + qp[i, _JINV0 + 3 * r + 2] * net[2]
        )
    # Motors: first-order lag towards the command clipped to the rotor's range.
    for k in range(4):
        cmd = min(max(motor_cmd[i, k], qp[i, _FMIN0 + k]), qp[i, _FMAX0 + k])
        out[b + OFF_F + k] = (cmd - s[b + OFF_F + k]) / qp[i, Q_MOTOR_TAU]
    return rz, wrench[0]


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
        rz, thrust = rotor_and_attitude_rates(s, b, motor_cmd, qp, i, out)
        for a in range(3):
            drag = -qp[i, Q_DRAG] * (s[b + OFF_DQ + a] - scal[_W0 + a])
            out[b + OFF_Q + a] = s[b + OFF_DQ + a]
            out[b + OFF_DQ + a] = (-thrust * rz[a] + drag) / qp[i, Q_MASS]
        out[b + OFF_DQ + 2] += g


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
def derivative(s, motor_cmd, scal, qp, out, tensions):
    """ds/dt for the flat state ``s`` with motor thrust commands held (N per motor).

    Writes the derivative into ``out`` and the cable tensions into ``tensions``.
    """
    n = qp.shape[0]
    m_l = scal[S_LOAD_MASS]
    g = scal[S_GRAVITY]
    c_l = scal[S_LOAD_DRAG]
    q = np.empty((n, 3))
    dq = np.empty((n, 3))
    F = np.empty((n, 3))
    m_q = np.empty(n)
    l = np.empty(n)
    F_l = np.empty(3)
    for a in range(3):
        F_l[a] = -c_l * (s[3 + a] - scal[_W0 + a])
    F_l[2] += m_l * g
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        m_q[i] = qp[i, Q_MASS]
        l[i] = qp[i, Q_CABLE]
        for a in range(3):
            q[i, a] = s[b + OFF_Q + a]
            dq[i, a] = s[b + OFF_DQ + a]
        rz, thrust = rotor_and_attitude_rates(s, b, motor_cmd, qp, i, out)
        for a in range(3):
            v_qa = s[3 + a] - l[i] * dq[i, a]
            F[i, a] = -thrust * rz[a] - qp[i, Q_DRAG] * (v_qa - scal[_W0 + a])
        F[i, 2] += m_q[i] * g
    a_l, _a_q, ddq, T = reduced_accelerations(q, dq, F, F_l, m_l, m_q, l)
    for a in range(3):
        out[a] = s[3 + a]
        out[3 + a] = a_l[a]
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        tensions[i] = T[i]
        for a in range(3):
            out[b + OFF_Q + a] = dq[i, a]
            out[b + OFF_DQ + a] = ddq[i, a]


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
def evaluate(s, motor_cmd, scal, qp, has_load, out, tensions):
    if has_load:
        derivative(s, motor_cmd, scal, qp, out, tensions)
    else:
        derivative_free(s, motor_cmd, scal, qp, out, tensions)


@njit(cache=True)
def rk4_step(s, motor_cmd, scal, qp, dt, has_load, tensions, work):
    """One RK4 step of length dt in place; ``tensions`` gets the values at the step's start.

    ``work`` is scratch space of shape (5, len(s)). Returns -1 after a step, or,
    without stepping, the index of the first cable whose tension is negative at
    the step's start.
    """
    n = qp.shape[0]
    w = s.shape[0]
    k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4]
    t_stage = np.empty(n)
    evaluate(s, motor_cmd, scal, qp, has_load, k1, tensions)
    for i in range(n):
        if tensions[i] < 0.0:
            return i  # the taut model no longer holds: do not step
    for j in range(w):
        tmp[j] = s[j] + 0.5 * dt * k1[j]
    evaluate(tmp, motor_cmd, scal, qp, has_load, k2, t_stage)
    for j in range(w):
        tmp[j] = s[j] + 0.5 * dt * k2[j]
    evaluate(tmp, motor_cmd, scal, qp, has_load, k3, t_stage)
    for j in range(w):
        tmp[j] = s[j] + dt * k3[j]
    evaluate(tmp, motor_cmd, scal, qp, has_load, k4, t_stage)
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
    work = np.empty((5, s.shape[0]))
    for k in range(steps):
        slack = rk4_step(s, motor_cmd, scal, qp, dt, has_load, tensions, work)
        if slack >= 0:
            return k, slack
    return steps, -1
