"""Compiled core of the plant: the reduced model (3) of the paper plus rigid-body
attitude and motor lag, integrated with RK4 on a flat state vector, with the hybrid
cable and ground-contact events of ``hybrid`` between steps.

Why hand-written scalar code under Numba: the plant is a few dozen flops per body
and per step; NumPy's per-call overhead (about 1 us an operation) would cap the
1 kHz simulator far below the 200x real-time target, and no maintained library
integrates a cable-constrained multibody on S^2 x SO(3) (bench/physics.py has the
measurements). The state layout is in ``layout``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .hybrid import after_step, before_step, to_slack
from .layout import (
    AIRBORNE,
    LOAD_WIDTH,
    OFF_CONTACT,
    OFF_DQ,
    OFF_F,
    OFF_OMEGA,
    OFF_Q,
    OFF_QUAT,
    OFF_TAUT,
    QUAD_WIDTH,
    RESTING,
    state_width,
)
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
    S_GROUND,
    S_GROUND_FRICTION,
    S_LOAD_DRAG,
    S_LOAD_MASS,
)

__all__ = ["LOAD_WIDTH", "OFF_DQ", "OFF_F", "OFF_OMEGA", "OFF_Q", "OFF_QUAT", "OFF_TAUT",
           "QUAD_WIDTH", "advance", "evaluate", "rk4_step", "scratch", "state_width"]

_J0, _JINV0, _A0 = Q_J.start, Q_JINV.start, Q_ALLOC.start
_FMIN0, _FMAX0 = Q_FMIN.start, Q_FMAX.start
_W0 = 3  # wind offset in the scalar block


def scratch(n: int) -> np.ndarray:
    """Work space for ``rk4_step``: four stages, a trial state, tensions, forces."""
    return np.empty((7, state_width(n)))


@njit(cache=True)
def _solve3(a00, a01, a02, a10, a11, a12, a20, a21, a22, b0, b1, b2, x):
    """x = A^-1 b for a general 3 x 3 system, by Cramer's rule (into ``x``)."""
    c00 = a11 * a22 - a12 * a21
    c01 = a12 * a20 - a10 * a22
    c02 = a10 * a21 - a11 * a20
    det = a00 * c00 + a01 * c01 + a02 * c02
    x[0] = (b0 * c00 + b1 * (a02 * a21 - a01 * a22) + b2 * (a01 * a12 - a02 * a11)) / det
    x[1] = (b0 * c01 + b1 * (a00 * a22 - a02 * a20) + b2 * (a02 * a10 - a00 * a12)) / det
    x[2] = (b0 * c02 + b1 * (a01 * a20 - a00 * a21) + b2 * (a00 * a11 - a01 * a10)) / det


@njit(cache=True, inline="always")
def _solve_mq(m00, m01, m02, m11, m12, m22, r0, r1, r2, a):
    """a = M_q^-1 r for the symmetric positive definite M_q, by its adjugate (into ``a``)."""
    c00 = m11 * m22 - m12 * m12
    c01 = m12 * m02 - m01 * m22
    c02 = m01 * m12 - m11 * m02
    c11 = m00 * m22 - m02 * m02
    c12 = m01 * m02 - m00 * m12
    c22 = m00 * m11 - m01 * m01
    det = m00 * c00 + m01 * c01 + m02 * c02
    a[0] = (c00 * r0 + c01 * r1 + c02 * r2) / det
    a[1] = (c01 * r0 + c11 * r1 + c12 * r2) / det
    a[2] = (c02 * r0 + c12 * r1 + c22 * r2) / det


