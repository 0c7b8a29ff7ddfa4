"""A mission reference anchored where a vehicle stands: a take-off segment first.

A vehicle waiting on the ground at x_0 flies a polynomial segment from rest at x_0
to the reference's start x_ld(0) (matching x_ld and its five derivatives there,
so the jet stays C^5 as Assumption 3 asks), then the mission's reference, shifted
by the segment's duration T:

    x_d(t) = p(t)            for t < T,  p^(k)(0) = x_0^(k) (rest),  p^(k)(T) = x_ld^(k)(0)
    x_d(t) = x_ld(t - T)     after.

T is the shortest (from ``min_duration_s``, growing by ``growth``) whose peak
speed stays below ``max_speed`` (or the reference's own speed at its start).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gcs.trajectory import JET_ORDER, Trajectory

_DEG = 2 * (JET_ORDER + 1) - 1  # 11: both ends fix the jet up to the 5th derivative
_SAMPLES = 200  # speed samples along a candidate segment


@dataclass(frozen=True)
class TakeoffParams:
    """max_speed: m/s peak speed along the segment. min_duration_s: s. growth: factor T
    grows by until the speed bound holds. max_duration_s: s, give up beyond."""

    max_speed: float = 1.5
    min_duration_s: float = 2.0
    growth: float = 1.25
    max_duration_s: float = 120.0

    def __post_init__(self) -> None:
        for name in ("max_speed", "min_duration_s", "max_duration_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"takeoff.{name}: must be finite and > 0, got {v!r}")
        if not self.growth > 1.0:
            raise ValueError(f"takeoff.growth: must be > 1, got {self.growth!r}")


def _derivative_rows(u: float) -> np.ndarray:
    """(JET_ORDER + 1, _DEG + 1): d^k/du^k of [1, u, ..., u^_DEG] at u."""
    rows = np.zeros((JET_ORDER + 1, _DEG + 1))
    for k in range(JET_ORDER + 1):
        for j in range(k, _DEG + 1):
            rows[k, j] = math.perm(j, k) * u ** (j - k)
    return rows


def _segment(x0: np.ndarray, end_jet: np.ndarray, T: float) -> np.ndarray:
    """Coefficients (_DEG + 1, 3) of p(u), u = t / T in [0, 1]."""
    scale = np.array([T ** k for k in range(JET_ORDER + 1)])[:, None]
    start = np.zeros((JET_ORDER + 1, 3))
    start[0] = x0
    A = np.vstack([_derivative_rows(0.0), _derivative_rows(1.0)])
    b = np.vstack([start * scale, end_jet * scale])
    return np.linalg.solve(A, b)


class AnchoredTrajectory:
    """``Trajectory``: the take-off segment from ``x0``, then ``reference`` (shifted)."""

    def __init__(self, reference: Trajectory, x0: np.ndarray,
                 params: TakeoffParams | None = None) -> None:
        self.reference = reference
        self.params = params or TakeoffParams()
        self.x0 = np.asarray(x0, dtype=float).reshape(3)
        if not np.all(np.isfinite(self.x0)):
            raise ValueError(f"x0: the standing position must be finite, got {x0!r}")
        end = np.asarray(reference.jet(0.0), dtype=float)
        p = self.params
        bound = max(p.max_speed, float(np.linalg.norm(end[1])))  # the reference's own speed
        T = p.min_duration_s
        while True:
            coeffs = _segment(self.x0, end, T)
            if self._peak_speed(coeffs, T) <= bound or T >= p.max_duration_s:
                break
            T = min(T * p.growth, p.max_duration_s)
        self.takeoff_s = T
        self._coeffs = coeffs
        self.duration = T + float(getattr(reference, "duration", math.inf))

    @staticmethod
    def _peak_speed(coeffs: np.ndarray, T: float) -> float:
        us = np.linspace(0.0, 1.0, _SAMPLES)
        d1 = np.array([_derivative_rows(u)[1] for u in us]) @ coeffs / T
        return float(np.max(np.linalg.norm(d1, axis=1)))

    def jet(self, t: float) -> np.ndarray:
        if t >= self.takeoff_s:
            return np.asarray(self.reference.jet(t - self.takeoff_s), dtype=float)
        u = max(t, 0.0) / self.takeoff_s
        scale = np.array([self.takeoff_s ** -k for k in range(JET_ORDER + 1)])[:, None]
        return _derivative_rows(u) @ self._coeffs * scale
