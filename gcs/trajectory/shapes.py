"""Analytic references of section 4 (hover, circle, helix, figure-eight).

Each ``jet(t)`` returns x_ld and its derivatives 1..5 (Assumption 3), exactly.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .base import JET_ORDER, _finite, _vec3


def _sin_jet(amplitude: float, w: float, phase: float, t: float) -> tuple[float, ...]:
    """d^k/dt^k of amplitude * sin(w t + phase), k = 0..5 (d^k sin x = sin(x + k pi/2))."""
    th = w * t + phase
    s = math.sin(th)
    c = math.cos(th)
    a1 = amplitude * w
    a2 = a1 * w
    a3 = a2 * w
    a4 = a3 * w
    return (amplitude * s, a1 * c, -a2 * s, -a3 * c, a4 * s, a4 * w * c)


def _positive(name: str, value: float) -> float:
    v = _finite(name, value)
    if v <= 0.0:
        raise ValueError(f"{name}: must be > 0, got {value!r}")
    return v


def _duration(value: float) -> float:
    v = float(value)
    if math.isnan(v) or v <= 0.0:
        raise ValueError(f"duration: must be > 0 (inf allowed), got {value!r}")
    return v


def _check_fields(shape: object, *checks: tuple[str, Callable[[str, float], object]]) -> None:
    """Replace each named field of a frozen shape by its checked value, in order, then
    ``duration``; a bad field raises the check's ValueError naming it."""
    for name, check in checks:
        object.__setattr__(shape, name, check(name, getattr(shape, name)))
    object.__setattr__(shape, "duration", _duration(shape.duration))


def _circle_jet(radius: float, angular_rate: float, t: float) -> np.ndarray:
    """Jet of [A sin(w t), A cos(w t), 0] about the origin (Circle and Helix share it)."""
    j = np.zeros((JET_ORDER + 1, 3))
    j[:, 0] = _sin_jet(radius, angular_rate, 0.0, t)
    j[:, 1] = _sin_jet(radius, angular_rate, math.pi / 2, t)
    return j


@dataclass(frozen=True)
class Hover:
    """Constant position (m, NED)."""

    position: np.ndarray
    duration: float = math.inf

    def __post_init__(self) -> None:
        _check_fields(self, ("position", _vec3))

    def jet(self, t: float) -> np.ndarray:
        j = np.zeros((JET_ORDER + 1, 3))
        j[0] = self.position
        return j


@dataclass(frozen=True)
class Circle:
    """The paper's circle: center + [A sin(w t), A cos(w t), 0] (A m, w rad/s)."""

    radius: float
    angular_rate: float
    center: np.ndarray = field(default_factory=lambda: np.zeros(3))
    duration: float = math.inf

    def __post_init__(self) -> None:
        _check_fields(self, ("radius", _positive), ("angular_rate", _finite),
                      ("center", _vec3))

    def jet(self, t: float) -> np.ndarray:
        j = _circle_jet(self.radius, self.angular_rate, t)
        j[0] += self.center
        return j


@dataclass(frozen=True)
class Helix:
    """Circle with sinusoidal altitude (Fig. 5): the circle plus
    z = altitude_amplitude * sin(altitude_rate t) (m, rad/s; NED, so + is down)."""

    radius: float
    angular_rate: float
    altitude_amplitude: float
    altitude_rate: float
    center: np.ndarray = field(default_factory=lambda: np.zeros(3))
    duration: float = math.inf

    def __post_init__(self) -> None:
        _check_fields(self, ("radius", _positive), ("angular_rate", _finite),
                      ("altitude_amplitude", _finite), ("altitude_rate", _finite),
                      ("center", _vec3))

    def jet(self, t: float) -> np.ndarray:
        j = _circle_jet(self.radius, self.angular_rate, t)
        j[:, 2] = _sin_jet(self.altitude_amplitude, self.altitude_rate, 0.0, t)
        j[0] += self.center
        return j


@dataclass(frozen=True)
class FigureEight:
    """Lemniscate of Gerono in the horizontal plane:
    center + [A sin(w t), (B / 2) sin(2 w t), 0] (A, B m; w rad/s)."""

    length: float
    width: float
    angular_rate: float
    center: np.ndarray = field(default_factory=lambda: np.zeros(3))
    duration: float = math.inf

    def __post_init__(self) -> None:
        _check_fields(self, ("length", _positive), ("width", _positive),
                      ("angular_rate", _finite), ("center", _vec3))

    def jet(self, t: float) -> np.ndarray:
        j = np.zeros((JET_ORDER + 1, 3))
        j[:, 0] = _sin_jet(self.length, self.angular_rate, 0.0, t)
        j[:, 1] = _sin_jet(self.width / 2, 2 * self.angular_rate, 0.0, t)
        j[0] += self.center
        return j