@njit(cache=True, inline="always")
def cable_accelerations(q, dq, F_quads, F_load, m_l, m_q, l, taut, contact, mu, v_l0, v_l1,
                        a_l, ddq, T):
    """Reduced model (3) over the taut cables, with the load free or on the ground.

    With ``F_i`` the non-cable force on quad i (thrust ``-T_Qi r_i``, weight, drag)
    and ``F_l`` that on the load, the taut constraint ``x_Qi = x_l - l_i q_i`` (1)
    gives ``M_q a_l = F_l + sum_i (q_i.F_i - m_i l_i |dq_i|^2) q_i + C`` with
    ``M_q = m_l I + sum_i m_i q_i q_i^T`` (sums over taut cables); for thrust plus
    gravity and no contact (C = 0) this is exactly (3)'s
    ``M_q (a_l - g e3) = -sum_i alpha_i q_i``. The tension follows from quad i's
    equation along its cable, ``T_i = m_i (q_i.a_l + l_i |dq_i|^2) - q_i.F_i``, and
    ``q_i'' = (a_l - a_i)/l_i`` with ``a_i = (F_i + T_i q_i)/m_i``; a slack cable
    carries nothing (its quad is a free body, not written here).

    The ground's force on a load in contact is ``C = (f_x, f_y, -N)`` with
    ``a_l,z = 0``: resting, ``a_l = 0`` and C whatever holds it; sliding, Coulomb's
    ``f = -mu N v_h/|v_h|`` (``v_l0``, ``v_l1``: the load's horizontal velocity).
    ``taut[i]``: 1 for a taut cable, 0 for a slack one. Writes a_l (3,), ddq (n, 3)
    for the taut cables, the tensions T (n,) and the ground's force in the last row
    of ``F_quads`` ((n + 1, 3): (N, f_x, f_y)). Scalar code: this runs four times per
    step.
    """
    n = q.shape[0]
    m00, m01, m02, m11, m12, m22 = m_l, 0.0, 0.0, m_l, 0.0, m_l
    r0, r1, r2 = F_load[0], F_load[1], F_load[2]
    for i in range(n):
        if taut[i] < 0.5:
            continue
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
    F_quads[n, 0], F_quads[n, 1], F_quads[n, 2] = 0.0, 0.0, 0.0
    if contact == AIRBORNE:
        _solve_mq(m00, m01, m02, m11, m12, m22, r0, r1, r2, a_l)
    elif contact == RESTING:
        a_l[0], a_l[1], a_l[2] = 0.0, 0.0, 0.0
        F_quads[n, 0], F_quads[n, 1], F_quads[n, 2] = r2, -r0, -r1
    else:  # sliding: unknowns a_x, a_y and N; the friction opposes the sliding velocity
        vh = np.sqrt(v_l0 * v_l0 + v_l1 * v_l1)
        if vh > 1e-12:
            u0, u1 = v_l0 / vh, v_l1 / vh
        else:  # starting to slide: along the pull
            rh = max(np.sqrt(r0 * r0 + r1 * r1), 1e-300)
            u0, u1 = r0 / rh, r1 / rh
        det = (m00 * (m11 - mu * u1 * m12) - m01 * (m01 - mu * u1 * m02)
               + mu * u0 * (m01 * m12 - m11 * m02))
        if det > 1e-9 * m00 * m11:
            _solve3(m00, m01, mu * u0, m01, m11, mu * u1, m02, m12, 1.0, r0, r1, r2, a_l)
            N = a_l[2]
            a_l[2] = 0.0
        else:  # Painleve's case (a taut cable pulling the slide up against friction):
            N = -1.0  # no consistent contact force; the load leaves the ground instead
            _solve_mq(m00, m01, m02, m11, m12, m22, r0, r1, r2, a_l)
        F_quads[n, 0], F_quads[n, 1], F_quads[n, 2] = N, -mu * N * u0, -mu * N * u1
    for i in range(n):
        if taut[i] < 0.5:
            T[i] = 0.0
            continue
        q0, q1, q2 = q[i, 0], q[i, 1], q[i, 2]
        w2 = dq[i, 0] * dq[i, 0] + dq[i, 1] * dq[i, 1] + dq[i, 2] * dq[i, 2]
        qa = q0 * a_l[0] + q1 * a_l[1] + q2 * a_l[2]
        qF = q0 * F_quads[i, 0] + q1 * F_quads[i, 1] + q2 * F_quads[i, 2]
        T[i] = m_q[i] * (qa + l[i] * w2) - qF
        for a in range(3):
            a_qa = (F_quads[i, a] + T[i] * q[i, a]) / m_q[i]
            ddq[i, a] = (a_l[a] - a_qa) / l[i]


