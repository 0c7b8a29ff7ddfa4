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


class PositionConsistentVelocity:
    """A velocity estimate made consistent with its position estimate below 1/tau.

    x^' = v + (x - x^) / tau, and the velocity given is v + (x - x^) / tau: a
    complementary filter, the reported velocity above 1/tau and the position's
    derivative below it, with no lag where the two agree (v = x' gives x^ = x). Why: an
    EKF's velocity error need not be its position error's derivative (PX4 EKF2 on SIH's
    noisy IMU: position errors of 7-9 cm but velocity errors of 12-18 cm/s, both
    correlated over 2 s, docs/px4.md), and a PD on the two then holds an offset of
    k_v / k_x times the velocity error.
    """

    def __init__(self, time_constant_s: float) -> None:
        if not time_constant_s > 0.0:
            raise ValueError(f"velocity_from_position_s: must be > 0, got {time_constant_s!r}")
        self.tau = float(time_constant_s)
        self.reset()

    def reset(self) -> None:
        self._x: np.ndarray | None = None
        self._v: np.ndarray | None = None
        self._out: np.ndarray | None = None
        self._t: np.ndarray | None = None

    def update(self, t: float | np.ndarray, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """x, v (n, 3) sampled at ``t``: one time, or each row's own (n,) (a sample's
        stamp: over a jittery link the rows arrive at other times, and a position taken
        at the wrong time is a velocity that is not there). A row whose time has not
        moved keeps its last output."""
        x = np.asarray(x, dtype=float)
        v = np.array(v, dtype=float)
        t = np.broadcast_to(np.asarray(t, dtype=float), (x.shape[0],)).copy()
        if self._x is None:
            self._x, self._v, self._out, self._t = x.copy(), v.copy(), v.copy(), t
            return v
        h = t - self._t
        new = h > 0.0
        # a gap (the position's jump is not a velocity), or a row that was not finite
        restart = new & ((h > 0.1) | ~np.isfinite(self._x).all(axis=1))
        step = new & ~restart
        hs = np.where(step, h, 0.0)[:, None]
        # the velocity by the trapezoid (by its end value the output lagged half a step:
        # 2.5 cm/s on the paper's circle), the correction implicit: stable for any step
        x_hat = (self._x + hs * (0.5 * (v + self._v) + x / self.tau)) / (1.0 + hs / self.tau)
        out = v + (x - x_hat) / self.tau
        self._x = np.where(step[:, None], x_hat, np.where(restart[:, None], x, self._x))
        self._out = np.where(step[:, None], out, np.where(restart[:, None], v, self._out))
        self._v = np.where(new[:, None], v, self._v)
        self._t = np.where(new, t, self._t)
        return self._out.copy()
