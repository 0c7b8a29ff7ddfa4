"""C^5 polynomial segments between two jets, and references chained from pieces.

A segment over [0, T] is the degree-11 polynomial that matches a start jet and an end
jet (position and five derivatives each), so a reference built from segments and
analytic pieces stays C^5 as Assumption 3 asks; ``Chain`` strings pieces on one time
axis (the ground-to-ground missions, the take-off of a single vehicle).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .base import JET_ORDER, Trajectory

DEGREE = 2 * (JET_ORDER + 1) - 1  # 11: both ends fix the jet up to the 5th derivative
_SPEED_SAMPLES = 200


def derivative_rows(u: float) -> np.ndarray:
    """(JET_ORDER + 1, DEGREE + 1): d^k/du^k of [1, u, ..., u^DEGREE] at u."""
    rows = np.zeros((JET_ORDER + 1, DEGREE + 1))
    for k in range(JET_ORDER + 1):
        for j in range(k, DEGREE + 1):
            rows[k, j] = math.perm(j, k) * u ** (j - k)
    return rows


_ENDS = np.vstack([derivative_rows(0.0), derivative_rows(1.0)])


def rest_jet(x: np.ndarray) -> np.ndarray:
    """The jet of a point at rest."""
    jet = np.zeros((JET_ORDER + 1, 3))
    jet[0] = np.asarray(x, dtype=float).reshape(3)
    return jet


class Segment:
    """``Trajectory`` over [0, duration]: from ``start`` (a (6, 3) jet) to ``end``; held at
    the ends outside it (the end jet's position only moves with its own derivatives
    inside the segment)."""

    def __init__(self, start: np.ndarray, end: np.ndarray, duration: float) -> None:
        if not (math.isfinite(duration) and duration > 0.0):
            raise ValueError(f"segment duration: must be finite and > 0, got {duration!r}")
        start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
        if start.shape != (JET_ORDER + 1, 3) or end.shape != (JET_ORDER + 1, 3):
            raise ValueError("segment: the start and end jets must be (6, 3)")
        self.duration = float(duration)
        self.start, self.end = start, end
        scale = np.array([duration ** k for k in range(JET_ORDER + 1)])[:, None]
        self._coeffs = np.linalg.solve(_ENDS, np.vstack([start * scale, end * scale]))
        self._scale = 1.0 / scale

    def jet(self, t: float) -> np.ndarray:
        u = min(max(t / self.duration, 0.0), 1.0)
        return derivative_rows(u) @ self._coeffs * self._scale

    def peak_speed(self) -> float:
        us = np.linspace(0.0, 1.0, _SPEED_SAMPLES)
        d1 = np.array([derivative_rows(u)[1] for u in us]) @ self._coeffs / self.duration
        return float(np.max(np.linalg.norm(d1, axis=1)))


def timed_segment(start: np.ndarray, end: np.ndarray, max_speed: float,
                  min_duration_s: float, growth: float = 1.25,
                  max_duration_s: float = 120.0) -> Segment:
    """The shortest segment (from ``min_duration_s``, growing by ``growth``) whose peak
    speed stays below ``max_speed`` (or ``max_duration_s``, whichever comes first)."""
    T = min_duration_s
    while True:
        seg = Segment(start, end, T)
        if seg.peak_speed() <= max_speed or T >= max_duration_s:
            return seg
        T = min(T * growth, max_duration_s)


@dataclass(frozen=True)
class Piece:
    """``trajectory`` flown from ``t0`` on the chain's axis (its own time is t - t0)."""

    t0: float
    trajectory: Trajectory


class Chain:
    """``Trajectory``: pieces one after another; each runs from its ``t0`` to the next's.
    Before the first piece the first one's start holds (its jet at 0)."""

    def __init__(self, pieces: Sequence[Piece], duration: float = math.inf) -> None:
        if not pieces:
            raise ValueError("chain: needs at least one piece")
        starts = [p.t0 for p in pieces]
        if any(b <= a for a, b in zip(starts, starts[1:], strict=False)):
            raise ValueError("chain: the pieces' start times must increase")
        self.pieces = tuple(pieces)
        self._starts = starts
        self.duration = duration

    def piece_at(self, t: float) -> int:
        k = 0
        for i, t0 in enumerate(self._starts):
            if t >= t0:
                k = i
        return k

    def jet(self, t: float) -> np.ndarray:
        piece = self.pieces[self.piece_at(t)]
        return np.asarray(piece.trajectory.jet(max(t - piece.t0, 0.0)), dtype=float)


class Glide:
    """``Trajectory``: from ``start`` at the constant velocity ``velocity`` (m/s, NED)."""

    def __init__(self, start: np.ndarray, velocity: np.ndarray, duration: float = math.inf
                 ) -> None:
        self.start = np.asarray(start, dtype=float).reshape(3)
        self.velocity = np.asarray(velocity, dtype=float).reshape(3)
        self.duration = duration

    def jet(self, t: float) -> np.ndarray:
        jet = np.zeros((JET_ORDER + 1, 3))
        jet[0] = self.start + self.velocity * t
        jet[1] = self.velocity
        return jet
