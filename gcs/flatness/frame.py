"""Total tension -> cable directions and tensions (eqs. 4, 5 and 22), with jets.

Convention (documented in docs/controller.md): the auxiliary frame has
x' = q_t = F / |F|, y' = normalize(F x e1), z' = x' x y'. Cable i is
q_i = cos(beta_i) x' + sin(beta_i) (cos(a_i) y' + sin(a_i) z')   (eq. 22),
with a = (gamma, gamma + pi) for n = 2 (eq. 4 with R_x(gamma) R_z(+-beta_i)) and
a = (0,), beta = (0,) for n = 1. With q_t = e3 (hover) y' = e2 (east), z' = -e1.
The frame is smooth wherever F is not parallel to e1; Assumption 1 (F has a
non-zero vertical part) keeps it away from there.
Tensions T_i = c_i |F| with constant ratios c solving sum_i c_i q_i = q_t.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .jets import cross_k, normalize_k, scale_k


class SingularScheduleError(ValueError):
    """The flat-output angles admit no taut tension distribution."""


def tension_ratios(beta: tuple[float, ...], azimuths: tuple[float, ...]) -> np.ndarray:
    """Constant c_i = T_i / T_t with sum_i T_i q_i = T_t q_t (eq. 5 for n = 2).

    n = 1: c = 1. n = 2: eq. (5), c_1 = sin b2 / sin(b1 + b2), c_2 = sin b1 / sin(b1 + b2).
    n = 3: the unique solution of the 3x3 system. n > 3: the minimum-norm solution
    (the n - 3 free tensions chosen to minimise sum T_i^2). Raises
    ``SingularScheduleError`` (a ValueError) if the system is singular or a cable
    would go slack (c_i <= 0).
    """
    n = len(beta)
    b = np.asarray(beta, dtype=float)
    a = np.asarray(azimuths, dtype=float)
    if n == 1:
        return np.ones(1)
    if n == 2:
        s = math.sin(b[0] + b[1])
        if abs(s) < 1e-9:
            raise SingularScheduleError("schedule.beta: sin(beta_1 + beta_2) = 0, eq. (5) singular")
        c = np.array([math.sin(b[1]) / s, math.sin(b[0]) / s])
    else:
        A = np.vstack([np.cos(b), np.sin(b) * np.cos(a), np.sin(b) * np.sin(a)])
        if np.linalg.matrix_rank(A, tol=1e-9) < 3:
            raise SingularScheduleError("schedule.azimuths: the cables do not span 3-D "
                                        "(tension distribution singular)")
        c = A.T @ np.linalg.solve(A @ A.T, np.array([1.0, 0.0, 0.0]))
    for i, ci in enumerate(c):
        if not ci > 1e-9:
            raise SingularScheduleError(f"schedule: cable {i} would be slack (tension ratio "
                                        f"{ci:.3g}) with these beta/azimuths")
    return c


@njit(cache=True)
def cable_targets_k(F: np.ndarray, nF: np.ndarray, xp: np.ndarray, u: np.ndarray,
                    nu: np.ndarray, yp: np.ndarray, zp: np.ndarray, k: int,
                    cb: np.ndarray, sb: np.ndarray, ca: np.ndarray, sa: np.ndarray,
                    c: np.ndarray, qd: np.ndarray, Td: np.ndarray, td: np.ndarray) -> None:
    """Row k of the frame jets and of q_id, T_id, t_id = T_id q_id (eqs. 4, 5, 22).

    ``F`` (K, 3) is the total tension vector T_t q_t with rows 0..k filled; ``qd``,
    ``td`` (n, K, 3) and ``Td`` (n, K) receive row k for every cable.
    """
    normalize_k(F, nF, xp, k)
    u[k, 0] = 0.0
    u[k, 1] = F[k, 2]
    u[k, 2] = -F[k, 1]
    normalize_k(u, nu, yp, k)
    cross_k(xp, yp, k, zp[k])
    tmp = np.empty(3)
    for i in range(cb.shape[0]):
        for m in range(3):
            qd[i, k, m] = cb[i] * xp[k, m] + sb[i] * (ca[i] * yp[k, m] + sa[i] * zp[k, m])
        Td[i, k] = c[i] * nF[k]
        scale_k(Td[i], qd[i], k, tmp)
        td[i, k, 0] = tmp[0]
        td[i, k, 1] = tmp[1]
        td[i, k, 2] = tmp[2]