@njit(cache=True)
def reduced_accelerations(q, dq, F_quads, F_load, m_l, m_q, l, a_l, ddq, T):
    """Model (3) with every cable taut and the load in the air (``cable_accelerations``)."""
    n = q.shape[0]
    F = np.empty((n + 1, 3))
    F[:n] = F_quads
    cable_accelerations(q, dq, F, F_load, m_l, m_q, l, np.ones(n), AIRBORNE, 0.0, 0.0, 0.0,
                        a_l, ddq, T)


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
def _free_body(s, b, out, thrust, rz0, rz1, rz2, drag, mass, g, scal):
    """Translational derivative of a quad flying free (no load, or its cable slack):
    its block's first six slots hold its position and velocity."""
    for a in range(3):
        out[b + OFF_Q + a] = s[b + OFF_DQ + a]
    out[b + OFF_DQ] = (-thrust * rz0 - drag * (s[b + OFF_DQ] - scal[_W0])) / mass
    out[b + OFF_DQ + 1] = (-thrust * rz1 - drag * (s[b + OFF_DQ + 1] - scal[_W0 + 1])) / mass
    out[b + OFF_DQ + 2] = (-thrust * rz2 - drag * (s[b + OFF_DQ + 2] - scal[_W0 + 2])) / mass + g


@njit(cache=True)
def derivative_free(s, motor_cmd, scal, qp, out, tensions):
    """ds/dt with no load: each quad a free rigid body; the translational block of
    quad i holds its position and velocity instead of q_i, dq_i."""
    n = qp.shape[0]
    g = scal[S_GRAVITY]
    for a in range(LOAD_WIDTH):
        out[a] = 0.0
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        tensions[i] = 0.0
        out[b + OFF_TAUT] = 0.0
        rz0, rz1, rz2, thrust = rotor_and_attitude_rates(s, b, motor_cmd, qp, i, out)
        _free_body(s, b, out, thrust, rz0, rz1, rz2, qp[i, Q_DRAG], qp[i, Q_MASS], g, scal)


@njit(cache=True)
def ground_contact(s, n, has_load, lengths):
    """Flat rigid ground at z = 0 (NED) for free bodies (load-free vehicles, quads on
    slack cables): no sinking, and a body pressed onto the ground stays at rest (no
    bounce, full friction). A quad on a taut cable reaching the ground lets its cable
    go (it stands there). Returns the number of cables that went slack."""
    changes = 0
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        if has_load and s[b + OFF_TAUT] > 0.5:
            if s[2] - lengths[i] * s[b + OFF_Q + 2] < 0.0:
                continue
            to_slack(s, i, lengths[i])
            changes += 1
        if s[b + OFF_Q + 2] >= 0.0:
            s[b + OFF_Q + 2] = 0.0
            if s[b + OFF_DQ + 2] >= 0.0:
                for a in range(3):
                    s[b + OFF_DQ + a] = 0.0
                    s[b + OFF_OMEGA + a] = 0.0
    return changes


