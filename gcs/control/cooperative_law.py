"""Outer loop of the cooperative controller (Theorem 4, eqs. 8-12, re-derived).

Everything of one control step runs in one compiled function, order by order:

- load PD (section 3.3): F = T_t q_t = m_l (g e3 - x_ld'' - k_x x~ - k_v v~ - k_i I) + d^,
  x~ = x_ld - x_l, v~ = v_ld - v_l, I = int x~ dt (integral action, not the paper's: 0
  unless a mission sets k_i; its derivatives along the loop are x~, v~, a~), d^ the
  observed external force on the load (``gcs.control.disturbance``; 0 when
  off), a constant force and a linear drag, d^ = d0 - c v_l, so d^(k) = -c x_l^(k+1)
  along the loop (held constant, the flat map's q_id' was wrong by d^' / |F| and a
  0.3 N drag turning with the circle left 0.2 m);
- flat map (eqs. 4, 5, 22): q_id, T_id from F (``gcs.flatness.frame``);
- tension command (8): T*_i = q_i . (T_id q_id), never below T_min (a cable can only
  pull: where q_i has turned far from q_id, (8) asks for a push; the command is then
  held at T_min, its derivatives zero);
- cable law on S^2 (replaces 10-12, see docs/controller.md):
  e_q = q - q_d, e_w = q' - w_d x q, w_d = q_d x q_d',
  tau = Pi_q(-k_q e_q - k_w e_w + w_d' x q + w_d x q'), so V_q' = -k_w |e_w|^2;
- thrust map (section 3.4, corrected 16a/16b): f_i = T_Qi r_Qi =
  T*_i q_i + m_Qi (g e3 - a_l) + m_Qi l_i (tau_i - |q_i'|^2 q_i) + d^_i, which is
  u_i q_i + Pi_qi f_i with the two mappings of paper-notes.md; d^_i = d0_i - c_i v_Qi
  the force observed on vehicle i.

The time derivatives of q_id (and of f_i, for r*') are taken along the closed loop of
the reduced model (3) with f_i applied exactly: then the tensions are T*_i, so
a_l = g e3 + (d^ - sum T*_j q_j) / m_l (the observed force acts on the load; left
out, each vehicle's thrust would expect the load m_Qi d^ / m_l short) and
q_i'' = -|q_i'|^2 q_i + tau_i. The k-th
derivative of F needs a_l^(k-2), which needs q^(k-2) and F^(k-2): one order at a time.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gcs.flatness.frame import cable_targets_k
from gcs.flatness.jets import cross_k, dot_k, scale_k

# diag layout (output of outer_loop): Lyapunov values, the vertical part of sum T_id q_id
# (N) and 1.0 if every f_i is finite (checked here: one compiled pass instead of numpy calls)
D_VLOAD, D_VCABLE, D_FZ, D_FINITE = 0, 1, 2, 3
DIAG_WIDTH = 4


@njit(cache=True)
def _tau_k(k: int, q: np.ndarray, qd: np.ndarray, wd: np.ndarray, eq: np.ndarray,
           ew: np.ndarray, inner: np.ndarray, sdot: np.ndarray, tau: np.ndarray,
           k_q: float, k_w: float) -> None:
    """Row k of the cable law tau (rows < k done; needs q rows 0..k+1, qd rows 0..k+2)."""
    tmp = np.empty(3)
    tmp2 = np.empty(3)
    cross_k(qd, qd[1:], k + 1, wd[k + 1])  # w_d = q_d x q_d' (its rows 0..k+1)
    if k == 0:
        cross_k(qd, qd[1:], 0, wd[0])
    cross_k(wd, q, k, tmp)
    for m in range(3):
        eq[k, m] = q[k, m] - qd[k, m]
        ew[k, m] = q[k + 1, m] - tmp[m]
    cross_k(wd[1:], q, k, tmp)
    cross_k(wd, q[1:], k, tmp2)
    for m in range(3):
        inner[k, m] = -k_q * eq[k, m] - k_w * ew[k, m] + tmp[m] + tmp2[m]
    sdot[k] = dot_k(q, inner, k)
    scale_k(sdot, q, k, tmp)
    for m in range(3):
        tau[k, m] = inner[k, m] - tmp[m]


@njit(cache=True)
def outer_loop(X: np.ndarray, x_l: np.ndarray, v_l: np.ndarray, q_meas: np.ndarray,
               dq_meas: np.ndarray, scal: np.ndarray, cons: np.ndarray,
               analytic: bool, need_fdot: bool, qd_ext: np.ndarray,
               f_out: np.ndarray, qd_out: np.ndarray, Td_out: np.ndarray,
               ew_out: np.ndarray, diag: np.ndarray, integral: np.ndarray,
               drag: np.ndarray) -> None:
    """One outer-loop step. X: (6, 3) reference jet x_ld^(0..5). q_meas, dq_meas: (n, 3).
    integral: (3,) k_i I, the load error's integral term (m/s^2). drag: (3,) the
    observed force on the load d^ = d0 - c v_l as [d0_N, d0_E (N), c (N s/m)].

    The constants come packed (fewer arguments: the call overhead grows with each):
    scal = [m_l, g, k_x, k_v, k_q, k_w, k_i, T_min], cons (7, n) the rows
    m_Qi, l_i, cos beta_i, sin beta_i, cos a_i, sin a_i, tension ratios c_i.

    analytic: derivatives of q_id along the closed loop; else rows 1, 2 of
    ``qd_ext`` (n, 3, 3) are used (filtered q_id', q_id''). need_fdot: also compute
    f_i' (row 1 of ``f_out`` (n, 2, 3)), for the analytic r*'.
    Outputs: f_out, qd_out (n, 4, 3) q_id jets, Td_out (n, 4), ew_out (n, 3) e_w,
    diag (DIAG_WIDTH,): D_VLOAD, D_VCABLE the load and cable Lyapunov values, D_FZ the
    vertical part of sum_i T_id q_id, D_FINITE 1.0 if every f_i is finite.
    """
    n = q_meas.shape[0]
    m_l, g, k_x, k_v, k_q, k_w = scal[0], scal[1], scal[2], scal[3], scal[4], scal[5]
    k_i, t_min = scal[6], scal[7]
    mQ, l, cb, sb, ca, sa, c = cons[0], cons[1], cons[2], cons[3], cons[4], cons[5], cons[6]
    K = 4
    xl = np.zeros((5, 3))
    F = np.zeros((K, 3))
    nF = np.zeros(K)
    xp = np.zeros((K, 3))
    u = np.zeros((K, 3))
    nu = np.zeros(K)
    yp = np.zeros((K, 3))
    zp = np.zeros((K, 3))
    td = np.zeros((n, K, 3))
    q = np.zeros((n, 4, 3))
    Ts = np.zeros((n, 3))
    floored = np.zeros(n, dtype=np.bool_)
    p = np.zeros((n, 2))
    wd = np.zeros((n, 3, 3))
    eq = np.zeros((n, 2, 3))
    ew = np.zeros((n, 2, 3))
    inner = np.zeros((n, 2, 3))
    sdot = np.zeros((n, 2))
    tau = np.zeros((n, 2, 3))
    tmp = np.empty(3)
    dk = np.zeros(3)  # d^(k), the observed force's k-th derivative
    for m in range(3):
        xl[0, m] = x_l[m]
        xl[1, m] = v_l[m]
    for i in range(n):
        for m in range(3):
            q[i, 0, m] = q_meas[i, m]
            q[i, 1, m] = dq_meas[i, m]
        p[i, 0] = dot_k(q[i, 1:], q[i, 1:], 0)
    kmax = 3 if (analytic and need_fdot) else (2 if analytic else 0)
    for k in range(kmax + 1):
        for m in range(3):
            # k_i I^(k): I' = x~, so the higher orders are the error's own derivatives
            ki = integral[m] if k == 0 else k_i * (X[k - 1, m] - xl[k - 1, m])
            F[k, m] = m_l * (-X[k + 2, m] - k_x * (X[k, m] - xl[k, m])
                             - k_v * (X[k + 1, m] - xl[k + 1, m]) - ki)
        for m in range(3):
            dk[m] = (drag[0, m] if k == 0 else 0.0) - drag[0, 3] * xl[k + 1, m]
            F[k, m] += dk[m]
        F[k, 2] += m_l * g if k == 0 else 0.0
        cable_targets_k(F, nF, xp, u, nu, yp, zp, k, cb, sb, ca, sa, c, qd_out, Td_out, td)
        if not analytic:
            for i in range(n):
                for r in range(1, 3):
                    for m in range(3):
                        qd_out[i, r, m] = qd_ext[i, r, m]
        if k == kmax and not analytic or k == 2:
            for i in range(n):  # tau^(0) -> q_i'' (model 3 with tensions T*)
                _tau_k(0, q[i], qd_out[i], wd[i], eq[i], ew[i], inner[i], sdot[i], tau[i],
                       k_q, k_w)
                scale_k(p[i], q[i], 0, tmp)
                for m in range(3):
                    q[i, 2, m] = tau[i, 0, m] - tmp[m]
                p[i, 1] = dot_k(q[i, 1:], q[i, 1:], 1)
        if k <= 2:
            for m in range(3):
                xl[k + 2, m] = dk[m] / m_l + (g if k == 0 and m == 2 else 0.0)
            for i in range(n):
                Ts[i, k] = dot_k(q[i], td[i], k)
                if k == 0 and Ts[i, 0] < t_min:
                    floored[i] = True
                    Ts[i, 0] = t_min
                elif floored[i]:
                    Ts[i, k] = 0.0
                scale_k(Ts[i], q[i], k, tmp)
                for m in range(3):
                    xl[k + 2, m] -= tmp[m] / m_l
        if k == 3:
            for i in range(n):  # tau^(1) -> q_i'''
                _tau_k(1, q[i], qd_out[i], wd[i], eq[i], ew[i], inner[i], sdot[i], tau[i],
                       k_q, k_w)
                scale_k(p[i], q[i], 1, tmp)
                for m in range(3):
                    q[i, 3, m] = tau[i, 1, m] - tmp[m]
    if not analytic:  # a_l with the tensions of (8) at order 0
        for m in range(3):
            xl[2, m] = (g if m == 2 else 0.0) + (drag[0, m] - drag[0, 3] * xl[1, m]) / m_l
        for i in range(n):
            Ts[i, 0] = max(dot_k(q[i], td[i], 0), t_min)
            for m in range(3):
                xl[2, m] -= Ts[i, 0] * q[i, 0, m] / m_l
    vc = 0.0
    for i in range(n):
        for m in range(3):
            f_out[i, 0, m] = Ts[i, 0] * q[i, 0, m] + mQ[i] * l[i] * q[i, 2, m] \
                + mQ[i] * ((g if m == 2 else 0.0) - xl[2, m])
            ew_out[i, m] = ew[i, 0, m]
        for m in range(3):  # d^_i = d0_i - c_i v_Qi, v_Qi = v_l - l_i q_i'
            f_out[i, 0, m] += drag[1 + i, m] - drag[1 + i, 3] * (xl[1, m] - l[i] * q[i, 1, m])
        if kmax == 3:
            scale_k(Ts[i], q[i], 1, tmp)
            for m in range(3):
                f_out[i, 1, m] = tmp[m] - mQ[i] * xl[3, m] + mQ[i] * l[i] * q[i, 3, m]
            for m in range(3):
                f_out[i, 1, m] -= drag[1 + i, 3] * (xl[2, m] - l[i] * q[i, 2, m])
        else:
            for m in range(3):
                f_out[i, 1, m] = 0.0
        vc += 0.5 * k_q * dot_k(eq[i], eq[i], 0) + 0.5 * dot_k(ew[i], ew[i], 0)
    ex = X[0] - x_l
    ev = X[1] - v_l
    diag[D_VLOAD] = 0.5 * (k_x * (ex[0] ** 2 + ex[1] ** 2 + ex[2] ** 2)
                           + ev[0] ** 2 + ev[1] ** 2 + ev[2] ** 2)
    diag[D_VCABLE] = vc
    fz = 0.0
    finite = True
    for i in range(n):
        fz += Td_out[i, 0] * qd_out[i, 0, 2]
        for m in range(3):
            finite = finite and math.isfinite(f_out[i, 0, m])
    diag[D_FZ] = fz
    diag[D_FINITE] = 1.0 if finite else 0.0


@njit(cache=True)
def law_outputs(rates: np.ndarray, thrust: np.ndarray, f: np.ndarray, Td: np.ndarray,
                qd: np.ndarray, rstar: np.ndarray, rsdot: np.ndarray, x_ld: np.ndarray,
                l: np.ndarray) -> tuple:
    """Fresh copies of what ``ControlOutput`` carries (one call instead of a dozen copies):
    (body rates, thrust, f_i (n, 3), T_id, q_id, r*_i, q_id jets (n, 3, 3), r*_i',
    x_Qd,i = x_ld - l_i q_id)."""
    n = rates.shape[0]
    qd0 = np.empty((n, 3))
    xQd = np.empty((n, 3))
    for i in range(n):
        for m in range(3):
            qd0[i, m] = qd[i, 0, m]
            xQd[i, m] = x_ld[m] - l[i] * qd[i, 0, m]
    return (rates.copy(), thrust.copy(), f[:, 0].copy(), Td[:, 0].copy(), qd0, rstar.copy(),
            qd[:, :3].copy(), rsdot.copy(), xQd)
