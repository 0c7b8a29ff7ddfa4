"""Forward flat map (Theorem 2, section 3.2): flat outputs -> full nominal state.

Flat outputs: the load position jet x_l^(0..5), the yaws psi_i, and the angles
beta_i, gamma (n = 2) or beta_i, a_i (n >= 3, eq. 22), held constant. From (2) with
the cables taut: T_t q_t = F = m_l (g e3 - x_l''); then q_i, T_i from eqs. (4, 5, 22)
(``frame``), x_Qi = x_l - l_i q_i (1), and the thrust vector from Newton on quad i
(2): T_Qi r_Qi = m_Qi (g e3 - x_Qi'') + T_i q_i.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .frame import cable_targets_k, tension_ratios
from .jets import scale_k

JETS = 4  # rows of q_i, T_i, x_Qi available from a 5th-order load jet (orders 0..3)


@dataclass(frozen=True)
class FlatModel:
    """Masses (kg), cable lengths (m), gravity (m/s^2) and the constant angles (rad)."""

    load_mass: float
    quad_masses: tuple[float, ...]
    cable_lengths: tuple[float, ...]
    beta: tuple[float, ...]
    azimuths: tuple[float, ...]
    gravity: float
    min_tension_share: float = 0.0  # each cable's least share of the total (n > 3)

    def __post_init__(self) -> None:
        n = len(self.quad_masses)
        for name in ("cable_lengths", "beta", "azimuths"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"{name}: expected {n} values, got {len(getattr(self, name))}")
        if not self.load_mass > 0.0:
            raise ValueError(f"load_mass: must be > 0, got {self.load_mass!r}")
        if not self.gravity > 0.0:
            raise ValueError(f"gravity: must be > 0, got {self.gravity!r}")
        # validates the angles (slack or singular distributions raise here)
        tension_ratios(self.beta, self.azimuths, self.min_tension_share)

    @property
    def n(self) -> int:
        return len(self.quad_masses)

    def angle_arrays(self) -> tuple[np.ndarray, ...]:
        """(cos beta, sin beta, cos a, sin a, tension ratios c) as float arrays."""
        b = np.asarray(self.beta, dtype=float)
        a = np.asarray(self.azimuths, dtype=float)
        return (np.cos(b), np.sin(b), np.cos(a), np.sin(a),
                tension_ratios(self.beta, self.azimuths, self.min_tension_share))


@dataclass(frozen=True)
class FlatState:
    """Nominal state from the flat outputs at one instant (rows = time derivatives).

    q: (n, 4, 3) cable directions q_i^(0..3). T: (n, 4) tensions T_i^(0..3), N.
    x_Q: (n, 4, 3) quad positions x_Qi^(0..3). thrust_vectors: (n, 2, 3)
    T_Qi r_Qi and its first derivative (N, N/s). total_tension: (4, 3) F^(0..3).
    singular: None, or why the map is undefined here (then the arrays are NaN).
    """

    q: np.ndarray
    T: np.ndarray
    x_Q: np.ndarray  # noqa: N815 (paper symbol)
    thrust_vectors: np.ndarray
    total_tension: np.ndarray
    singular: str | None


def total_tension_singularity(F0: np.ndarray, tol: float = 1e-9) -> str | None:
    """Assumption 1: T_t q_t non-zero with a non-zero vertical component."""
    norm = math.sqrt(float(F0 @ F0))
    if norm <= tol:
        return "total tension is zero (load in free fall)"
    if abs(F0[2]) <= tol * max(norm, 1.0):
        return "total tension has no vertical component (Assumption 1)"
    return None


@njit(cache=True)
def flat_jets(X: np.ndarray, m_l: float, g: float, mQ: np.ndarray, l: np.ndarray,
               cb: np.ndarray, sb: np.ndarray, ca: np.ndarray, sa: np.ndarray,
               c: np.ndarray, F: np.ndarray, qd: np.ndarray, Td: np.ndarray,
               xQ: np.ndarray, f: np.ndarray) -> None:
    n = cb.shape[0]
    K = F.shape[0]
    nF = np.zeros(K)
    xp = np.zeros((K, 3))
    u = np.zeros((K, 3))
    nu = np.zeros(K)
    yp = np.zeros((K, 3))
    zp = np.zeros((K, 3))
    td = np.zeros((n, K, 3))
    tmp = np.empty(3)
    for k in range(K):
        for m in range(3):
            F[k, m] = -m_l * X[k + 2, m]
        if k == 0:
            F[0, 2] += m_l * g
        cable_targets_k(F, nF, xp, u, nu, yp, zp, k, cb, sb, ca, sa, c, qd, Td, td)
    for i in range(n):
        for k in range(K):
            for m in range(3):
                xQ[i, k, m] = X[k, m] - l[i] * qd[i, k, m]
        for k in range(2):
            scale_k(Td[i], qd[i], k, tmp)
            for m in range(3):
                f[i, k, m] = tmp[m] - mQ[i] * xQ[i, k + 2, m]
            if k == 0:
                f[i, 0, 2] += mQ[i] * g


def forward(flat_jet: np.ndarray, model: FlatModel) -> FlatState:
    """Flat outputs -> nominal state. ``flat_jet``: (6, 3) load position x_l^(0..5)."""
    X = np.asarray(flat_jet, dtype=float)
    if X.shape != (6, 3) or not np.all(np.isfinite(X)):
        raise ValueError(f"flat_jet: expected a finite (6, 3) load jet, got shape {X.shape}")
    n = model.n
    F = np.zeros((JETS, 3))
    qd = np.zeros((n, JETS, 3))
    Td = np.zeros((n, JETS))
    xQ = np.zeros((n, JETS, 3))
    f = np.zeros((n, 2, 3))
    F0 = model.load_mass * (model.gravity * np.array([0.0, 0.0, 1.0]) - X[2])
    why = total_tension_singularity(F0)
    if why is not None:
        nan = np.nan
        return FlatState(qd + nan, Td + nan, xQ + nan, f + nan, F + nan, why)
    cb, sb, ca, sa, c = model.angle_arrays()
    flat_jets(X, float(model.load_mass), float(model.gravity),
               np.asarray(model.quad_masses, dtype=float),
               np.asarray(model.cable_lengths, dtype=float), cb, sb, ca, sa, c, F, qd, Td, xQ, f)
    return FlatState(qd, Td, xQ, f, F, None)
