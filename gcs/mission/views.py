"""The controller's view of a mission: trajectory, flat-output schedule, limits, gains.

``trajectory`` (``gcs.trajectory``), ``schedule`` (``gcs.control.FlatOutputSchedule``),
``controller_config`` (``gcs.control.ControllerConfig``), the thrust limits and the
prediction horizon. Pure: no simulator, link or runner, so preflight reads a mission
without them. The run-time objects (physics, rate loops, initial state, monitors,
latency compensation, link faults) are ``gcs.app.views``.
"""

from __future__ import annotations

import math

import numpy as np

from gcs.control import (
    ControllerConfig,
    CooperativeGains,
    FlatOutputSchedule,
    FreeFlyingGains,
    LoadModel,
    VehicleModel,
)
from gcs.control.params import FREE_FLYING_KINDS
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
                                 min_tension_command_n=g.min_tension_command_n)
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
        inner_loop_law=c.inner_loop_law,
        gravity=spec.simulation.gravity,
    )
