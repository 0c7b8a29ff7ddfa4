"""Piecewise-polynomial waypoint reference, C^5 (Assumption 3)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as npoly

from .base import JET_ORDER


def _smoothstep_coeffs(order: int) -> np.ndarray:
    """Coefficients (low first) of s(u), u in [0, 1]: s(0) = 0, s(1) = 1 and
    s^(k)(0) = s^(k)(1) = 0 for k = 1..order (degree 2 order + 1)."""
    c = np.zeros(2 * order + 2)
    for k in range(order + 1):
        c[order + 1 + k] = math.comb(order + k, k) * math.comb(2 * order + 1, order - k) * (-1) ** k
    return c


_S = _smoothstep_coeffs(JET_ORDER)
_DS = [_S]
for _ in range(JET_ORDER):
    _DS.append(npoly.polyder(_DS[-1]))


@dataclass(frozen=True)
class Waypoints:
    """Rest-to-rest segments between waypoints (m, NED) at given times (s).

    On each segment x = p_k + (p_k+1 - p_k) s(u), u = (t - t_k) / (t_k+1 - t_k), with
    s the degree-11 smoothstep whose derivatives 1..5 vanish at both ends: the
    reference is C^5 and stops at every waypoint. Holds the last waypoint after
    the last time.
    """

    points: np.ndarray  # (m, 3)
    times: np.ndarray  # (m,), increasing, times[0] is the start

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=float)
        ts = np.array(self.times, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 2:
            raise ValueError(f"points: expected shape (m >= 2, 3), got {pts.shape}")
        if ts.shape != (pts.shape[0],):
            raise ValueError(f"times: expected {pts.shape[0]} values, got shape {ts.shape}")
        if not (np.all(np.isfinite(pts)) and np.all(np.isfinite(ts))):
            raise ValueError("points: waypoints and times must be finite")
        if np.any(np.diff(ts) <= 0.0):
            raise ValueError("times: must be strictly increasing")
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "times", ts)

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    def jet(self, t: float) -> np.ndarray:
        j = np.zeros((JET_ORDER + 1, 3))
        ts = self.times
        if t <= ts[0]:
            j[0] = self.points[0]
            return j
        if t >= ts[-1]:
            j[0] = self.points[-1]
            return j
        k = int(np.searchsorted(ts, t, side="right")) - 1
        h = ts[k + 1] - ts[k]
        u = (t - ts[k]) / h
        delta = self.points[k + 1] - self.points[k]
        j[0] = self.points[k] + delta * npoly.polyval(u, _S)
        for m in range(1, JET_ORDER + 1):
            j[m] = delta * npoly.polyval(u, _DS[m]) / h**m
        return j
