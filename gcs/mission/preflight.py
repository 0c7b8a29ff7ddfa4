"""Preflight feasibility of a mission: the nominal thrusts, tilts and tensions along
the whole reference (from flatness, ``gcs.flatness.check_feasibility``) and the
nominal positions against the geofence. ``cooplift check`` runs it alone; ``sim``
(and ``fly``) refuse a mission that fails it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gcs.flatness import FlatModel, check_feasibility, forward

from . import views
from .schema import MissionSpec


@dataclass(frozen=True)
class PreflightReport:
    feasible: bool
    first_violation: str | None  # one line: what, which vehicle, value, limit, time
    summary: str  # peaks over the reference, for the user
    samples: int
    peak_thrust_n: float = float("nan")  # nominal, over all vehicles and samples
    peak_tilt_deg: float = float("nan")
    min_tension_n: float = float("nan")  # nan without a load


def flat_model(spec: MissionSpec, believed: bool = False) -> FlatModel:
    """The flat model of the true system (the mission's masses), or with
    ``believed`` the controller's view (its load-mass estimate)."""
    sched = views.schedule(spec)
    estimate = spec.controller.load_mass_estimate if believed else None
    return FlatModel(
        load_mass=estimate or spec.load.mass,
        quad_masses=tuple(v.airframe.mass for v in spec.vehicles),
        cable_lengths=tuple(v.cable_length for v in spec.vehicles),
        beta=tuple(sched.beta),
        azimuths=tuple(sched.cable_azimuths()),
        gravity=spec.simulation.gravity,
        min_tension_share=sched.min_tension_share,
    )


def _sample_times(spec: MissionSpec, duration_s: float | None = None) -> np.ndarray:
    dt = 1.0 / spec.simulation.control_rate_hz
    span = spec.duration_s if duration_s is None else duration_s
    return np.arange(int(math.floor(span / dt + 1e-9)) + 1) * dt


class _Window:
    """``reference`` from ``t0`` on, for ``duration`` s (a ground-to-ground mission's
    carried part: from the lift to the touch-down)."""

    def __init__(self, reference: object, t0: float, duration: float) -> None:
        self.reference, self.t0, self.duration = reference, t0, duration

    def jet(self, t: float) -> np.ndarray:
        return self.reference.jet(self.t0 + t)


def carried_reference(spec: MissionSpec) -> tuple[object, float, float]:
    """(the load's reference while the cables carry it, its duration, its start on the
    run's clock): the mission's reference, or for ground to ground the lift, the
    reference and the set-down up to the touch-down."""
    plan = views.pickup_plan(spec)
    if plan is None:
        return views.trajectory(spec), spec.duration_s, 0.0
    t0 = plan.starts["lift"]
    span = plan.touchdown_t - t0
    return _Window(plan.load_reference, t0, span), span, t0


def _fence_violation(spec: MissionSpec, t: float, bodies: list[tuple[str, np.ndarray]]
                     ) -> str | None:
    fence = spec.safety.geofence
    if fence is None:
        return None
    lo, hi = np.array(fence.min), np.array(fence.max)
    for name, x in bodies:
        if np.any(x < lo) or np.any(x > hi):
            return (f"{name}: nominal position [{x[0]:.2f}, {x[1]:.2f}, {x[2]:.2f}] m outside "
                    f"the geofence at t = {t:.2f} s")
    return None


def _free_flying_quad(spec: MissionSpec) -> PreflightReport:
    """No load: T r = m (g e3 - a_d) for each vehicle on the reference plus its
    formation offset (the same acceleration for all: the formation is rigid)."""
    separation = separation_violation(spec)
    if separation is not None:
        return PreflightReport(False, separation, "", 0)
    traj = views.trajectory(spec)
    offsets = [np.array(v.formation_offset, dtype=float) for v in spec.vehicles]
    g = spec.simulation.gravity
    limits = views.max_thrust_n(spec)
    peak_T = np.zeros(spec.n)
    peak_tilt = np.zeros(spec.n)
    times = _sample_times(spec)
    for t in times:
        jet = traj.jet(float(t))
        fence = _fence_violation(spec, float(t), [(f"vehicle {i}", jet[0] + offsets[i])
                                                  for i in range(spec.n)])
        if fence:
            return PreflightReport(False, fence, "", len(times))
        for i, v in enumerate(spec.vehicles):
            f = v.airframe.mass * (np.array([0.0, 0.0, g]) - jet[2])
            T = float(np.linalg.norm(f))
            tilt = math.degrees(math.acos(min(max(f[2] / T, -1.0), 1.0)))
            peak_T[i], peak_tilt[i] = max(peak_T[i], T), max(peak_tilt[i], tilt)
            if T > limits[i]:
                return PreflightReport(False, f"vehicle {i}: thrust {T:.2f} N above the limit "
                                       f"{limits[i]:g} N at t = {t:.2f} s", "", len(times))
            if tilt > spec.safety.max_tilt_deg:
                return PreflightReport(False, f"vehicle {i}: tilt {tilt:.1f} deg above the "
                                       f"limit {spec.safety.max_tilt_deg:g} deg at t = {t:.2f} s",
                                       "", len(times))
    summary = (f"peak thrust {peak_T.max():.2f} N, peak tilt {peak_tilt.max():.1f} deg "
               f"over {spec.duration_s:g} s")
    return PreflightReport(True, None, summary, len(times), float(peak_T.max()),
                           float(peak_tilt.max()))


def separation_violation(spec: MissionSpec) -> str | None:
    """Two vehicles whose nominal positions bring their rotor discs within the margin.
    The formation is rigid: with a load the schedule is constant, so every pair's
    distance |l_i q_i - l_j q_j| is the same all along the reference (in the total-
    tension frame); without one the vehicles keep their formation offsets."""
    if spec.n < 2 or spec.safety.separation_margin_m is None:
        return None
    if spec.load is None:
        x = np.array([v.formation_offset for v in spec.vehicles], dtype=float)
    else:
        q = views.hover_cable_directions(spec)
        x = -np.array([v.cable_length for v in spec.vehicles])[:, None] * q  # from the load
    for i in range(spec.n):
        for j in range(i + 1, spec.n):
            gap = float(np.linalg.norm(x[i] - x[j]))
            need = (spec.vehicles[i].airframe.footprint_radius_m
                    + spec.vehicles[j].airframe.footprint_radius_m
                    + spec.safety.separation_margin_m)
            if gap < need:
                return (f"vehicles {i} and {j}: {gap:.2f} m apart in formation, below the "
                        f"{need:.2f} m their rotors and safety.separation_margin_m need")
    return None


_UNITS = {"thrust": "N", "tilt": "deg", "tension": "N"}
_WORD = {"thrust": "above", "tilt": "above", "tension": "below"}


def preflight(spec: MissionSpec) -> PreflightReport:
    """Feasibility of the reference for this mission (raises ValueError if the
    schedule itself is singular)."""
    if spec.load is None:
        return _free_flying_quad(spec)
    traj, span, t0 = carried_reference(spec)
    model = flat_model(spec)
    dt = 1.0 / spec.simulation.control_rate_hz
    rep = check_feasibility(traj, model, max_thrust_n=views.max_thrust_n(spec),
                            max_tilt_deg=spec.safety.max_tilt_deg,
                            min_tension_n=spec.safety.min_tension_n, dt=dt, duration=span)
    first = None
    if rep.violations:
        v = rep.violations[0]
        if v.quantity == "singular":
            first = f"flat outputs singular at t = {t0 + v.t:.2f} s: {v.detail}"
        else:
            who = f"cable {v.vehicle}" if v.quantity == "tension" else f"vehicle {v.vehicle}"
            unit = _UNITS[v.quantity]
            first = (f"{who}: {v.quantity} {v.value:.2f} {unit} {_WORD[v.quantity]} the limit "
                     f"{v.limit:g} {unit} at t = {t0 + v.t:.2f} s")
    if first is None:
        first = separation_violation(spec)
    if first is None and spec.safety.geofence is not None:
        fence = spec.safety.geofence
        lo, hi = np.array(fence.min), np.array(fence.max)
        reach = max(v.cable_length for v in spec.vehicles)  # vehicles are within l_i
        for t in _sample_times(spec, span):
            jet = traj.jet(float(t))
            x_l = jet[0]
            if np.all(x_l - reach >= lo) and np.all(x_l + reach <= hi):
                continue  # the whole cable sphere is inside: no need for the flat map
            st = forward(jet, model)
            bodies = [("load", x_l)] + [(f"vehicle {i}", st.x_Q[i, 0]) for i in range(spec.n)]
            first = _fence_violation(spec, t0 + float(t), bodies)
            if first:
                break
    what = f"{span:g} s" if t0 == 0.0 else f"{span:.4g} s of lift, carry and set-down"
    summary = (f"peak thrust {rep.peak_thrust_n.max():.2f} N, peak tilt "
               f"{rep.peak_tilt_deg.max():.1f} deg, min tension {rep.min_tension_n.min():.2f} N "
               f"over {what}")
    return PreflightReport(first is None, first, summary, rep.samples,
                           float(rep.peak_thrust_n.max()), float(rep.peak_tilt_deg.max()),
                           float(rep.min_tension_n.min()))
