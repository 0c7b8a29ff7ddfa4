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

from gcs.trajectory import Trajectory
from gcs.trajectory.segments import rest_jet, timed_segment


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
        self._segment = timed_segment(rest_jet(self.x0), end, bound, p.min_duration_s,
                                      p.growth, p.max_duration_s)
        self.takeoff_s = self._segment.duration
        self.duration = self.takeoff_s + float(getattr(reference, "duration", math.inf))

    def jet(self, t: float) -> np.ndarray:
        if t >= self.takeoff_s:
            return np.asarray(self.reference.jet(t - self.takeoff_s), dtype=float)
        return self._segment.jet(max(t, 0.0))
