"""The controller's view of a mission: trajectory, flat-output schedule, limits, gains.

``trajectory`` (``gcs.trajectory``), ``schedule`` (``gcs.control.FlatOutputSchedule``),
``controller_config`` (``gcs.control.ControllerConfig``), the thrust limits and the
prediction horizon. Pure: no simulator, link or runner, so preflight reads a mission
without them. The run-time objects (physics, rate loops, initial state, monitors,
latency compensation, link faults) are ``gcs.app.views``.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import fields, replace

import numpy as np

from gcs.control import (
    Controller,
    ControllerConfig,
    CooperativeGains,
    FlatOutputSchedule,
    FreeFlyingGains,
    LoadModel,
    VehicleModel,
    make_controller,
)
from gcs.control.freeflying import FreeFlyingLaw
from gcs.control.params import FREE_FLYING_KINDS
from gcs.control.pickup import GroundToGroundController, PickupPlan, PickupTiming, plan_pickup
from gcs.flatness.frame import tension_ratios
from gcs.trajectory import Circle, Helix, Hover, Trajectory

from .schema import CircleSpec, HelixSpec, MissionSpec


def hover_cable_directions(spec: MissionSpec) -> np.ndarray:
    """Cable directions q_i at rest (q_t = e3) from the schedule, eq. (22).

    The frame convention is gcs.flatness's (docs/controller.md): with q_t = e3,
    y' = e2 and z' = -e1, q_i = cos(b_i) e3 + sin(b_i) (cos(a_i) e2 - sin(a_i) e1).
    """
    sched = schedule(spec)
    out = np.empty((spec.n, 3))
    for i, (b, a) in enumerate(zip(sched.beta, sched.cable_azimuths(), strict=True)):
        out[i] = [-math.sin(b) * math.sin(a), math.sin(b) * math.cos(a), math.cos(b)]
    return out


def trajectory(spec: MissionSpec) -> Trajectory:
    tr = spec.trajectory
    if isinstance(tr, CircleSpec):
        return Circle(radius=tr.radius, angular_rate=tr.omega, center=np.array(tr.center))
    if isinstance(tr, HelixSpec):
        return Helix(radius=tr.radius, angular_rate=tr.omega,
                     altitude_amplitude=tr.altitude_amplitude, altitude_rate=tr.altitude_omega,
                     center=np.array(tr.center))
    return Hover(position=np.array(tr.position))


def schedule(spec: MissionSpec) -> FlatOutputSchedule:
    yaw = tuple(v.yaw for v in spec.vehicles)
    s = spec.schedule
    if spec.load is None:  # a formation of load-free vehicles: only their headings
        return FlatOutputSchedule(beta=(0.0,) * spec.n, yaw=yaw, cables=spec.n == 1)
    if spec.n == 1 or s is None:
        return FlatOutputSchedule(beta=(0.0,) * spec.n if spec.n == 1 else (), yaw=yaw)
    az = tuple(s.azimuth) if s.azimuth is not None else None
    return FlatOutputSchedule(beta=tuple(s.beta), gamma=s.gamma, azimuths=az, yaw=yaw,
                              min_tension_share=s.min_tension_share)


def max_thrust_n(spec: MissionSpec) -> list[float]:
    """Per-vehicle thrust limit: the safety limit if set, never above what rotors give."""
    limit = spec.safety.max_thrust_n
    return [min(v.airframe.max_thrust_n, limit) if limit is not None else v.airframe.max_thrust_n
            for v in spec.vehicles]


def prediction_horizon(spec: MissionSpec) -> float:
    """Look-ahead of the control law (s): the mission's, or half the command hold plus
    the airframe's rate-response time constant (docs/reproduction.md, error budget)."""
    c = spec.controller
    if c.latency_compensation == "none":
        return 0.0
    if c.prediction_horizon_s is not None:
        return c.prediction_horizon_s
    hold = 0.5 / spec.simulation.control_rate_hz
    if c.kind == "cooperative-ideal-thrust":
        return hold  # the thrust vector acts at once, held for one period
    return hold + max(v.airframe.rate_response_time_constant_s for v in spec.vehicles)


