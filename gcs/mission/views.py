"""The two views of a mission: the simulator's and the controller's.

The simulator's: ``physics_params`` (``sim_bridge.physics.PhysicsParams``),
``rate_loop_params`` (one ``sim_bridge.autopilot.rate_loop.RateLoopParams`` per
vehicle) and ``initial_state`` (airborne at the reference's start plus the
mission's offset, in static hover with the scheduled cable angles).
The controller's: ``controller_config`` (``gcs.control.ControllerConfig``),
``trajectory`` (``gcs.trajectory``) and ``thrust_models`` (``gcs.link``).
The command line is the one place that builds both (design brief).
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
from gcs.link.thrust_model import ThrustModel
from gcs.runner.latency import ResponseModel
from gcs.runner.monitor import SafetyLimits
from gcs.trajectory import Circle, Helix, Hover, Trajectory
from sim_bridge.autopilot.rate_loop import RateLoopParams
from sim_bridge.faults import LinkFaults, faults_per_direction
from sim_bridge.physics import FreeState, PhysicsParams, QuadrotorParams, SystemState, hover_state

from .schema import CircleSpec, HelixSpec, LinkFaultsSpec, MissionSpec

FREE_FLYING_KINDS = ("free-flying", "free-flying-quad")


# --- simulator view ----------------------------------------------------------------
def physics_params(spec: MissionSpec) -> PhysicsParams:
    quads = tuple(
        QuadrotorParams(
            mass=v.airframe.mass,
            inertia=np.diag(v.airframe.inertia),
            arm_length=v.airframe.arm_length,
            cable_length=v.cable_length,
            motor_thrust_max=v.airframe.motor.thrust_max_n,
            motor_thrust_min=v.airframe.motor.thrust_min_n,
            motor_time_constant=v.airframe.motor.time_constant_s,
            yaw_moment_coeff=v.airframe.motor.yaw_moment_coeff_m,
            drag_coeff=v.airframe.drag_coeff,
        )
        for v in spec.vehicles
    )
    sim = spec.simulation
    return PhysicsParams(
        quads=quads,
        load_mass=None if spec.load is None else spec.load.mass,
        load_drag_coeff=0.0 if spec.load is None else spec.load.drag_coeff,
        gravity=sim.gravity,
        wind_velocity=np.array(sim.wind_velocity),
        dt=1.0 / sim.physics_rate_hz,
        seed=sim.seed,
    )


def rate_loop_params(spec: MissionSpec) -> list[RateLoopParams]:
    """PX4 defaults, then the airframe's overrides, THR_MDL_FAC from its thrust model."""
    loops = []
    for v in spec.vehicles:
        params = RateLoopParams().with_px4_param("THR_MDL_FAC", v.airframe.thrust_model.thr_mdl_fac)
        for name, value in v.airframe.rate_loop.overrides().items():
            params = params.with_px4_param(name, value)
        loops.append(params)
    return loops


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


def initial_state(spec: MissionSpec, params: PhysicsParams | None = None
                  ) -> SystemState | FreeState:
    """Airborne at x_ld(0) + offset, at rest, thrust balancing weight and cables."""
    params = params if params is not None else physics_params(spec)
    start = trajectory(spec).jet(0.0)[0] + np.array(spec.initial.offset)
    yaw = np.array([v.yaw for v in spec.vehicles])
    if spec.load is None:
        n = spec.n
        quat = np.column_stack([np.cos(yaw / 2), np.zeros(n), np.zeros(n), np.sin(yaw / 2)])
        hover = np.array([q.mass * params.gravity / 4.0 for q in params.quads])
        state = FreeState(x_quads=np.tile(start, (n, 1)), v_quads=np.zeros((n, 3)), quat=quat,
                          omega=np.zeros((n, 3)), motor_thrust=np.repeat(hover[:, None], 4, 1))
        state.validate(n)
        return state
    return hover_state(params, start, hover_cable_directions(spec), yaw)


# --- controller view ---------------------------------------------------------------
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
    if spec.n == 1 or s is None:
        return FlatOutputSchedule(beta=(0.0,) * spec.n if spec.n == 1 else (), yaw=yaw)
    az = tuple(s.azimuth) if s.azimuth is not None else None
    return FlatOutputSchedule(beta=tuple(s.beta), gamma=s.gamma, azimuths=az, yaw=yaw)


def max_thrust_n(spec: MissionSpec) -> list[float]:
    """Per-vehicle thrust limit: the safety limit if set, never above what rotors give."""
    limit = spec.safety.max_thrust_n
    return [min(v.airframe.max_thrust_n, limit) if limit is not None else v.airframe.max_thrust_n
            for v in spec.vehicles]


