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


def tension_ratios(beta: tuple[float, ...], azimuths: tuple[float, ...],
                   min_share: float = 0.0) -> np.ndarray:
    """Constant c_i = T_i / T_t with sum_i T_i q_i = T_t q_t (eq. 5 for n = 2), every
    c_i >= ``min_share`` (and > 0: no cable is planned slack).

    n = 1: c = 1. n = 2: eq. (5), c_1 = sin b2 / sin(b1 + b2), c_2 = sin b1 / sin(b1 + b2).
    n = 3: the unique solution of the 3x3 system. n > 3: the n - 3 free tensions chosen
    to minimise sum T_i^2 subject to every c_i >= ``min_share``: the minimum-norm
    solution where it keeps every cable above the floor, otherwise the constrained
    quadratic programme (``_min_norm_above``). Raises ``SingularScheduleError`` (a
    ValueError) if the system is singular or no split keeps every cable at the floor.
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
        A = cable_directions_at_hover(b, a)
        if np.linalg.matrix_rank(A, tol=1e-9) < 3:
            raise SingularScheduleError("schedule.azimuths: the cables do not span 3-D "
                                        "(tension distribution singular)")
        c = A.T @ np.linalg.solve(A @ A.T, np.array([1.0, 0.0, 0.0]))
        if n > 3 and not np.all(c >= min_share + 1e-12):
            c = _min_norm_above(A, max(min_share, 0.0))
    floor = max(min_share, 1e-9)
    for i, ci in enumerate(c):
        if not ci >= floor - 1e-12 or not ci > 1e-9:
            raise SingularScheduleError(
                f"schedule: cable {i} would be slack or nearly (it would carry {ci:.3g} of the "
                f"total tension with these beta/azimuths; at least {min_share:g} asked: "
                f"schedule.min_tension_share)")
    return c


def cable_directions_at_hover(beta: np.ndarray, azimuths: np.ndarray) -> np.ndarray:
    """(3, n): cable i's direction in the auxiliary frame (x' = q_t), eq. (22)."""
    return np.vstack([np.cos(beta), np.sin(beta) * np.cos(azimuths),
                      np.sin(beta) * np.sin(azimuths)])


def _min_norm_above(A: np.ndarray, floor: float) -> np.ndarray:
    """argmin |c|^2 subject to A c = e1 and c >= floor (a strictly convex QP: one
    solution when the set is not empty). Feasibility first, by linear programming, so a
    refusal says so; then SLSQP from the feasible point, polished onto the constraints."""
    from scipy.optimize import linprog, minimize

    n = A.shape[1]
    e1 = np.array([1.0, 0.0, 0.0])
    lp = linprog(np.ones(n), A_eq=A, b_eq=e1, bounds=[(floor, None)] * n, method="highs")
    if lp.status != 0:
        raise SingularScheduleError(
            f"schedule: no split of the load's weight keeps every cable at {floor:g} of the "
            f"total tension or more with these beta/azimuths (schedule.min_tension_share)")
    res = minimize(lambda c: 0.5 * float(c @ c), lp.x, jac=lambda c: c, method="SLSQP",
                   bounds=[(floor, None)] * n,
                   constraints=[{"type": "eq", "fun": lambda c: A @ c - e1, "jac": lambda c: A}],
                   options={"ftol": 1e-15, "maxiter": 500})
    c = np.maximum(res.x, floor)
    # project back onto A c = e1 moving only the free (off-floor) ratios
    free = c > floor + 1e-12
    if free.any():
        Af = A[:, free]
        c[free] += np.linalg.lstsq(Af, e1 - A @ c, rcond=None)[0]
    if not (res.success and np.allclose(A @ c, e1, atol=1e-10) and np.all(c >= floor - 1e-12)):
        raise SingularScheduleError(f"schedule: the tension split did not converge "
                                    f"({res.message})")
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
