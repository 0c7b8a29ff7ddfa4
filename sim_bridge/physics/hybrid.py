"""Hybrid cables and the load's ground contact: the events between RK4 steps.

A cable is taut (the reduced model (3), its quad on the sphere ``x_Qi = x_l - l_i q_i``)
or slack (quad and load free, ``|x_l - x_Qi| < l_i``); the load is in the air,
resting on the ground (z = 0, NED) or sliding on it. The modes live in the state
vector (``layout``) and change only between steps:

- before a step, with the forces of that instant: a taut cable whose tension would be
  negative goes slack (the most negative first, then the forces again, since one
  cable letting go changes the others); a load whose ground force would pull lifts
  off; a resting load pulled past static friction starts to slide;
- after a step: a slack cable at its length, the load reaching the ground, or a
  sliding load coming to rest is an impact. The velocity jump is the one impulsive
  constraint problem of all constraints in force (taut cables, the new ones, the
  ground, and, to stop, the load's horizontal velocity): impulses ``Lambda >= 0``
  with ``v+ = v- - M^-1 G^T Lambda`` and ``G v+ = -e G v-`` on the impacting rows
  (Newton's restitution; ``e`` = 0 by default, so the cable stays taut), 0 on the
  others, solved by an active set: a row whose impulse would push lets go instead.

Why by hand: no maintained library resolves impacts of a cable-suspended multibody in
reduced coordinates inside a compiled 1 kHz step (RotorTM, which simulates the same
switching, is a MATLAB/ROS program, not a library). Events are located to the step
(1 ms): a slack cable overshoots its length by at most its closing speed times dt
before the impact puts the quad back on the sphere.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .layout import (
    AIRBORNE,
    LOAD_WIDTH,
    OFF_CONTACT,
    OFF_DQ,
    OFF_Q,
    OFF_TAUT,
    QUAD_WIDTH,
    RESTING,
    SLIDING,
)
from .params import (
    Q_CABLE,
    Q_MASS,
    S_CABLE_RESTITUTION,
    S_GRAVITY,
    S_GROUND,
    S_GROUND_FRICTION,
    S_GROUND_RESTITUTION,
    S_LOAD_MASS,
)

BOUNCE_MIN_MPS = 0.05  # closing speeds below this meet with e = 0 (no endless small bounces)
SLACK_BELOW_N = -1e-6  # a taut cable lets go below this tension: rounding is not a push
_CABLE, _GROUND, _STICK_X, _STICK_Y = 0, 1, 2, 3


@njit(cache=True)
def to_slack(s, i, length):
    """Cable i lets go: its quad's slots take the quad's position and velocity (eq. 1)."""
    b = LOAD_WIDTH + QUAD_WIDTH * i
    for a in range(3):
        x = s[a] - length * s[b + OFF_Q + a]
        v = s[3 + a] - length * s[b + OFF_DQ + a]
        s[b + OFF_Q + a] = x
        s[b + OFF_DQ + a] = v
    s[b + OFF_TAUT] = 0.0


@njit(cache=True)
def quad_kinematics(s, n, has_load, lengths, xq, vq):
    """Each quad's position and velocity (n, 3) into ``xq``, ``vq``, whatever its mode."""
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        taut = has_load and s[b + OFF_TAUT] > 0.5
        for a in range(3):
            if taut:
                xq[i, a] = s[a] - lengths[i] * s[b + OFF_Q + a]
                vq[i, a] = s[3 + a] - lengths[i] * s[b + OFF_DQ + a]
            else:
                xq[i, a] = s[b + OFF_Q + a]
                vq[i, a] = s[b + OFF_DQ + a]


@njit(cache=True)
def before_step(s, n, qp, scal, tensions, ground):
    """Change at most one mode that the forces at the step's start contradict (``ground``:
    the ground's force on the load, (N, f_x, f_y)); whether one changed."""
    worst, worst_t = -1, 0.0
    for i in range(n):
        if s[LOAD_WIDTH + QUAD_WIDTH * i + OFF_TAUT] > 0.5 and tensions[i] < SLACK_BELOW_N \
                and tensions[i] < worst_t:
            worst, worst_t = i, tensions[i]
    if worst >= 0:
        to_slack(s, worst, qp[worst, Q_CABLE])
        return True
    contact = int(s[OFF_CONTACT])
    if contact != AIRBORNE and ground[0] < SLACK_BELOW_N:
        s[OFF_CONTACT] = AIRBORNE
        return True
    friction = np.sqrt(ground[1] * ground[1] + ground[2] * ground[2])
    if contact == RESTING and friction > scal[S_GROUND_FRICTION] * ground[0]:
        s[OFF_CONTACT] = SLIDING
        return True
    return False


