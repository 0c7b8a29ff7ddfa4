"""Inverse flat map: a state (cables, tensions, attitudes) -> flat outputs."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FlatOutputs:
    """x_l (3,) m; yaw (n,) rad (ZYX heading of each body); beta (n,) rad; azimuths
    (n,) rad (eq. 22, measured from y' towards z'); gamma = azimuths[0] for n = 2;
    total_tension (3,) N. singular: list of reasons the outputs are ill-defined
    (empty if regular)."""

    x_l: np.ndarray
    yaw: np.ndarray
    beta: np.ndarray
    azimuths: np.ndarray
    gamma: float
    total_tension: np.ndarray
    singular: list[str]


def inverse(x_l: np.ndarray, q: np.ndarray, tensions: np.ndarray, R: np.ndarray,
            tol: float = 1e-9) -> FlatOutputs:
    """Flat outputs of a state: q (n, 3) cable directions, tensions (n,) N, R (n, 3, 3).

    q_t = normalize(sum T_i q_i), beta_i = arccos(q_t . q_i), a_i = atan2(q_i . z',
    q_i . y') in the frame of ``frame`` (y' = normalize(q_t x e1), z' = q_t x y').
    The singular set is reported, never divided by: a zero total tension or one
    with no vertical part (Assumption 1), a beta_i outside ]0, pi/2[ for n >= 2
    (eq. 5 invertible), a cable along q_t (azimuth undefined), a slack cable.
    """
    q = np.asarray(q, dtype=float)
    T = np.asarray(tensions, dtype=float)
    R = np.asarray(R, dtype=float)
    n = q.shape[0]
    if q.shape != (n, 3) or T.shape != (n,) or R.shape != (n, 3, 3):
        raise ValueError(f"inverse: shapes q {q.shape}, tensions {T.shape}, R {R.shape} "
                         f"do not describe {n} vehicles")
    singular: list[str] = []
    yaw = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    for i in np.flatnonzero(T <= 0.0):
        singular.append(f"cable {i}: slack (tension {T[i]:.3g} N)")
    F = (T[:, None] * q).sum(axis=0)
    nF = float(np.linalg.norm(F))
    beta = np.full(n, np.nan)
    az = np.full(n, np.nan)
    if nF <= tol:
        singular.append("total tension is zero")
        return FlatOutputs(np.array(x_l, float), yaw, beta, az, math.nan, F, singular)
    if abs(F[2]) <= tol * max(nF, 1.0):
        singular.append("total tension has no vertical component (Assumption 1)")
    xp = F / nF
    u = np.cross(F, [1.0, 0.0, 0.0])
    nu = float(np.linalg.norm(u))
    if nu <= tol * max(nF, 1.0):
        singular.append("total tension parallel to e1: auxiliary frame undefined")
        return FlatOutputs(np.array(x_l, float), yaw, beta, az, math.nan, F, singular)
    yp = u / nu
    zp = np.cross(xp, yp)
    beta = np.arccos(np.clip(q @ xp, -1.0, 1.0))
    for i in range(n):
        s = math.hypot(float(q[i] @ yp), float(q[i] @ zp))
        if s <= tol:
            if n >= 2:
                singular.append(f"cable {i}: along the total tension, azimuth undefined")
            az[i] = 0.0
        else:
            az[i] = math.atan2(float(q[i] @ zp), float(q[i] @ yp))
        if n >= 2 and not 0.0 < beta[i] < math.pi / 2:
            singular.append(f"cable {i}: beta = {beta[i]:.4g} rad outside ]0, pi/2[")
    gamma = float(az[0]) if n == 2 else math.nan
    return FlatOutputs(np.array(x_l, float), yaw, beta, az, gamma, F, singular)
