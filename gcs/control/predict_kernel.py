"""Compiled RK4 of the controller's own model (3) for the latency prediction.

Same equations as ``model.reduced_accelerations`` (tested against it and against
sim_bridge): M_q = m_l I + sum m_Qi q_i q_i^T, alpha_i = q_i . f_i + m_Qi l_i |q_i'|^2,
v_l' = g e3 - M_q^-1 sum alpha_i q_i, q_i'' = -|q_i'|^2 q_i + Pi_qi(f_i / m_Qi -
M_q^-1 sum alpha_j q_j) / l_i. Thrust f_i = T_Qi R_i(tau) e3 with R_i(tau) =
R_i exp(S(omega_i) tau) (body rates held), or a fixed vector (ideal thrust). An
observed force on the load, d = d0 - c v_l (``gcs.control.disturbance``), enters as
M_q (g e3 - v_l') = sum alpha_i q_i - d; one on vehicle i, d_i = d0_i - c_i v_Qi, as
its thrust f_i - d_i.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _rotated_z(R: np.ndarray, w: np.ndarray, tau: float, out: np.ndarray) -> None:
    """Third column of R exp(S(w) tau) (Rodrigues)."""
    th = math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2) * tau
    if th < 1e-12:
        a = 1.0
        b = tau
        c = 0.5 * tau * tau
    else:
        wn = th / tau
        a = 1.0
        b = math.sin(th) / wn
        c = (1.0 - math.cos(th)) / (wn * wn)
    # exp(S(w) tau) e3 = e3 + b S(w) e3 + c S(w)^2 e3
    s0 = w[1]
    s1 = -w[0]
    s2 = 0.0
    ss0 = w[1] * s2 - w[2] * s1
    ss1 = w[2] * s0 - w[0] * s2
    ss2 = w[0] * s1 - w[1] * s0
    e0 = b * s0 + c * ss0
    e1 = b * s1 + c * ss1
    e2 = a + b * s2 + c * ss2
    for m in range(3):
        out[m] = R[m, 0] * e0 + R[m, 1] * e1 + R[m, 2] * e2


@njit(cache=True)
def solve3(M: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """out = M^-1 b for a 3x3 matrix (Cramer's rule via the adjugate; M_q is SPD)."""
    c00 = M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1]
    c01 = M[1, 2] * M[2, 0] - M[1, 0] * M[2, 2]
    c02 = M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]
    det = M[0, 0] * c00 + M[0, 1] * c01 + M[0, 2] * c02
    c10 = M[0, 2] * M[2, 1] - M[0, 1] * M[2, 2]
    c11 = M[0, 0] * M[2, 2] - M[0, 2] * M[2, 0]
    c12 = M[0, 1] * M[2, 0] - M[0, 0] * M[2, 1]
    c20 = M[0, 1] * M[1, 2] - M[0, 2] * M[1, 1]
    c21 = M[0, 2] * M[1, 0] - M[0, 0] * M[1, 2]
    c22 = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    out[0] = (c00 * b[0] + c10 * b[1] + c20 * b[2]) / det
    out[1] = (c01 * b[0] + c11 * b[1] + c21 * b[2]) / det
    out[2] = (c02 * b[0] + c12 * b[1] + c22 * b[2]) / det


@njit(cache=True)
def _deriv(x: np.ndarray, f: np.ndarray, m_l: float, mQ: np.ndarray, l: np.ndarray,
           g: float, drag: np.ndarray, dx: np.ndarray) -> None:
    """x = [x_l, v_l, q_1, dq_1, ..., q_n, dq_n]; dx its derivative. drag (n + 1, 4):
    the observed forces [d0_N, d0_E, d0_D, c], d = d0 - c v, on the load and then on
    each vehicle."""
    n = mQ.shape[0]
    fe = np.empty((n, 3))  # thrust less the vehicle's observed force
    for i in range(n):
        o = 6 + 6 * i
        for m in range(3):
            fe[i, m] = f[i, m]
        for m in range(3):
            fe[i, m] -= drag[1 + i, m] - drag[1 + i, 3] * (x[3 + m] - l[i] * x[o + 3 + m])
    f = fe
    M = np.zeros((3, 3))
    rhs = np.zeros(3)
    for m in range(3):
        M[m, m] = m_l
    alpha = np.empty(n)
    w2 = np.empty(n)
    for i in range(n):
        o = 6 + 6 * i
        w2[i] = x[o + 3] ** 2 + x[o + 4] ** 2 + x[o + 5] ** 2
        alpha[i] = x[o] * f[i, 0] + x[o + 1] * f[i, 1] + x[o + 2] * f[i, 2] \
            + mQ[i] * l[i] * w2[i]
        for a in range(3):
            rhs[a] += alpha[i] * x[o + a]
            for b in range(3):
                M[a, b] += mQ[i] * x[o + a] * x[o + b]
    for m in range(3):
        rhs[m] -= drag[0, m] - drag[0, 3] * x[3 + m]
    s = np.empty(3)
    solve3(M, rhs, s)
    for m in range(3):
        dx[m] = x[3 + m]
        dx[3 + m] = -s[m]
    dx[5] += g
    for i in range(n):
        o = 6 + 6 * i
        v0 = f[i, 0] / mQ[i] - s[0]
        v1 = f[i, 1] / mQ[i] - s[1]
        v2 = f[i, 2] / mQ[i] - s[2]
        d = v0 * x[o] + v1 * x[o + 1] + v2 * x[o + 2]
        dx[o] = x[o + 3]
        dx[o + 1] = x[o + 4]
        dx[o + 2] = x[o + 5]
        dx[o + 3] = -w2[i] * x[o] + (v0 - d * x[o]) / l[i]
        dx[o + 4] = -w2[i] * x[o + 1] + (v1 - d * x[o + 1]) / l[i]
        dx[o + 5] = -w2[i] * x[o + 2] + (v2 - d * x[o + 2]) / l[i]