@njit(cache=True)
def _solve_dense(A, b, m, x):
    """x[:m] = A[:m, :m]^-1 b[:m] by Gaussian elimination with partial pivoting (copies)."""
    M = A[:m, :m].copy()
    y = b[:m].copy()
    for c in range(m):
        p = c
        for r in range(c + 1, m):
            if abs(M[r, c]) > abs(M[p, c]):
                p = r
        if p != c:
            for k in range(m):
                M[c, k], M[p, k] = M[p, k], M[c, k]
            y[c], y[p] = y[p], y[c]
        for r in range(c + 1, m):
            f = M[r, c] / M[c, c]
            for k in range(c, m):
                M[r, k] -= f * M[c, k]
            y[r] -= f * y[c]
    for c in range(m - 1, -1, -1):
        acc = y[c]
        for k in range(c + 1, m):
            acc -= M[c, k] * x[k]
        x[c] = acc / M[c, c]


@njit(cache=True)
def solve_impulses(V, masses, kind, body, direction, target, active):
    """The impulsive constraint problem on the velocities ``V`` ((n + 1, 3): the load,
    then each quad), in place.

    Row k: a cable (``kind`` 0) of quad ``body[k]`` along ``direction[k]`` (its unit
    vector from quad to load; rate ``d.(v_l - v_Q)``, an impulse pulls the two
    together), the ground (1: the load's v_z, an impulse pushes up) or the load's
    horizontal velocity (2, 3: bilateral, for stopping). Cables and the ground are
    unilateral: the active set drops the row whose impulse would come out negative
    and solves again. Returns the impulses (N s); ``active`` says which rows held.
    """
    m = kind.shape[0]
    g_load = np.zeros((m, 3))
    g_quad = np.zeros((m, 3))
    for k in range(m):
        if kind[k] == _CABLE:
            for a in range(3):
                g_load[k, a] = direction[k, a]
                g_quad[k, a] = -direction[k, a]
        elif kind[k] == _GROUND:
            g_load[k, 2] = 1.0
        elif kind[k] == _STICK_X:
            g_load[k, 0] = 1.0
        else:
            g_load[k, 1] = 1.0
    rate = np.zeros(m)
    for k in range(m):
        j = body[k]
        for a in range(3):
            rate[k] += g_load[k, a] * V[0, a]
            if kind[k] == _CABLE:
                rate[k] += g_quad[k, a] * V[j + 1, a]
    lam = np.zeros(m)
    idx = np.empty(m, np.int64)
    A = np.empty((m, m))
    rhs = np.empty(m)
    x = np.empty(m)
    for _ in range(m + 1):
        na = 0
        for k in range(m):
            if active[k]:
                idx[na] = k
                na += 1
        for r in range(na):
            k = idx[r]
            rhs[r] = rate[k] - target[k]
            for c in range(na):
                h = idx[c]
                acc = 0.0
                for a in range(3):
                    acc += g_load[k, a] * g_load[h, a] / masses[0]
                if kind[k] == _CABLE and kind[h] == _CABLE and body[k] == body[h]:
                    for a in range(3):
                        acc += g_quad[k, a] * g_quad[h, a] / masses[body[k] + 1]
                A[r, c] = acc
        _solve_dense(A, rhs, na, x)
        worst, worst_x = -1, -1e-12
        for r in range(na):
            k = idx[r]
            if kind[k] <= _GROUND and x[r] < worst_x:
                worst, worst_x = k, x[r]
        if worst < 0:
            break
        active[worst] = False
    for k in range(m):
        lam[k] = 0.0
    for r in range(na):
        lam[idx[r]] = x[r]
    for k in range(m):
        j = body[k]
        for a in range(3):
            V[0, a] -= lam[k] * g_load[k, a] / masses[0]
            if kind[k] == _CABLE:
                V[j + 1, a] -= lam[k] * g_quad[k, a] / masses[j + 1]
    return lam


@njit(cache=True)
def _distance(s, b):
    """Distance from the load to the free quad whose block starts at ``b``."""
    d0, d1, d2 = s[0] - s[b], s[1] - s[b + 1], s[2] - s[b + 2]
    return np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True)
