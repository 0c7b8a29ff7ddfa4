"""Load reference trajectories: a ``jet(t)`` is the position and its 5 derivatives."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

JET_ORDER = 5  # Assumption 3 asks x_ld of class C^5


class Trajectory(Protocol):
    """Anything with ``jet(t) -> (6, 3)`` (rows: x, x', ..., x^(5), NED m, m/s^k) and
    ``duration`` (s, ``math.inf`` for a periodic reference)."""

    duration: float

    def jet(self, t: float) -> np.ndarray: ...


def _finite(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return v


def _vec3(name: str, value: object) -> np.ndarray:
    a = np.array(value, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected 3 finite numbers, got {value!r}")
    return a


@dataclass(frozen=True)
class YawReference:
    """Heading reference of one vehicle: psi(t) = psi0 + rate t (rad, rad/s)."""

    psi0: float = 0.0
    rate: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "psi0", _finite("psi0", self.psi0))
        object.__setattr__(self, "rate", _finite("rate", self.rate))

    def at(self, t: float) -> tuple[float, float]:
        """(psi, psi') at t."""
        return self.psi0 + self.rate * t, self.rate
