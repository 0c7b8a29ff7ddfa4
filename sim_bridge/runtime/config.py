"""Configuration of a whole bridge (built from the mission by the command line)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..autopilot.config import AutopilotConfig

MOCAP_DEFAULT_SYSID = 100
LOCKSTEP_USER_COMMAND = 31011  # MAV_CMD_USER_2: see docs/bridge.md, "Lockstep"


@dataclass(frozen=True)
class MocapConfig:
    """The load tracker: its own MAVLink system, sending ODOMETRY to the GCS only."""

    sysid: int = MOCAP_DEFAULT_SYSID
    compid: int = 197  # MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY
    rate_hz: float = 100.0
    noise_std_m: float = 0.0
    noise_std_mps: float = 0.0
    latency_s: float = 0.0
    port: int = 14600  # bound by the tracker
    remote_port: int = 14540  # where the GCS listens (with vehicle 0's link by default)
    host: str = "127.0.0.1"
    heartbeat_hz: float = 1.0
    signing_key: bytes | None = None  # 32 bytes: the tracker signs what it sends

    def __post_init__(self) -> None:
        if self.signing_key is not None and len(self.signing_key) != 32:
            raise ValueError("mocap.signing_key: must be 32 bytes")
        if not 1 <= self.sysid <= 255:
            raise ValueError(f"mocap.sysid: must be 1..255, got {self.sysid}")
        if not self.rate_hz > 0:
            raise ValueError(f"mocap.rate_hz: must be > 0, got {self.rate_hz}")
        for name in ("noise_std_m", "noise_std_mps", "latency_s"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"mocap.{name}: must be finite and >= 0, got {value!r}")


@dataclass(frozen=True)
class LockstepConfig:
    """Lockstep: the period of one step and how long to wait for a silent client.

    ``free_run_rate`` is the pace (x real time) of simulated time while no client
    has enabled lockstep (discovery, commands).
    """

    step_s: float = 0.01
    client_timeout_s: float | None = 5.0  # after the first step; None: wait forever
    free_run_rate: float = 1.0

    def __post_init__(self) -> None:
        if not self.step_s > 0:
            raise ValueError("lockstep.step_s: must be > 0")
        if self.client_timeout_s is not None and not self.client_timeout_s > 0:
            raise ValueError("lockstep.client_timeout_s: must be > 0")
        if not self.free_run_rate > 0:
            raise ValueError("lockstep.free_run_rate: must be > 0")


@dataclass(frozen=True)
class BridgeConfig:
    autopilots: tuple[AutopilotConfig, ...]
    mocap: MocapConfig | None = field(default_factory=MocapConfig)
    lockstep: LockstepConfig = field(default_factory=LockstepConfig)
    seed: int = 0

    def __post_init__(self) -> None:
        aps = tuple(self.autopilots)
        if not aps:
            raise ValueError("bridge.autopilots: need at least one vehicle")
        object.__setattr__(self, "autopilots", aps)
        ids = [a.sysid for a in aps]
        if len(set(ids)) != len(ids):
            raise ValueError(f"bridge.autopilots: sysids must be unique, got {ids}")
        if self.mocap is not None and self.mocap.sysid in ids:
            raise ValueError(f"mocap.sysid: {self.mocap.sysid} is also a vehicle's sysid")
        ports = [a.bind_port for a in aps] + [a.gcs_port for a in aps if a.gcs_port is not None]
        if self.mocap is not None:
            ports.append(self.mocap.port)
            # PX4 fuses any mocap ODOMETRY it receives: the load's must never reach a vehicle
            if self.mocap.remote_port in ports[:-1]:
                raise ValueError(f"mocap.remote_port: {self.mocap.remote_port} is an autopilot "
                                 "port; the load tracker sends to the ground station only")
        if len(set(ports)) != len(ports):
            raise ValueError(f"bridge: bound UDP ports must be distinct, got {ports}")


def default_bridge_config(n: int, sysid_start: int = 1, base_instance: int = 0,
                          ground_start: bool = False, gcs_link: bool = False,
                          mocap: bool = True, **autopilot_kw) -> BridgeConfig:
    """PX4 SITL conventions for n vehicles: instance i has sysid start + i, ports +i."""
    from ..autopilot.config import PX4_GCS_PORT
    from ..autopilot.modes import Mode

    autopilot_kw.setdefault("initial_mode", Mode.AUTO_LOITER)
    aps = tuple(
        AutopilotConfig(sysid=sysid_start + i, instance=base_instance + i,
                        gcs_port=PX4_GCS_PORT + base_instance + i if gcs_link else None,
                        initial_armed=not ground_start, ground_start=ground_start,
                        **autopilot_kw)
        for i in range(n))
    return BridgeConfig(autopilots=aps, mocap=MocapConfig() if mocap else None)
