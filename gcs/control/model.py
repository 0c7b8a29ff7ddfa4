"""The controller's own model of the plant (written apart from sim_bridge).

Reduced model (3): M_q = m_l I + sum m_Qi q_i q_i^T,
alpha_i = q_i . f_i + m_Qi l_i |q_i'|^2 with f_i = T_Qi r_Qi (the thrust force is -f_i),
v_l' = g e3 - M_q^-1 sum alpha_i q_i,
q_i'' = -|q_i'|^2 q_i + (1/l_i) Pi_qi (f_i / m_Qi - M_q^-1 sum alpha_j q_j),
and the tension T_i = q_i . (m_Qi (a_l - g e3) + f_i) + m_Qi l_i |q_i'|^2 (Newton on quad i).
Used for the latency prediction and by the tests' closed loops.
"""

from __future__ import annotations

import numpy as np

E3 = np.array([0.0, 0.0, 1.0])


def reduced_accelerations(q: np.ndarray, dq: np.ndarray, f: np.ndarray, m_l: float,
                          mQ: np.ndarray, l: np.ndarray, g: float
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(a_l (3,), q'' (n, 3), tensions (n,)) of model (3) for thrust vectors f (n, 3)."""
    w2 = np.einsum("ij,ij->i", dq, dq)
    alpha = np.einsum("ij,ij->i", q, f) + mQ * l * w2
    M = m_l * np.eye(3) + np.einsum("i,ij,ik->jk", mQ, q, q)
    s = np.linalg.solve(M, (alpha[:, None] * q).sum(axis=0))
    a_l = g * E3 - s
    v = f / mQ[:, None] - s[None, :]
    perp = v - np.einsum("ij,ij->i", v, q)[:, None] * q
    ddq = -w2[:, None] * q + perp / l[:, None]
    T = np.einsum("ij,ij->i", q, mQ[:, None] * (a_l - g * E3)[None, :] + f) + mQ * l * w2
    return a_l, ddq, T


def skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def rotate_body(R: np.ndarray, omega: np.ndarray, dt: float) -> np.ndarray:
    """R exp(S(omega) dt) for each vehicle (R' = R S(omega), body rates held)."""
    out = np.empty_like(R)
    for i in range(R.shape[0]):
        w = omega[i] * dt
        th = float(np.linalg.norm(w))
        K = skew(w)
        if th < 1e-12:
            E = np.eye(3) + K
        else:
            E = np.eye(3) + np.sin(th) / th * K + (1 - np.cos(th)) / th**2 * (K @ K)
        out[i] = R[i] @ E
    return out
