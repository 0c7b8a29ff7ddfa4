"""Inner loop (section 3.5): thrust vector -> collective thrust and body rates.

Thrust (17): T_Qi = T*_Qi (r_Qi . r*_Qi). Thrust direction, re-derived from (20)
(Theorem 5 mixes indices, paper-notes.md): with r' = w x r and
w = k_Q r x r* + r* x r*' + w_e, the term W_r = 1 - r . r* (= |r~|^2 / 2) has
W_r' = -k_Q |r x r*|^2 - w_e . (r x r*). w_e = 0 is the ``cascade`` law; the
``backstepping`` law picks w_e to cancel the cable-loop cross term (see
``backstepping_rates``). Body rates (FRD): r = R e3 and R' = R S(omega) give
r' = R (omega x e3), so b = R^T r' yields omega_x = -b_y, omega_y = b_x; omega_z
comes from the yaw law: psi' = psi_d' + k_yaw wrap(psi_d - psi), with the ZYX rate
relation psi' = (sin(phi) omega_y + cos(phi) omega_z) / cos(theta).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def thrust_direction(f: np.ndarray, rstar: np.ndarray, rsdot: np.ndarray,
                     Tstar: np.ndarray) -> None:
    """r*_i = f_i / |f_i|, r*_i' = Pi_r*(f_i') / |f_i|, T*_Qi = |f_i|; f (n, 2, 3)."""
    for i in range(f.shape[0]):
        T = math.sqrt(f[i, 0, 0] ** 2 + f[i, 0, 1] ** 2 + f[i, 0, 2] ** 2)
        Tstar[i] = T
        for m in range(3):
            rstar[i, m] = f[i, 0, m] / T
        s = rstar[i, 0] * f[i, 1, 0] + rstar[i, 1] * f[i, 1, 1] + rstar[i, 2] * f[i, 1, 2]
        for m in range(3):
            rsdot[i, m] = (f[i, 1, m] - s * rstar[i, m]) / T


def attitude_setpoints(rstar: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """(n, 4) (w, x, y, z) attitudes R*_i body FRD -> NED whose body z axis is r*_i
    (r_i = R_i e3 tracks r*_i, eq. (13)) and whose heading is psi_i: x_c = (cos psi,
    sin psi, 0), y = normalize(r* x x_c), x = y x r*."""
    n = rstar.shape[0]
    out = np.empty((n, 4))
    for i in range(n):
        z = rstar[i] / np.linalg.norm(rstar[i])
        xc = np.array([math.cos(psi[i]), math.sin(psi[i]), 0.0])
        y = np.cross(z, xc)
        y /= np.linalg.norm(y)
        x = np.cross(y, z)
        out[i] = _quat_of(np.column_stack([x, y, z]))
    return out


def _quat_of(R: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix (Shepperd's method: the largest pivot)."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q if q[0] >= 0.0 else -q


@njit(cache=True)
def rate_law(R: np.ndarray, rstar: np.ndarray, rsdot: np.ndarray, Tstar: np.ndarray,
             k_Q: float, k_yaw: float, psi0: np.ndarray, psi_rate: np.ndarray, t: float,
             w_extra: np.ndarray, rates: np.ndarray, thrust: np.ndarray) -> float:
    """Body rates (n, 3) FRD and thrust (n,) N; returns sum_i (1 - r_i . r*_i).

    The yaw reference is psi_d,i = psi0_i + psi_rate_i t (rad, rad/s, s)."""
    W = 0.0
    for i in range(R.shape[0]):
        r0 = R[i, 0, 2]
        r1 = R[i, 1, 2]
        r2 = R[i, 2, 2]
        s0 = rstar[i, 0]
        s1 = rstar[i, 1]
        s2 = rstar[i, 2]
        d0 = rsdot[i, 0]
        d1 = rsdot[i, 1]
        d2 = rsdot[i, 2]
        cosang = r0 * s0 + r1 * s1 + r2 * s2
        thrust[i] = Tstar[i] * cosang
        W += 0.5 * ((r0 - s0) ** 2 + (r1 - s1) ** 2 + (r2 - s2) ** 2)  # = 1 - r . r*
        w0 = k_Q * (r1 * s2 - r2 * s1) + (s1 * d2 - s2 * d1) + w_extra[i, 0]
        w1 = k_Q * (r2 * s0 - r0 * s2) + (s2 * d0 - s0 * d2) + w_extra[i, 1]
        w2 = k_Q * (r0 * s1 - r1 * s0) + (s0 * d1 - s1 * d0) + w_extra[i, 2]
        rd0 = w1 * r2 - w2 * r1  # r' = w x r
        rd1 = w2 * r0 - w0 * r2
        rd2 = w0 * r1 - w1 * r0
        bx = R[i, 0, 0] * rd0 + R[i, 1, 0] * rd1 + R[i, 2, 0] * rd2
        by = R[i, 0, 1] * rd0 + R[i, 1, 1] * rd1 + R[i, 2, 1] * rd2
        wx = -by
        wy = bx
        psi = math.atan2(R[i, 1, 0], R[i, 0, 0])
        theta = -math.asin(max(-1.0, min(1.0, R[i, 2, 0])))
        phi = math.atan2(R[i, 2, 1], R[i, 2, 2])
        err = (psi0[i] + psi_rate[i] * t) - psi
        err = math.atan2(math.sin(err), math.cos(err))
        psi_dot = psi_rate[i] + k_yaw * err
        rates[i, 0] = wx
        rates[i, 1] = wy
        rates[i, 2] = (psi_dot * math.cos(theta) - math.sin(phi) * wy) / math.cos(phi)
    return W


@njit(cache=True)
def backstepping_rates(q: np.ndarray, ew: np.ndarray, R: np.ndarray, Tstar: np.ndarray,
                       m_l: float, mQ: np.ndarray, l: np.ndarray, weight: float,
                       out: np.ndarray) -> None:
    """w_e of the backstepping law (Theorem 5, re-derived; docs/controller.md).

    The actual thrust differs from f* by Delta_j = -T*_Qj Pi_rj r*_j, which enters
    the cable loop as sum_j Delta_j . g_j with
    g_j = e_wj / (l_j m_Qj) - q_j q_j^T M_q^-1 sum_i e_wi / l_i.
    w_e,j = -(T*_Qj / c) r_j x g_j cancels it in V_cable + c sum (1 - r . r*).
    """
    n = q.shape[0]
    M = np.zeros((3, 3))
    rhs = np.zeros(3)
    for m in range(3):
        M[m, m] = m_l
    for i in range(n):
        for a in range(3):
            rhs[a] += ew[i, a] / l[i]
            for b in range(3):
                M[a, b] += mQ[i] * q[i, a] * q[i, b]
    s = np.linalg.solve(M, rhs)
    gv = np.empty(3)
    for j in range(n):
        qs = q[j, 0] * s[0] + q[j, 1] * s[1] + q[j, 2] * s[2]
        for m in range(3):
            gv[m] = ew[j, m] / (l[j] * mQ[j]) - q[j, m] * qs
        r0 = R[j, 0, 2]
        r1 = R[j, 1, 2]
        r2 = R[j, 2, 2]
        c = -Tstar[j] / weight
        out[j, 0] = c * (r1 * gv[2] - r2 * gv[1])
        out[j, 1] = c * (r2 * gv[0] - r0 * gv[2])
        out[j, 2] = c * (r0 * gv[1] - r1 * gv[0])
