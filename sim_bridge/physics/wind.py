"""Gusts: the wind's turbulent part as a first-order Gauss-Markov process per axis
(exponentially correlated, stationary standard deviation ``std_mps``, correlation
time ``time_constant_s``; the vertical part scaled by ``vertical_ratio``). The
simplest model with the right spectrum shape at low frequency (Dryden's first-order
form); the mean wind is ``PhysicsParams.wind_velocity``. Exact discretisation:
g_{k+1} = a g_k + std sqrt(1 - a^2) N(0, 1), a = exp(-dt / tau), so the statistics do
not depend on how often the plant updates it. Seeded: the same mission, the same gusts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GustParams:
    std_mps: float = 0.0
    time_constant_s: float = 2.0
    vertical_ratio: float = 0.5
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("std_mps", "vertical_ratio"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"gusts.{name}: must be >= 0, got {v!r}")
        if not (math.isfinite(self.time_constant_s) and self.time_constant_s > 0.0):
            raise ValueError(f"gusts.time_constant_s: must be > 0, got "
                             f"{self.time_constant_s!r}")

    @property
    def active(self) -> bool:
        return self.std_mps > 0.0


class Gusts:
    """``advance(dt) -> gust velocity (3,) NED`` after another ``dt`` seconds; starts
    from a draw of the stationary distribution (a flight enters turbulence already
    developed)."""

    def __init__(self, params: GustParams) -> None:
        self.params = params
        self._rng = np.random.default_rng(params.seed)
        self._scale = params.std_mps * np.array([1.0, 1.0, params.vertical_ratio])
        self.velocity = self._scale * self._rng.standard_normal(3)

    def advance(self, dt: float) -> np.ndarray:
        if dt > 0.0:
            a = math.exp(-dt / self.params.time_constant_s)
            self.velocity = a * self.velocity + self._scale * math.sqrt(1.0 - a * a) \
                * self._rng.standard_normal(3)
        return self.velocity
