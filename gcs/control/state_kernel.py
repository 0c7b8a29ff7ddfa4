"""Compiled per-cycle construction of a ``ControllerState`` from measurements.

Same arithmetic, in the same order, as ``gcs.runner.cycle.rotations`` (R from
unnormalized quaternions) and ``ControllerState.from_positions`` (q, dq), so the
fast path gives the same bits as the validated one. Each function returns
False when an input or result is not finite (or a vehicle sits on the load):
the caller then takes the validated path, which raises the precise error.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def rotations_into(quat: np.ndarray, R: np.ndarray) -> bool:
    """(n, 4) quaternions (w, x, y, z) -> R (n, 3, 3); False if any entry is not finite."""
    ok = True
    for i in range(quat.shape[0]):
        w = quat[i, 0]
        x = quat[i, 1]
        y = quat[i, 2]
        z = quat[i, 3]
        k = 2.0 / (w * w + x * x + y * y + z * z)
        R[i, 0, 0] = 1 - k * (y * y + z * z)
        R[i, 0, 1] = k * (x * y - w * z)
        R[i, 0, 2] = k * (x * z + w * y)
        R[i, 1, 0] = k * (x * y + w * z)
        R[i, 1, 1] = 1 - k * (x * x + z * z)
        R[i, 1, 2] = k * (y * z - w * x)
        R[i, 2, 0] = k * (x * z - w * y)
        R[i, 2, 1] = k * (y * z + w * x)
        R[i, 2, 2] = 1 - k * (x * x + y * y)
        for a in range(3):
            for b in range(3):
                ok = ok and math.isfinite(R[i, a, b])
    return ok


@njit(cache=True)
def _all_finite(a: np.ndarray) -> bool:
    for v in a.ravel():
        if not math.isfinite(v):
            return False
    return True


@njit(cache=True)
def cables_from_positions(x_l: np.ndarray, v_l: np.ndarray, x_Q: np.ndarray,
                          v_Q: np.ndarray, R: np.ndarray, omega: np.ndarray, q: np.ndarray,
                          dq: np.ndarray) -> bool:
    """q_i = normalize(x_l - x_Qi); dq_i = tangent part of (v_l - v_Qi) / |x_l - x_Qi|.

    False if an input (R and omega are only checked) or output is not finite or a
    distance is not positive.
    """
    if not (_all_finite(x_l) and _all_finite(v_l) and _all_finite(x_Q) and _all_finite(v_Q)
            and _all_finite(R) and _all_finite(omega)):
        return False
    for i in range(x_Q.shape[0]):
        r0 = x_l[0] - x_Q[i, 0]
        r1 = x_l[1] - x_Q[i, 1]
        r2 = x_l[2] - x_Q[i, 2]
        dist = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
        if not dist > 0.0:
            return False
        q[i, 0] = r0 / dist
        q[i, 1] = r1 / dist
        q[i, 2] = r2 / dist
        d0 = (v_l[0] - v_Q[i, 0]) / dist
        d1 = (v_l[1] - v_Q[i, 1]) / dist
        d2 = (v_l[2] - v_Q[i, 2]) / dist
        s = d0 * q[i, 0] + d1 * q[i, 1] + d2 * q[i, 2]
        dq[i, 0] = d0 - s * q[i, 0]
        dq[i, 1] = d1 - s * q[i, 1]
        dq[i, 2] = d2 - s * q[i, 2]
    return _all_finite(q) and _all_finite(dq)


@njit(cache=True)
def all_finite2(a: np.ndarray, b: np.ndarray) -> bool:
    """Both arrays finite (one compiled pass; the arrays are tiny and checked per cycle)."""
    return _all_finite(a) and _all_finite(b)