@njit(cache=True)
def derivative(s, motor_cmd, scal, qp, out, tensions, F):
    """ds/dt for the flat state ``s`` with motor thrust commands held (N per motor).

    Writes the derivative into ``out`` and the cable tensions into ``tensions``;
    ``F`` (n + 1, 3) is scratch for the non-cable forces on the quads, and its last
    row receives the ground's force on the load (``cable_accelerations``).
    """
    n = qp.shape[0]
    m_l = scal[S_LOAD_MASS]
    g = scal[S_GRAVITY]
    c_l = scal[S_LOAD_DRAG]
    blocks = s[LOAD_WIDTH:].reshape((n, QUAD_WIDTH))
    d_blocks = out[LOAD_WIDTH:].reshape((n, QUAD_WIDTH))
    q = blocks[:, OFF_Q : OFF_Q + 3]
    dq = blocks[:, OFF_DQ : OFF_DQ + 3]
    taut = blocks[:, OFF_TAUT]  # 1 taut, 0 slack (a view: this runs four times a step)
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        out[b + OFF_TAUT] = 0.0
        rz0, rz1, rz2, thrust = rotor_and_attitude_rates(s, b, motor_cmd, qp, i, out)
        c = qp[i, Q_DRAG]
        if taut[i] < 0.5:
            _free_body(s, b, out, thrust, rz0, rz1, rz2, c, qp[i, Q_MASS], g, scal)
            continue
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
    out[OFF_CONTACT] = 0.0
    cable_accelerations(q, dq, F, (F_l0, F_l1, F_l2), m_l, qp[:, Q_MASS], qp[:, Q_CABLE], taut,
                        int(s[OFF_CONTACT]), scal[S_GROUND_FRICTION], s[3], s[4], out[3:6],
                        d_blocks[:, OFF_DQ : OFF_DQ + 3], tensions)
    if int(s[OFF_CONTACT]) != AIRBORNE:
        out[2] = 0.0  # on the ground: v_l,z = 0 and stays so


@njit(cache=True)
def project_to_manifold(s, n, has_load):
    """Put each taut q_i back on S^2, its dq_i in the tangent plane, and quaternions at
    unit norm."""
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        if has_load and s[b + OFF_TAUT] > 0.5:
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
    """The derivative of whichever model the params describe (``F``: (n + 1, 3) scratch)."""
    if has_load:
        derivative(s, motor_cmd, scal, qp, out, tensions, F)
    else:
        derivative_free(s, motor_cmd, scal, qp, out, tensions)


@njit(cache=True)
def rk4_step(s, motor_cmd, scal, qp, dt, has_load, tensions, work):
    """One RK4 step of length dt in place; ``tensions`` gets the values at the step's start.

    ``work`` is scratch space of shape (7, len(s)) (``scratch(n)``). The cable and
    contact modes are settled at the step's start (a cable that would push goes
    slack, a load pulled off the ground lifts) and held through the step; a slack
    cable reaching its length, or the load reaching the ground, is an impact resolved
    after it (``hybrid``). Returns the number of mode changes.
    """
    n = qp.shape[0]
    w = s.shape[0]
    k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4]
    t_stage = work[5, :n]
    F = work[6, : 3 * (n + 1)].reshape((n + 1, 3))
    evaluate(s, motor_cmd, scal, qp, has_load, k1, tensions, F)
    changes = 0
    if has_load:
        for _ in range(n + 2):  # each pass changes one mode; the modes settle within n + 2
            if not before_step(s, n, qp, scal, tensions, F[n]):
                break
            changes += 1
            evaluate(s, motor_cmd, scal, qp, has_load, k1, tensions, F)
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
    if has_load:
        changes += after_step(s, n, qp, scal, dt)
    if scal[S_GROUND] > 0.5:
        changes += ground_contact(s, n, has_load, qp[:, Q_CABLE])
    return changes


@njit(cache=True)
def advance(s, motor_cmd, scal, qp, dt, steps, has_load, tensions):
    """``steps`` RK4 steps with the motor command held; returns the mode changes."""
    work = np.empty((7, s.shape[0]))
    changes = 0
    for _ in range(steps):
        changes += rk4_step(s, motor_cmd, scal, qp, dt, has_load, tensions, work)
    return changes
