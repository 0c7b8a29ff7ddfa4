"""Safety monitor: the mission's limits checked on every cycle (``sim`` and ``fly``).

A broken limit returns one line naming the limit, the vehicle or cable, the
value and the time; the runner aborts on it (``sim`` exit code 1).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from gcs.link.snapshot import Measurements

    from .recorder import CycleRecord


@dataclass(frozen=True)
class SafetyLimits:
    """max_tilt_deg: deg. min_tension_n: N (checked when tensions are measured).
    max_thrust_n: (n,) N per vehicle; saturated longer than saturation_time_s (s)
    aborts. geofence_min/max: (3,) NED box (None: no fence). max_load_error_m: m.
    footprints, separation_margin_m: two vehicles closer than their footprints plus
    the margin (rotor discs about to touch) abort."""

    max_tilt_deg: float
    min_tension_n: float
    max_thrust_n: tuple[float, ...]
    saturation_time_s: float
    max_load_error_m: float
    geofence_min: tuple[float, float, float] | None = None
    geofence_max: tuple[float, float, float] | None = None
    # per vehicle, centre to the edge of its rotor discs (m); () checks no separation
    footprints: tuple[float, ...] = ()
    separation_margin_m: float = 0.0


GROUND_FENCE_MARGIN_M = 0.5  # below a standing vehicle: estimator noise, a bounce


class SafetyMonitor:
    """``check`` every cycle. ``slack_expected(t)``: whether the mission expects slack
    cables at t (a ground-to-ground mission before the lift and after the set-down), when
    the tension limit does not apply."""

    def __init__(self, limits: SafetyLimits,
                 slack_expected: Callable[[float], bool] | None = None) -> None:
        self.limits = limits
        self.slack_expected = slack_expected
        self._saturated_since: dict[int, float] = {}
        fenced = limits.geofence_min is not None and limits.geofence_max is not None
        self._fence_lo = tuple(limits.geofence_min) if fenced else None
        self._fence_hi = tuple(limits.geofence_max) if fenced else None
        f, margin = limits.footprints, limits.separation_margin_m
        self._pairs = [(i, j, f[i] + f[j] + margin) for i in range(len(f))
                       for j in range(i + 1, len(f))]

    def admit_ground(self, standing_z: list[float]) -> None:
        """Move the fence's downward limit to take in vehicles standing on the ground.

        A real EKF puts a vehicle on the ground anywhere within decimetres of its local
        origin (PX4 SIH: 0.3-0.4 m below it), so a fence whose floor is z = 0 would
        abort a take-off before it starts; the floor becomes the lowest standing
        position plus ``GROUND_FENCE_MARGIN_M`` where that is lower than the mission's.
        """
        if self._fence_hi is None or not standing_z:
            return
        lo_x, lo_y, floor = self._fence_hi
        self._fence_hi = (lo_x, lo_y, max(floor, max(standing_z) + GROUND_FENCE_MARGIN_M))

    def check(self, m: Measurements, rec: CycleRecord) -> str | None:
        lim = self.limits
        t = m.t
        # plain floats: n is small and this runs every cycle
        if m.tensions is not None and not (self.slack_expected is not None
                                            and self.slack_expected(t)):
            for i, T in enumerate(m.tensions.tolist()):
                if T < lim.min_tension_n:
                    return (f"cable {i}: tension {T:.3f} N below the minimum "
                            f"{lim.min_tension_n:g} N at t = {t:.3f} s")
        for i, tilt in enumerate(rec.tilt_deg.tolist()):
            if tilt > lim.max_tilt_deg:
                return (f"vehicle {i}: tilt {tilt:.1f} deg above the maximum "
                        f"{lim.max_tilt_deg:g} deg at t = {t:.3f} s")
        for i, T in enumerate(rec.thrust_n.tolist()):
            if T >= lim.max_thrust_n[i]:
                start = self._saturated_since.setdefault(i, t)
                if t - start >= lim.saturation_time_s:
                    return (f"vehicle {i}: thrust saturated at {lim.max_thrust_n[i]:g} N "
                            f"for {t - start:.2f} s (limit {lim.saturation_time_s:g} s) "
                            f"at t = {t:.3f} s")
            elif self._saturated_since:
                self._saturated_since.pop(i, None)
        if self._pairs:
            x = m.x_Q.tolist()
            for i, j, need in self._pairs:
                a, b = x[i], x[j]
                gap = math.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)
                if gap < need:
                    return (f"vehicles {i} and {j}: {gap:.2f} m apart, below the {need:.2f} m "
                            f"their rotors and the margin need, at t = {t:.3f} s")
        d = rec.x_l - rec.x_ld
        err = math.sqrt(float(d @ d))
        if err > lim.max_load_error_m:
            return (f"load error {err:.3f} m above the maximum {lim.max_load_error_m:g} m "
                    f"at t = {t:.3f} s")
        if self._fence_lo is not None:
            bodies = [] if m.x_l is None else [("load", m.x_l.tolist())]
            bodies += [(f"vehicle {i}", x) for i, x in enumerate(m.x_Q.tolist())]
            lo, hi = self._fence_lo, self._fence_hi
            for name, x in bodies:
                if not all(lo[a] <= x[a] <= hi[a] for a in range(3)):
                    return (f"{name}: position [{x[0]:.2f}, {x[1]:.2f}, {x[2]:.2f}] m outside "
                            f"the geofence at t = {t:.3f} s")
        return None
