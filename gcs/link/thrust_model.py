"""The GCS side of PX4's thrust curve: newtons <-> normalized collective thrust.

PX4 maps a normalized rotor command u in [0, 1] to thrust
``F = F_max (f u^2 + (1 - f) u)`` with ``f = THR_MDL_FAC``. With four equal rotors
at the same command, the collective is ``T = T_max (f t^2 + (1 - f) t)`` where
``T_max`` is the vehicle's full collective thrust. This module inverts that
curve for SET_ATTITUDE_TARGET's normalized thrust; it is written independently of
the simulator's mixer (``sim_bridge.autopilot``) so a shared bug cannot hide.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ThrustModel:
    """One vehicle's collective thrust curve.

    max_thrust_n: N, collective thrust at full command (e.g. 4 x 8 N).
    thr_mdl_fac: PX4 THR_MDL_FAC in [0, 1] (0: linear, 1: quadratic).
    """

    max_thrust_n: float
    thr_mdl_fac: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_thrust_n) and self.max_thrust_n > 0.0):
            raise ValueError(f"max_thrust_n: must be finite and > 0, got {self.max_thrust_n!r}")
        if not (math.isfinite(self.thr_mdl_fac) and 0.0 <= self.thr_mdl_fac <= 1.0):
            raise ValueError(f"thr_mdl_fac: must be in [0, 1], got {self.thr_mdl_fac!r}")

    def normalized(self, thrust_n: float | np.ndarray) -> float | np.ndarray:
        """Newtons -> normalized collective in [0, 1] (clipped: PX4 saturates there too).

        Solves ``f t^2 + (1 - f) t = y`` with ``y = T / T_max``; the positive root is
        written as ``2 y / ((1 - f) + sqrt((1 - f)^2 + 4 f y))`` so that f -> 0 is exact.
        """
        if isinstance(thrust_n, float):  # the per-cycle path: plain floats are 10x faster
            y = min(max(thrust_n / self.max_thrust_n, 0.0), 1.0)
            b = 1.0 - self.thr_mdl_fac
            denom = b + math.sqrt(b * b + 4.0 * self.thr_mdl_fac * y)
            return min(max(2.0 * y / denom, 0.0), 1.0) if denom > 0.0 else 0.0
        y = np.clip(np.asarray(thrust_n, dtype=float) / self.max_thrust_n, 0.0, 1.0)
        f = self.thr_mdl_fac
        b = 1.0 - f
        denom = b + np.sqrt(b * b + 4.0 * f * y)
        safe = np.where(denom > 0.0, denom, 1.0)
        t = np.clip(np.where(denom > 0.0, 2.0 * y / safe, 0.0), 0.0, 1.0)
        return float(t) if t.ndim == 0 else t

    def newtons(self, normalized: float | np.ndarray) -> float | np.ndarray:
        """Normalized collective in [0, 1] -> newtons (the forward curve)."""
        t = np.clip(np.asarray(normalized, dtype=float), 0.0, 1.0)
        f = self.thr_mdl_fac
        out = self.max_thrust_n * (f * t * t + (1.0 - f) * t)
        return float(out) if out.ndim == 0 else out
