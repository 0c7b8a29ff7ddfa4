"""The simulator's view of a mission: what the embedded bridge, the PX4 bridge and
``cooplift sim`` build the plant from.

``physics_params`` (``sim_bridge.physics.PhysicsParams``), ``rate_loop_params`` (one
``sim_bridge.autopilot.rate_loop.RateLoopParams`` per vehicle), ``initial_state``
(airborne at the reference's start plus the mission's offset, in static hover with
the scheduled cable angles) and ``link_faults`` (the embedded bridge's fault proxies).
Imported only where a simulator runs: flying real vehicles never loads it.
"""

from __future__ import annotations

import numpy as np

from gcs.flatness.frame import tension_ratios
from gcs.mission.schema import LinkFaultsSpec, MissionSpec
from gcs.mission.views import hover_cable_directions, pickup_plan, schedule, trajectory
from sim_bridge.autopilot.rate_loop import RateLoopParams
from sim_bridge.faults import LinkFaults, faults_per_direction
from sim_bridge.physics import (
    FreeState,
    PhysicsParams,
    QuadrotorParams,
    SystemState,
    hover_state,
    load_ground_state,
)
from sim_bridge.physics.wind import GustParams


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
        gusts=GustParams(std_mps=sim.gusts.std_mps, time_constant_s=sim.gusts.time_constant_s,
                         vertical_ratio=sim.gusts.vertical_ratio, seed=sim.seed),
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


def initial_state(spec: MissionSpec, params: PhysicsParams | None = None
                  ) -> SystemState | FreeState:
    """Airborne at x_ld(0) + offset, at rest, thrust balancing weight and cables; for
    ground to ground the load resting on the ground, the vehicles standing beside it."""
    params = params if params is not None else physics_params(spec)
    yaw = np.array([v.yaw for v in spec.vehicles])
    plan = pickup_plan(spec)
    if plan is not None:  # the load on the ground, the vehicles standing beside it
        return load_ground_state(params, plan.load_start, plan.stands, yaw)
    start = trajectory(spec).jet(0.0)[0] + np.array(spec.initial.offset)
    if spec.load is None:
        n = spec.n
        quat = np.column_stack([np.cos(yaw / 2), np.zeros(n), np.zeros(n), np.sin(yaw / 2)])
        hover = np.array([q.mass * params.gravity / 4.0 for q in params.quads])
        offsets = np.array([v.formation_offset for v in spec.vehicles], dtype=float)
        state = FreeState(x_quads=start + offsets, v_quads=np.zeros((n, 3)), quat=quat,
                          omega=np.zeros((n, 3)), motor_thrust=np.repeat(hover[:, None], 4, 1))
        state.validate(n)
        return state
    # start in the split the controller plans (n > 3 leaves it free: the plant would
    # otherwise pick its own, and the first cycles would move the load between them)
    sched = schedule(spec)
    shares = tension_ratios(sched.beta, sched.cable_azimuths(), sched.min_tension_share)
    return hover_state(params, start, hover_cable_directions(spec), yaw,
                       tensions=shares * spec.load.mass * params.gravity)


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
