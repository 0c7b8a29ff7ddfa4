"""Preflight feasibility (``cooplift check``): the forward flat map along the whole
reference, against the thrust, tilt and tension limits."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .forward import FlatModel, forward


@dataclass(frozen=True)
class Violation:
    """One limit violated at time t (s) by vehicle (index; -1: the whole system).

    quantity: 'thrust' (N), 'tilt' (deg), 'tension' (N) or 'singular' (value NaN,
    limit NaN; ``detail`` says why)."""

    t: float
    vehicle: int
    quantity: str
    value: float
    limit: float
    detail: str = ""


@dataclass(frozen=True)
class FeasibilityReport:
    """violations: time-ordered (first one first). peak_thrust_n, peak_tilt_deg,
    min_tension_n: (n,) extremes over the samples where the map is defined."""

    violations: list[Violation]
    peak_thrust_n: np.ndarray
    peak_tilt_deg: np.ndarray
    min_tension_n: np.ndarray
    samples: int

    @property
    def ok(self) -> bool:
        return not self.violations


def _per_vehicle(name: str, value: float | Sequence[float], n: int) -> np.ndarray:
    a = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy() \
        if np.ndim(value) == 0 else np.asarray(value, dtype=float)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected a finite number or {n} numbers, got {value!r}")
    return a


def check_feasibility(trajectory: object, model: FlatModel, *,
                      max_thrust_n: float | Sequence[float],
                      max_tilt_deg: float | Sequence[float],
                      min_tension_n: float, dt: float, duration: float,
                      t0: float = 0.0) -> FeasibilityReport:
    """Sample the reference every ``dt`` s over [t0, t0 + duration] and compare the
    nominal thrust |T_Qi r_Qi|, tilt arccos(r_Qi . e3) and tension T_i with the limits.

    ``trajectory`` has ``jet(t) -> (6, 3)``. Returns every violation in time order
    (at most one per sample, vehicle and quantity).
    """
    n = model.n
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt: must be > 0, got {dt!r}")
    if not (math.isfinite(duration) and duration >= 0.0):
        raise ValueError(f"duration: must be finite and >= 0, got {duration!r}")
    t_max = _per_vehicle("max_thrust_n", max_thrust_n, n)
    tilt_max = _per_vehicle("max_tilt_deg", max_tilt_deg, n)
    if not math.isfinite(min_tension_n):
        raise ValueError(f"min_tension_n: must be finite, got {min_tension_n!r}")
    steps = int(math.floor(duration / dt + 1e-9))
    violations: list[Violation] = []
    peak_T = np.zeros(n)
    peak_tilt = np.zeros(n)
    min_ten = np.full(n, np.inf)
    for s in range(steps + 1):
        t = t0 + s * dt
        st = forward(trajectory.jet(t), model)
        if st.singular is not None:
            violations.append(Violation(t, -1, "singular", math.nan, math.nan, st.singular))
            continue
        f = st.thrust_vectors[:, 0]
        thrust = np.linalg.norm(f, axis=1)
        tilt = np.degrees(np.arccos(np.clip(f[:, 2] / thrust, -1.0, 1.0)))
        ten = st.T[:, 0]
        peak_T = np.maximum(peak_T, thrust)
        peak_tilt = np.maximum(peak_tilt, tilt)
        min_ten = np.minimum(min_ten, ten)
        for i in range(n):
            if thrust[i] > t_max[i]:
                violations.append(Violation(t, i, "thrust", float(thrust[i]), float(t_max[i])))
            if tilt[i] > tilt_max[i]:
                violations.append(Violation(t, i, "tilt", float(tilt[i]), float(tilt_max[i])))
            if ten[i] < min_tension_n:
                violations.append(Violation(t, i, "tension", float(ten[i]),
                                            float(min_tension_n)))
    return FeasibilityReport(violations, peak_T, peak_tilt, min_ten, steps + 1)
