"""Order-by-order time derivatives ("jets") of products, crosses and unit vectors.

A jet of a vector is an array ``(K, 3)`` whose row k is the k-th time derivative;
a scalar jet is ``(K,)``. Every ``*_k`` function computes row ``k`` only, from rows
0..k of its arguments (Leibniz's rule), so a closed loop can be differentiated one
order at a time: the k-th derivative of the state feeds the k-th derivative of the
control law, which feeds the (k+1)-th of the state (docs/controller.md, "Analytic
derivatives along the closed loop"). Scalar loops under Numba: these are tiny.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

MAX_ORDER = 8
BINOM = np.array([[math.comb(k, j) for j in range(MAX_ORDER)] for k in range(MAX_ORDER)],
                 dtype=np.float64)


@njit(cache=True)
def dot_k(a: np.ndarray, b: np.ndarray, k: int) -> float:
    """k-th derivative of a . b (vector jets)."""
    s = 0.0
    for j in range(k + 1):
        c = BINOM[k, j]
        s += c * (a[j, 0] * b[k - j, 0] + a[j, 1] * b[k - j, 1] + a[j, 2] * b[k - j, 2])
    return s


@njit(cache=True)
def scale_k(s: np.ndarray, v: np.ndarray, k: int, out: np.ndarray) -> None:
    """out[:] = k-th derivative of s v (scalar jet s, vector jet v)."""
    out[:] = 0.0
    for j in range(k + 1):
        c = BINOM[k, j] * s[j]
        out[0] += c * v[k - j, 0]
        out[1] += c * v[k - j, 1]
        out[2] += c * v[k - j, 2]


@njit(cache=True)
def cross_k(a: np.ndarray, b: np.ndarray, k: int, out: np.ndarray) -> None:
    """out[:] = k-th derivative of a x b."""
    out[:] = 0.0
    for j in range(k + 1):
        c = BINOM[k, j]
        x = a[j]
        y = b[k - j]
        out[0] += c * (x[1] * y[2] - x[2] * y[1])
        out[1] += c * (x[2] * y[0] - x[0] * y[2])
        out[2] += c * (x[0] * y[1] - x[1] * y[0])


@njit(cache=True)
def normalize_k(v: np.ndarray, norm: np.ndarray, unit: np.ndarray, k: int) -> None:
    """Row k of |v| (into ``norm``) and of v / |v| (into ``unit``), rows < k given.

    From |v|^2 = v . v and v = |v| u: each order is a linear solve by |v|^(0).
    """
    if k == 0:
        nv = math.sqrt(v[0, 0] ** 2 + v[0, 1] ** 2 + v[0, 2] ** 2)
        norm[0] = nv
        unit[0, 0] = v[0, 0] / nv
        unit[0, 1] = v[0, 1] / nv
        unit[0, 2] = v[0, 2] / nv
        return
    p = dot_k(v, v, k)
    for j in range(1, k):
        p -= BINOM[k, j] * norm[j] * norm[k - j]
    norm[k] = p / (2.0 * norm[0])
    for m in range(3):
        acc = v[k, m]
        for j in range(1, k + 1):
            acc -= BINOM[k, j] * norm[j] * unit[k - j, m]
        unit[k, m] = acc / norm[0]
