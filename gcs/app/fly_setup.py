"""What ``cooplift fly`` and ``cooplift bridge`` build from a mission (called by the CLI).

- ``fly_views``: the controller's view (config, trajectory, thrust models, limits,
  latency model) and the simulator's view (for the embedded bridge).
- ``bridge_setup``: the embedded bridge's configuration, on PX4 SITL's ports and
  ids by default (instance i: sysid ``sysid_start + i``, binds 14580 + i, sends to
  14540 + i; the load tracker, sysid 100, sends to vehicle 0's port 14540).
- ``link_config``: the ground link for the bridge's ports or ``--connect`` URLs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gcs.app import views as run_views
from gcs.link import LinkConfig, LoadTrackerEndpoint, ThrustModel, VehicleEndpoint
from gcs.mission import MissionSpec, views
from gcs.mission.preflight import flat_model, preflight
from gcs.runner.latency import ResponseModel
from gcs.runner.monitor import SafetyLimits

if TYPE_CHECKING:  # the simulator is imported only where one runs (not by --connect)
    from sim_bridge.physics import PhysicsParams

IDEAL_THRUST_KIND = "cooperative-ideal-thrust"  # needs thrust vectors: sim only


@dataclass(frozen=True)
class Ports:
    """UDP ports of the embedded bridge (PX4 SITL's by default)."""

    vehicle_base: int = 14580  # the bridge binds vehicle_base + i
    gcs_base: int = 14540  # and sends to gcs_base + i, where the link listens
    mocap: int = 14600  # the tracker binds this and sends to gcs_base
    host: str = "127.0.0.1"


@dataclass(frozen=True)
class FlyViews:
    """Both views of a mission for ``fly``; ``feasibility_problem`` None when feasible.

    The simulator's view (``physics``, ``rate_loops``, ``initial_state``) is built on
    first use, by the embedded or PX4 bridge: flying real vehicles never loads it."""

    spec: MissionSpec
    controller_config: Any
    trajectory: Any
    thrust_models: list[ThrustModel]
    limits: SafetyLimits
    response: ResponseModel | None
    feasibility_problem: str | None
    flat_model: Any = None  # the controller's flat model: nominal vehicle references logged

    @cached_property
    def physics(self) -> PhysicsParams:
        from gcs.app import sim_views

        return sim_views.physics_params(self.spec)

    @cached_property
    def rate_loops(self) -> list[Any]:
        from gcs.app import sim_views

        return sim_views.rate_loop_params(self.spec)

    @cached_property
    def initial_state(self) -> Any:
        from gcs.app import sim_views

        spec = self.spec
        if spec.initial.ground_start:
            return ground_start(spec, self.physics)
        return sim_views.initial_state(spec, self.physics)


def ground_start(spec: MissionSpec, physics: PhysicsParams) -> Any:
    """The mission's vehicles at rest on the ground below their airborne start."""
    from gcs.app import sim_views
    from sim_bridge.physics import ground_state

    x = np.array(sim_views.initial_state(spec, physics).x_quads, dtype=float)
    x[:, 2] = 0.0
    return ground_state(physics, x, np.array([v.yaw for v in spec.vehicles]))


def fly_views(spec: MissionSpec) -> FlyViews:
    """ValueError (one line) for a mission ``fly`` cannot run."""
    if spec.controller.kind == IDEAL_THRUST_KIND:
        raise ValueError(f"controller.kind: {IDEAL_THRUST_KIND!r} applies thrust vectors "
                         "directly; only 'cooplift sim' can run it")
    report = preflight(spec)
    ground = spec.ground_to_ground is not None  # each vehicle's reference: the controller's
    return FlyViews(
        spec=spec, controller_config=views.controller_config(spec),
        trajectory=views.flown_reference(spec), thrust_models=run_views.thrust_models(spec),
        limits=run_views.safety_limits(spec), response=run_views.response_model(spec),
        feasibility_problem=None if report.feasible else report.first_violation,
        flat_model=None if spec.load is None or ground else flat_model(spec, believed=True))


# PX4 onboard-link streams fly does not read (-1 stops them on that link only); the
# controller's inputs (ATTITUDE_QUATERNION, LOCAL_POSITION_NED) are raised instead.
UNUSED_STREAMS = ("ATTITUDE", "HIGHRES_IMU", "GLOBAL_POSITION_INT", "ODOMETRY")


def telemetry_rates(spec: MissionSpec) -> dict[str, float]:
    """The controller's inputs at the control rate (at least PX4's 100 Hz attitude)."""
    rate = max(100.0, spec.simulation.control_rate_hz)
    rates = {"ATTITUDE_QUATERNION": rate, "LOCAL_POSITION_NED": rate}
    rates.update(dict.fromkeys(UNUSED_STREAMS, -1.0))
    return rates


def read_signing_key(path: str | Path | None) -> bytes | None:
    """A 32-byte MAVLink 2 key: the file holds 32 raw bytes or 64 hex digits."""
    if path is None:
        return None
    data = Path(path).read_bytes()
    text = data.strip()
    if len(text) == 64:
        try:
            return bytes.fromhex(text.decode("ascii"))
        except (UnicodeDecodeError, ValueError):
            pass
    if len(data) != 32:
        raise ValueError(f"bridge.signing_key_file: {path} must hold 32 bytes or 64 hex digits")
    return data


def bridge_setup(spec: MissionSpec, fv: FlyViews, ports: Ports = Ports()) -> tuple:
    """(BridgeConfig, PhysicsParams, rate loops, initial state) for ``sim_bridge``."""
    from sim_bridge.autopilot.config import AutopilotConfig
    from sim_bridge.autopilot.modes import Mode
    from sim_bridge.autopilot.position_control import PositionControlParams
    from sim_bridge.runtime.config import BridgeConfig, LockstepConfig, MocapConfig

    b = spec.bridge
    key = read_signing_key(b.signing_key_file)
    ground = spec.initial.ground_start or spec.ground_to_ground is not None
    aps = tuple(
        AutopilotConfig(sysid=b.sysid_start + i, instance=i, host=ports.host,
                        offboard_port=ports.vehicle_base + i,
                        offboard_remote_port=ports.gcs_base + i, signing_key=key,
                        initial_armed=not ground, ground_start=ground,
                        initial_mode=Mode.AUTO_LOITER,
                        position_control=PositionControlParams(**{
                            k.lower(): v for k, v in
                            spec.vehicles[i].airframe.attitude_loop.overrides().items()}),
                        gyro_noise_std_rad_s=spec.vehicles[i].airframe.imu.gyro_noise_std_rad_s,
                        gyro_cutoff_hz=spec.vehicles[i].airframe.imu.gyro_cutoff_hz,
                        estimate_error=estimate_error(spec.vehicles[i].airframe.estimate_error))
        for i in range(spec.n))
    mocap = None
    if spec.load is not None:
        mocap = MocapConfig(rate_hz=b.mocap_rate_hz, noise_std_m=b.mocap_noise_m,
                            latency_s=b.mocap_latency_s, port=ports.mocap,
                            remote_port=ports.gcs_base, host=ports.host,
                            signing_key=key)  # a keyed ground station drops unsigned ODOMETRY
    step = 1.0 / spec.simulation.control_rate_hz
    config = BridgeConfig(autopilots=aps, mocap=mocap, lockstep=LockstepConfig(step_s=step),
                          seed=spec.simulation.seed)
    return config, fv.physics, fv.rate_loops, fv.initial_state


def estimate_error(e: Any) -> Any:
    """The airframe's ``estimate_error`` section as the emulated autopilot's parameters."""
    from sim_bridge.autopilot.estimate import EstimateErrorParams

    return EstimateErrorParams(
        position_std_m=tuple(e.position_std_m), position_tau_s=e.position_tau_s,
        velocity_std_mps=tuple(e.velocity_std_mps), velocity_tau_s=e.velocity_tau_s,
        attitude_std_rad=tuple(math.radians(a) for a in e.attitude_std_deg),
        attitude_tau_s=e.attitude_tau_s)


def embedded_urls(spec: MissionSpec, ports: Ports = Ports()) -> tuple[list[str], str | None]:
    """The links to the embedded bridge: to each vehicle's bound port (udpout: the
    address is known before anything is heard, so a lockstep bridge can be stepped at
    once), and the tracker where it sends (udpin on ``gcs_base``)."""
    urls = [f"udpout://{ports.host}:{ports.vehicle_base + i}" for i in range(spec.n)]
    tracker = f"udpin://{ports.host}:{ports.gcs_base}" if spec.load is not None else None
    return urls, tracker


# A mode change lost with its ACK on a 20 % lossy link (each way): 1.7 % of the time
# after 3 retries (MAVSDK's count), 0.08 % after 6; each try waits 0.5 s for its ACK
# (docs/reliability.md: the bench met the first twice in 20 flights).
FLY_COMMAND_RETRIES = 6


def link_config(spec: MissionSpec, fv: FlyViews, vehicle_urls: list[str],
                tracker_url: str | None, tlog_path: Path | None,
                sysids: list[int | None] | None = None, lockstep: bool = False) -> LinkConfig:
    """The ground link. URLs given twice need sysids: ``sysid_start + i`` is assumed.
    ``lockstep``: the vehicles' clocks are the link's (``LinkConfig.shared_clock``)."""
    if len(vehicle_urls) != spec.n:
        raise ValueError(f"--connect: the mission has {spec.n} vehicles, got "
                         f"{len(vehicle_urls)} connection strings")
    if sysids is None:
        shared = {u for u in vehicle_urls if vehicle_urls.count(u) > 1}
        sysids = [spec.bridge.sysid_start + i if u in shared else None
                  for i, u in enumerate(vehicle_urls)]
    vehicles = tuple(
        VehicleEndpoint(url, sysid=sysids[i], name=spec.vehicles[i].name or f"vehicle {i}",
                        thrust_model=fv.thrust_models[i])
        for i, url in enumerate(vehicle_urls))
    tracker = None
    if spec.load is not None:
        tracker = LoadTrackerEndpoint(tracker_url or vehicle_urls[0])
    c = spec.connections
    return LinkConfig(
        vehicles=vehicles, load_tracker=tracker, own_sysid=c.own_sysid, own_compid=c.own_compid,
        telemetry_timeout_s=spec.monitor.telemetry_timeout_s,
        command_retries=FLY_COMMAND_RETRIES,
        telemetry_rates_hz={},  # asked by the lifecycle's PREFLIGHT (telemetry_rates)
        signing_key=read_signing_key(spec.bridge.signing_key_file), tlog_path=tlog_path,
        shared_clock=lockstep)