@njit(cache=True)
def predict_coupled(x0: np.ndarray, R: np.ndarray, thrust: np.ndarray, rates: np.ndarray,
                    f_fixed: np.ndarray, ideal: bool, m_l: float, mQ: np.ndarray,
                    l: np.ndarray, g: float, dt: float, substeps: int,
                    drag: np.ndarray) -> np.ndarray:
    """RK4 of model (3) over dt; returns the packed state (q renormalised)."""
    n = mQ.shape[0]
    h = dt / substeps
    x = x0.copy()
    f = np.empty((n, 3))
    r = np.empty(3)
    k1 = np.empty_like(x)
    k2 = np.empty_like(x)
    k3 = np.empty_like(x)
    k4 = np.empty_like(x)
    xs = np.empty_like(x)
    tau = 0.0
    for _ in range(substeps):
        for stage in range(4):
            ts = tau + (0.0 if stage == 0 else (h if stage == 3 else 0.5 * h))
            for i in range(n):
                if ideal:
                    for m in range(3):
                        f[i, m] = f_fixed[i, m]
                else:
                    _rotated_z(R[i], rates[i], ts, r)
                    for m in range(3):
                        f[i, m] = thrust[i] * r[m]
            if stage == 0:
                _deriv(x, f, m_l, mQ, l, g, drag, k1)
            elif stage == 1:
                for j in range(x.shape[0]):
                    xs[j] = x[j] + 0.5 * h * k1[j]
                _deriv(xs, f, m_l, mQ, l, g, drag, k2)
            elif stage == 2:
                for j in range(x.shape[0]):
                    xs[j] = x[j] + 0.5 * h * k2[j]
                _deriv(xs, f, m_l, mQ, l, g, drag, k3)
            else:
                for j in range(x.shape[0]):
                    xs[j] = x[j] + h * k3[j]
                _deriv(xs, f, m_l, mQ, l, g, drag, k4)
        for j in range(x.shape[0]):
            x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        tau += h
    for i in range(n):
        o = 6 + 6 * i
        nq = math.sqrt(x[o] ** 2 + x[o + 1] ** 2 + x[o + 2] ** 2)
        for m in range(3):
            x[o + m] /= nq
        d = x[o] * x[o + 3] + x[o + 1] * x[o + 4] + x[o + 2] * x[o + 5]
        for m in range(3):
            x[o + 3 + m] -= d * x[o + m]
    return x


@njit(cache=True)
def predict_state(x_l: np.ndarray, v_l: np.ndarray, q: np.ndarray, dq: np.ndarray,
                  R: np.ndarray, thrust: np.ndarray, rates: np.ndarray, f_fixed: np.ndarray,
                  ideal: bool, m_l: float, mQ: np.ndarray, l: np.ndarray, g: float,
                  dt: float, substeps: int, drag: np.ndarray) -> tuple:
    """``predict_coupled`` on unpacked arrays: returns (x_l, v_l, q, dq, x_Q, v_Q, R'),
    R' = ``rotate_all(R, rates, dt)`` (R itself for the ideal-thrust command)."""
    n = mQ.shape[0]
    x0 = np.empty(6 + 6 * n)
    for m in range(3):
        x0[m] = x_l[m]
        x0[3 + m] = v_l[m]
        for i in range(n):
            x0[6 + 6 * i + m] = q[i, m]
            x0[9 + 6 * i + m] = dq[i, m]
    x = predict_coupled(x0, R, thrust, rates, f_fixed, ideal, m_l, mQ, l, g, dt, substeps,
                        drag)
    xl = x[0:3].copy()
    vl = x[3:6].copy()
    qn = np.empty((n, 3))
    dqn = np.empty((n, 3))
    xQ = np.empty((n, 3))
    vQ = np.empty((n, 3))
    for i in range(n):
        for m in range(3):
            qn[i, m] = x[6 + 6 * i + m]
            dqn[i, m] = x[9 + 6 * i + m]
            xQ[i, m] = xl[m] - l[i] * qn[i, m]
            vQ[i, m] = vl[m] - l[i] * dqn[i, m]
    Rn = R if ideal else rotate_all(R, rates, dt)
    return xl, vl, qn, dqn, xQ, vQ, Rn


@njit(cache=True)
def rotate_all(R: np.ndarray, rates: np.ndarray, dt: float) -> np.ndarray:
    """R_i exp(S(omega_i) dt) for every vehicle (Rodrigues)."""
    out = np.empty_like(R)
    for i in range(R.shape[0]):
        w = rates[i] * dt
        th = math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
        K = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        if th < 1e-12:
            E = np.eye(3) + K
        else:
            E = np.eye(3) + math.sin(th) / th * K + (1.0 - math.cos(th)) / (th * th) * (K @ K)
        out[i] = R[i] @ E
    return out
