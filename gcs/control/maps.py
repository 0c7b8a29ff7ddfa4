"""The two thrust mappings of section 3.4, written as the paper states them
(corrected as in paper-notes.md). The compiled outer loop uses the equivalent
compact form f_i = T_i q_i + m_Qi (g e3 - a_l) + m_Qi l_i q_i''; the tests hold the
two to each other and both to the plant.
"""

from __future__ import annotations

import numpy as np


def parallel_components(q: np.ndarray, dq: np.ndarray, T: np.ndarray, m_l: float,
                        mQ: np.ndarray, l: np.ndarray) -> np.ndarray:
    """u_i = q_i^T T_Qi r_Qi = (1 + m_Qi/m_l) T_i + (m_Qi/m_l) q_i^T sum_{j!=i} T_j q_j
    - m_Qi l_i |q_i'|^2 (the text of 3.4; (16a) prints the last sign as +)."""
    S = (T[:, None] * q).sum(axis=0)
    others = S[None, :] - T[:, None] * q
    return (1 + mQ / m_l) * T + (mQ / m_l) * np.einsum("ij,ij->i", q, others) \
        - mQ * l * np.einsum("ij,ij->i", dq, dq)


def perpendicular_components(q: np.ndarray, tau: np.ndarray, T: np.ndarray, m_l: float,
                             mQ: np.ndarray, l: np.ndarray) -> np.ndarray:
    """Pi_qi T_Qi r_Qi = m_Qi l_i tau_i + (m_Qi/m_l) Pi_qi sum_{j!=i} T_j q_j, with
    tau_i = Pi_qi q_i'' (16a/16b with m_1 read as m_Qi resp. m_l and the sign of the
    other cable's tension corrected)."""
    S = (T[:, None] * q).sum(axis=0)
    others = S[None, :] - T[:, None] * q
    perp = others - np.einsum("ij,ij->i", others, q)[:, None] * q
    return mQ[:, None] * l[:, None] * tau + (mQ / m_l)[:, None] * perp


def thrust_vectors(q: np.ndarray, dq: np.ndarray, T: np.ndarray, tau: np.ndarray, m_l: float,
                   mQ: np.ndarray, l: np.ndarray) -> np.ndarray:
    """(14): T_Qi r_Qi = u_i q_i + Pi_qi T_Qi r_Qi, for tensions T (n,) and tau (n, 3)."""
    u = parallel_components(q, dq, T, m_l, mQ, l)
    return u[:, None] * q + perpendicular_components(q, tau, T, m_l, mQ, l)