def controller_config(spec: MissionSpec) -> ControllerConfig:
    c = spec.controller
    g = c.gains
    limits = max_thrust_n(spec)
    vehicles = tuple(
        VehicleModel(mass=v.airframe.mass, cable_length=v.cable_length if spec.load else None,
                     max_thrust_n=limits[i], max_tilt_deg=spec.safety.max_tilt_deg,
                     inertia_diag=tuple(v.airframe.inertia),
                     formation_offset=tuple(v.formation_offset))
        for i, v in enumerate(spec.vehicles)
    )
    if c.kind in FREE_FLYING_KINDS:
        gains: CooperativeGains | FreeFlyingGains = FreeFlyingGains(
            k_x=g.k_x, k_v=g.k_v, k_Q=g.k_Q, k_yaw=g.k_yaw,
            disturbance_observer_hz=g.disturbance_observer_hz)
    else:
        gains = CooperativeGains(k_x=g.k_x, k_v=g.k_v, k_q=g.k_q, k_w=g.k_w, k_Q=g.k_Q,
                                 k_yaw=g.k_yaw, inner_weight=g.inner_weight, k_i=g.k_i,
                                 integral_limit_mps2=g.integral_limit_mps2,
                                 integral_zone_m=g.integral_zone_m,
                                 load_mass_time_constant_s=g.load_mass_time_constant_s,
                                 min_tension_command_n=g.min_tension_command_n,
                                 disturbance_observer_hz=g.disturbance_observer_hz)
    load = None
    if spec.load is not None:
        load = LoadModel(mass=c.load_mass_estimate or spec.load.mass)
    return ControllerConfig(
        kind=c.kind,
        vehicles=vehicles,
        load=load,
        gains=gains,
        schedule=schedule(spec),
        control_rate_hz=spec.simulation.control_rate_hz,
        # the controller predicts itself only when asked to (else the runner does)
        prediction_horizon_s=(prediction_horizon(spec)
                              if c.latency_compensation == "controller" else 0.0),
        r_star_derivative=c.r_star_derivative,
        cable_direction_derivative=c.cable_direction_derivative,
        filter_time_constant_s=c.filter_time_constant_s,
        velocity_from_position_s=c.velocity_from_position_s,
        inner_loop_law=c.inner_loop_law,
        gravity=spec.simulation.gravity,
    )


# --- ground to ground (gcs.control.pickup) ----------------------------------------------
_PLANS: dict[int, tuple[weakref.ref, PickupPlan | None]] = {}


def pickup_plan(spec: MissionSpec) -> PickupPlan | None:
    """The ground-to-ground timeline of a mission with that section (else None), built
    once per spec: a run asks for it from its views, controllers, lifecycle and
    preflight, and they must all fly the one plan (the plan is immutable)."""
    hit = _PLANS.get(id(spec))
    if hit is not None and hit[0]() is spec:
        return hit[1]
    plan = _build_pickup_plan(spec)
    for key in [k for k, (ref, _) in _PLANS.items() if ref() is None]:
        del _PLANS[key]
    _PLANS[id(spec)] = (weakref.ref(spec), plan)
    return plan


def _build_pickup_plan(spec: MissionSpec) -> PickupPlan | None:
    g = spec.ground_to_ground
    if g is None:
        return None
    sched = schedule(spec)
    shares = tension_ratios(sched.beta, sched.cable_azimuths(), sched.min_tension_share)
    # the section's speeds and durations, by their shared names
    timing = PickupTiming(**{f.name: getattr(g, f.name) for f in fields(PickupTiming)
                             if f.name in type(g).model_fields})
    return plan_pickup(trajectory(spec), spec.duration_s, hover_cable_directions(spec),
                       [v.cable_length for v in spec.vehicles],
                       shares * spec.load.mass * spec.simulation.gravity, g.stand_ratio,
                       g.target, timing)


def flight_duration(spec: MissionSpec) -> float:
    """Seconds a run flies: ``duration_s``, or the whole ground-to-ground timeline."""
    plan = pickup_plan(spec)
    return spec.duration_s if plan is None else plan.duration


def vehicle_phase_config(spec: MissionSpec) -> ControllerConfig:
    """The vehicles' own position loop for the ground-to-ground phases without the
    cooperative law: the mission's vehicles and heading, no load, its own gains."""
    base = controller_config(spec)
    g, c = spec.ground_to_ground, spec.controller.gains
    vehicles = tuple(replace(v, cable_length=None) for v in base.vehicles)
    return replace(base, kind="free-flying-quad", vehicles=vehicles, load=None,
                   gains=FreeFlyingGains(k_x=g.vehicle_k_x, k_v=g.vehicle_k_v, k_Q=c.k_Q,
                                         k_yaw=c.k_yaw),
                   schedule=FlatOutputSchedule(beta=(0.0,) * spec.n, yaw=base.schedule.yaw,
                                               cables=spec.n == 1),
                   prediction_horizon_s=0.0)


def mission_controller(spec: MissionSpec, config: ControllerConfig,
                       reference: Trajectory) -> Controller | GroundToGroundController:
    """The controller a run flies on ``reference`` (``flown_reference(spec)`` or a
    take-off anchored on it): ``config``'s, or for a ground-to-ground mission that one
    inside the plan, whose load reference ``reference`` then is."""
    plan = pickup_plan(spec)
    if plan is None:
        return make_controller(config, reference)
    if reference is not plan.load_reference:
        raise ValueError("reference: a ground-to-ground mission flies its plan's load "
                         "reference (flown_reference)")
    vehicle_law = FreeFlyingLaw(vehicle_phase_config(spec), reference)
    return GroundToGroundController(make_controller(config, reference), vehicle_law, plan)


def flown_reference(spec: MissionSpec) -> Trajectory:
    """The load's reference over the whole run (the plan's for ground to ground)."""
    plan = pickup_plan(spec)
    return trajectory(spec) if plan is None else plan.load_reference