def thrust_models(spec: MissionSpec) -> list[ThrustModel]:
    return [ThrustModel(max_thrust_n=v.airframe.max_thrust_n,
                        thr_mdl_fac=v.airframe.thrust_model.thr_mdl_fac) for v in spec.vehicles]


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


def response_model(spec: MissionSpec) -> ResponseModel | None:
    """The ground station's latency compensation (None unless 'response-model')."""
    c = spec.controller
    if c.latency_compensation != "response-model":
        return None
    load_mass = None if spec.load is None else (c.load_mass_estimate or spec.load.mass)
    return ResponseModel(
        horizon_s=prediction_horizon(spec),
        control_period_s=1.0 / spec.simulation.control_rate_hz,
        rate_time_constant_s=max(v.airframe.rate_response_time_constant_s
                                 for v in spec.vehicles),
        thrust_time_constant_s=max(v.airframe.motor.time_constant_s for v in spec.vehicles),
        load_mass=load_mass,
        quad_masses=tuple(v.airframe.mass for v in spec.vehicles),
        cable_lengths=None if spec.load is None else tuple(v.cable_length
                                                           for v in spec.vehicles),
        gravity=spec.simulation.gravity,
        ideal_thrust=c.kind == "cooperative-ideal-thrust",
    )


def controller_config(spec: MissionSpec) -> ControllerConfig:
    c = spec.controller
    g = c.gains
    limits = max_thrust_n(spec)
    vehicles = tuple(
        VehicleModel(mass=v.airframe.mass, cable_length=v.cable_length if spec.load else None,
                     max_thrust_n=limits[i], max_tilt_deg=spec.safety.max_tilt_deg,
                     inertia_diag=tuple(v.airframe.inertia))
        for i, v in enumerate(spec.vehicles)
    )
    if c.kind in FREE_FLYING_KINDS:
        gains: CooperativeGains | FreeFlyingGains = FreeFlyingGains(
            k_x=g.k_x, k_v=g.k_v, k_Q=g.k_Q, k_yaw=g.k_yaw,
            disturbance_observer_hz=g.disturbance_observer_hz)
    else:
        gains = CooperativeGains(k_x=g.k_x, k_v=g.k_v, k_q=g.k_q, k_w=g.k_w, k_Q=g.k_Q,
                                 k_yaw=g.k_yaw, inner_weight=g.inner_weight)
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


def safety_limits(spec: MissionSpec) -> SafetyLimits:
    s = spec.safety
    fence = s.geofence
    return SafetyLimits(
        max_tilt_deg=s.max_tilt_deg,
        min_tension_n=s.min_tension_n,
        max_thrust_n=tuple(max_thrust_n(spec)),
        saturation_time_s=spec.monitor.saturation_time_s,
        max_load_error_m=spec.monitor.max_load_error_m,
        geofence_min=None if fence is None else tuple(fence.min),
        geofence_max=None if fence is None else tuple(fence.max),
    )


# --- link faults (the embedded bridge's links, for fly) -----------------------------
LinkFaultPair = tuple[LinkFaults, LinkFaults]  # (uplink, downlink)


def _fault_pair(entry: LinkFaultsSpec | None, seed: int, where: str,
                shift: int = 0) -> LinkFaultPair | None:
    """``shift`` is added to the seeds the entry gives (one entry for every link)."""
    if entry is None:
        return None
    values = entry.model_dump(exclude={"uplink", "downlink"})
    values["seed"] = seed if values["seed"] is None else values["seed"] + shift
    for name in ("uplink", "downlink"):  # an override holds only what it sets
        own = getattr(entry, name)
        if own is not None:
            values[name] = own.model_dump(exclude_unset=True, exclude_none=True)
            if "seed" in values[name]:
                values[name]["seed"] += shift
    pair = faults_per_direction(values, where)
    return None if all(f.is_clean for f in pair) else pair


def link_faults(spec: MissionSpec) -> tuple[list[LinkFaultPair | None], LinkFaultPair | None]:
    """The ``faults`` section as ``sim_bridge.faults`` settings: per vehicle link and for
    the load tracker ``(uplink, downlink)``, None for a clean link. Link k (vehicles
    0..n-1, then the tracker) defaults to seed ``simulation.seed + k``; a seed given
    in ``vehicles`` (every link) is vehicle 0's, vehicle i gets it + i, so that no two
    links lose the same datagrams."""
    f, base = spec.faults, spec.simulation.seed
    shared = f.per_vehicle is None
    entries = [f.vehicles] * spec.n if shared else f.per_vehicle
    where = "faults.vehicles" if shared else "faults.per_vehicle"
    vehicles = [_fault_pair(e, base + i, where, i if shared else 0)
                for i, e in enumerate(entries)]
    return vehicles, _fault_pair(f.load_tracker, base + spec.n, "faults.load_tracker")
