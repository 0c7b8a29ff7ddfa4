"""The emulated autopilot's state estimate: the plant's truth plus an estimator's errors.

Real PX4 reports its EKF2 estimate, not the truth; on a shaking frame (PX4 SIH's
vibration-like IMU noise) the estimate wanders by centimetres and degrees for seconds
at a time, and a ground station flying on it tracks the wandering. Each error here is
a Gauss-Markov process per axis (stationary standard deviation, correlation time: where
its autocorrelation falls to 1/e), identified against the real firmware in the loop
(docs/px4.md): position, velocity, and the attitude as a small rotation in the body
frame. Velocity and attitude are first-order, e' = a e + std sqrt(1 - a^2) N(0, 1),
a = exp(-dt / tau) (exact: the statistics do not depend on how often it is sampled).
The position is second-order, that process passed through a second lag of the same
time constant tau_2 = tau / 2.146 (autocorrelation (1 + t / tau_2) exp(-t / tau_2)):
EKF2's position error is smooth, its increments growing in proportion to the lag (2-3 %
of its standard deviation over 20 ms, 8-13 % over 0.1 s, on SIH's noisy IMU), where a
first-order process's grow as the square root (15 % and 32 %), and a ground station
that chased that roughness flew 45 % worse than against the real firmware. Seeded: runs
repeat.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

Vec3 = tuple[float, float, float]
# (1 + x) exp(-x) = 1/e: the second-order process's 1/e time in units of its stage's
SECOND_ORDER_1_OVER_E = 2.146


@dataclass(frozen=True)
class EstimateErrorParams:
    """Standard deviations (m, m/s, rad; per NED axis, the attitude's per body axis) and
    correlation times (s). All zero: the estimate is the truth."""

    position_std_m: Vec3 = (0.0, 0.0, 0.0)
    position_tau_s: float = 2.0
    velocity_std_mps: Vec3 = (0.0, 0.0, 0.0)
    velocity_tau_s: float = 2.0
    attitude_std_rad: Vec3 = (0.0, 0.0, 0.0)
    attitude_tau_s: float = 2.0

    def __post_init__(self) -> None:
        for name in ("position_std_m", "velocity_std_mps", "attitude_std_rad"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (3,) or not np.all(np.isfinite(v)) or np.any(v < 0):
                raise ValueError(f"estimate_error.{name}: 3 values >= 0")
        for name in ("position_tau_s", "velocity_tau_s", "attitude_tau_s"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"estimate_error.{name}: must be > 0")

    @property
    def active(self) -> bool:
        return any(any(getattr(self, n)) for n in ("position_std_m", "velocity_std_mps",
                                                   "attitude_std_rad"))


class EstimateErrors:
    """The errors of n vehicles' estimates, advanced by ``at(t)`` to simulated time t."""

    def __init__(self, params: list[EstimateErrorParams], seed: int) -> None:
        self.params = params
        self.rng = np.random.default_rng(seed)
        n = len(params)
        self.position = np.zeros((n, 3))
        self._position_drive = np.zeros((n, 3))  # the first stage of the position's
        self.velocity = np.zeros((n, 3))
        self.attitude = np.zeros((n, 3))
        self._t: float | None = None

    def at(self, t: float) -> None:
        dt = 0.0 if self._t is None else t - self._t
        self._t = t
        if dt <= 0.0:
            return
        for i, p in enumerate(self.params):
            tau_2 = p.position_tau_s / SECOND_ORDER_1_OVER_E
            # the drive has the variance that leaves the lagged position its std
            # (a lag of the same time constant halves a first-order process's variance)
            for err, std, tau in ((self._position_drive, np.asarray(p.position_std_m)
                                   * math.sqrt(2.0), tau_2),
                                  (self.velocity, p.velocity_std_mps, p.velocity_tau_s),
                                  (self.attitude, p.attitude_std_rad, p.attitude_tau_s)):
                a = math.exp(-dt / tau)
                err[i] = a * err[i] + np.asarray(std) * math.sqrt(1.0 - a * a) * \
                    self.rng.standard_normal(3)
            a = math.exp(-dt / tau_2)
            self.position[i] = a * self.position[i] + (1.0 - a) * self._position_drive[i]


def rotated(quat: np.ndarray, body_rotvec: np.ndarray) -> np.ndarray:
    """(w, x, y, z) ``quat`` turned by the small body-frame rotation ``body_rotvec`` (rad):
    q (x) exp(rotvec / 2)."""
    angle = float(np.linalg.norm(body_rotvec))
    if angle == 0.0:
        return quat
    axis = body_rotvec / angle
    dw, (dx, dy, dz) = math.cos(angle / 2), axis * math.sin(angle / 2)
    w, x, y, z = quat
    out = np.array([w * dw - x * dx - y * dy - z * dz, w * dx + x * dw + y * dz - z * dy,
                    w * dy - x * dz + y * dw + z * dx, w * dz + x * dy - y * dx + z * dw])
    out /= np.linalg.norm(out)
    return out if out[0] >= 0.0 else -out
