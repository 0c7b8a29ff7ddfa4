"""The paper's numerical option for derivatives (section 4): a dirty derivative."""

from __future__ import annotations

import numpy as np


class DirtyDerivative:
    """d = s / (tau s + 1) u, discretised by backward Euler on the filter state.

    z' = (u - z) / tau, output d = (u - z) / tau. The first sample initialises z = u
    (output 0): the paper's "step input to the derivative" is avoided, at the price
    of a start-up lag. Time steps come from the sample times (any rate).
    """

    def __init__(self, time_constant: float) -> None:
        if not time_constant > 0.0:
            raise ValueError(f"filter_time_constant_s: must be > 0, got {time_constant!r}")
        self.tau = float(time_constant)
        self._z: np.ndarray | None = None
        self._t = 0.0

    def reset(self) -> None:
        self._z = None

    def update(self, u: np.ndarray, t: float) -> np.ndarray:
        if self._z is None or t <= self._t:
            if self._z is None:
                self._z = np.array(u, dtype=float)
                self._t = t
                return np.zeros_like(self._z)
            return (u - self._z) / self.tau
        dt = t - self._t
        self._z = (self.tau * self._z + dt * u) / (self.tau + dt)
        self._t = t
        return (u - self._z) / self.tau


def tangent(v: np.ndarray, unit: np.ndarray) -> np.ndarray:
    """Rows of v with their component along the unit rows of ``unit`` removed."""
    return v - np.einsum("ij,ij->i", v, unit)[:, None] * unit