def after_step(s, n, qp, scal, dt):
    """Resolve the impacts the step ended in; returns the number of mode changes."""
    m_l = scal[S_LOAD_MASS]
    mu = scal[S_GROUND_FRICTION]
    v_stop = 2.0 * mu * scal[S_GRAVITY] * dt  # slower than one step of friction: at rest
    contact = int(s[OFF_CONTACT])
    ground_row, ground_target, stop = False, 0.0, False
    if contact == AIRBORNE:
        # reached the ground (the quads on taut cables move with the load)
        if s[2] > 0.0 and scal[S_GROUND] > 0.5:
            s[2] = 0.0
            ground_row = True
            if s[5] > BOUNCE_MIN_MPS:
                ground_target = -scal[S_GROUND_RESTITUTION] * s[5]
    else:
        s[2] = 0.0
        s[5] = 0.0
        stop = contact == SLIDING and np.sqrt(s[3] * s[3] + s[4] * s[4]) < v_stop
    # a slack cable at its length? (checked without allocating: this runs every step)
    any_new = False
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        if s[b + OFF_TAUT] < 0.5 and _distance(s, b) >= qp[i, Q_CABLE]:
            any_new = True
    if not (ground_row or stop or any_new):
        return 0
    # those cables: the quad put back on the sphere, and their closing speeds
    new = np.zeros(n, np.bool_)
    closing = np.zeros(n)
    direction = np.zeros((n, 3))
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        if s[b + OFF_TAUT] > 0.5:
            for a in range(3):
                direction[i, a] = s[b + OFF_Q + a]
            continue
        length = qp[i, Q_CABLE]
        dist = _distance(s, b)
        if dist < length:
            continue
        for a in range(3):
            direction[i, a] = (s[a] - s[b + a]) / dist
            s[b + a] = s[a] - length * direction[i, a]
        w = 0.0
        for a in range(3):
            w += direction[i, a] * (s[3 + a] - s[b + OFF_DQ + a])
        if w > 0.0:
            new[i] = True
            closing[i] = w
    if contact != AIRBORNE:
        ground_row = True
    # the impulsive problem over every constraint in force
    m = 0
    for i in range(n):
        if new[i] or s[LOAD_WIDTH + QUAD_WIDTH * i + OFF_TAUT] > 0.5:
            m += 1
    hold = stop or contact == RESTING
    m += (1 if ground_row else 0) + (2 if hold else 0)
    kind = np.zeros(m, np.int64)
    body = np.zeros(m, np.int64)
    rows_dir = np.zeros((m, 3))
    target = np.zeros(m)
    active = np.ones(m, np.bool_)
    k = 0
    for i in range(n):
        if new[i] or s[LOAD_WIDTH + QUAD_WIDTH * i + OFF_TAUT] > 0.5:
            kind[k], body[k] = _CABLE, i
            for a in range(3):
                rows_dir[k, a] = direction[i, a]
            if new[i] and closing[i] > BOUNCE_MIN_MPS:
                target[k] = -scal[S_CABLE_RESTITUTION] * closing[i]
            k += 1
    k_ground = -1
    if ground_row:
        kind[k], target[k], k_ground = _GROUND, ground_target, k
        k += 1
    if hold:
        kind[k], kind[k + 1] = _STICK_X, _STICK_Y
    V = np.empty((n + 1, 3))
    masses = np.empty(n + 1)
    masses[0] = m_l
    xq = np.empty((n, 3))
    quad_kinematics(s, n, True, qp[:, Q_CABLE], xq, V[1:])
    for a in range(3):
        V[0, a] = s[3 + a]
    for i in range(n):
        masses[i + 1] = qp[i, Q_MASS]
    V0 = V.copy()
    lam = solve_impulses(V, masses, kind, body, rows_dir, target, active)
    # the friction the ground can give over this step: its impulse, plus the weight's
    # share of one step (a load already resting has no normal impulse to speak of)
    cone = mu * (lam[k_ground] + m_l * scal[S_GRAVITY] * dt)
    if hold and np.sqrt(lam[m - 2] ** 2 + lam[m - 1] ** 2) > cone:
        # beyond static friction: the load slides; solve again without holding it
        V[:] = V0
        active[:] = True
        active[m - 2] = False
        active[m - 1] = False
        target[m - 2] = 0.0
        target[m - 1] = 0.0
        hold = False
        lam = solve_impulses(V, masses, kind, body, rows_dir, target, active)
    changes = 0
    # write back: the load, then each cable in the mode its row leaves it in
    for a in range(3):
        s[3 + a] = V[0, a]
    if ground_row:
        on_ground = active[k_ground] and target[k_ground] == 0.0
        if on_ground:
            resting = hold or np.sqrt(V[0, 0] ** 2 + V[0, 1] ** 2) < v_stop
            new_contact = RESTING if resting else SLIDING
            if resting:
                s[3], s[4] = 0.0, 0.0
        else:
            new_contact = AIRBORNE
        s[5] = 0.0 if on_ground else s[5]
        if new_contact != contact:
            changes += 1
        s[OFF_CONTACT] = new_contact
    k = 0
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        was_taut = s[b + OFF_TAUT] > 0.5
        if not (new[i] or was_taut):
            continue
        length = qp[i, Q_CABLE]
        taut = active[k] and target[k] == 0.0
        if taut:
            for a in range(3):
                s[b + OFF_Q + a] = direction[i, a]
                s[b + OFF_DQ + a] = (s[3 + a] - V[i + 1, a]) / length
            radial = 0.0  # the impulse leaves it tangent; remove the rounding
            for a in range(3):
                radial += s[b + OFF_Q + a] * s[b + OFF_DQ + a]
            for a in range(3):
                s[b + OFF_DQ + a] -= radial * s[b + OFF_Q + a]
        else:
            for a in range(3):
                if was_taut:
                    s[b + OFF_Q + a] = xq[i, a]
                s[b + OFF_DQ + a] = V[i + 1, a]
        if taut != was_taut:
            changes += 1
        s[b + OFF_TAUT] = 1.0 if taut else 0.0
        k += 1
    return changes
