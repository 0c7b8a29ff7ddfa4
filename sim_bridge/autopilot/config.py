"""Configuration of one emulated PX4 autopilot (built by the mission layer)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .estimate import EstimateErrorParams
from .modes import Mode
from .position_control import PositionControlParams

PX4_OFFBOARD_PORT = 14580  # + instance: PX4 binds this
PX4_OFFBOARD_REMOTE = 14540  # + instance: PX4 sends here (MAVSDK / the GCS listen)
PX4_GCS_PORT = 18570  # + instance
PX4_GCS_REMOTE = 14550


@dataclass(frozen=True)
class BatteryParams:
    """A simple LiPo: open-circuit voltage linear in charge, current from thrust."""

    cell_count: int = 4
    capacity_ah: float = 5.0
    cell_full_v: float = 4.2
    cell_empty_v: float = 3.5
    idle_current_a: float = 0.5
    current_per_newton_a: float = 0.6
    initial_charge: float = 1.0  # 0..1

    def __post_init__(self) -> None:
        if self.cell_count < 1:
            raise ValueError("battery.cell_count: must be >= 1")
        if not self.capacity_ah > 0:
            raise ValueError("battery.capacity_ah: must be > 0")
        if not self.cell_full_v > self.cell_empty_v > 0:
            raise ValueError("battery.cell_full_v: must exceed cell_empty_v > 0")
        if self.idle_current_a < 0 or self.current_per_newton_a < 0:
            raise ValueError("battery.idle_current_a: currents must be >= 0")
        if not 0.0 <= self.initial_charge <= 1.0:
            raise ValueError("battery.initial_charge: must be in [0, 1]")


@dataclass(frozen=True)
class AutopilotConfig:
    """One emulated vehicle: ids, ports, parameters and how it starts.

    ``params`` overrides PX4 defaults by name (``MAV_SYS_ID`` is set from
    ``sysid``). ``signing_key`` (32 bytes) turns on MAVLink 2 signing.
    ``ready_delay_s``: boot time until the pre-arm checks pass (system_status
    UNINIT -> STANDBY); PX4 SITL took about 4.2 s.
    """

    sysid: int
    instance: int = 0
    compid: int = 1
    host: str = "127.0.0.1"
    offboard_port: int | None = None  # default 14580 + instance
    offboard_remote_port: int | None = None  # default 14540 + instance
    gcs_port: int | None = None  # the second (GCS) link; None: off
    gcs_remote_port: int = PX4_GCS_REMOTE
    params: Mapping[str, float] = field(default_factory=dict)
    signing_key: bytes | None = None
    initial_mode: Mode = Mode.AUTO_LOITER
    initial_armed: bool = True
    ground_start: bool = False
    ready_delay_s: float = 0.0
    control_rate_hz: float = 100.0  # commander, land detector, position control
    land_detect_time_s: float = 5.0
    failsafe_sink_speed: float = 0.8  # m/s: POSCTL without sticks, as PX4 SITL sank
    takeoff_altitude: float = 2.5  # m above home (MIS_TAKEOFF_ALT)
    home_lat_deg: float = 47.397742
    home_lon_deg: float = 8.545594
    home_alt_m: float = 488.0
    position_control: PositionControlParams = field(default_factory=PositionControlParams)
    battery: BatteryParams = field(default_factory=BatteryParams)
    stream_rates: Mapping[str, float] | None = None  # overrides of the onboard defaults
    # the gyro: white noise per 4 ms sample (rad/s, per axis), low-passed at the cutoff
    # (IMU_GYRO_CUTOFF); the rate loop and the reported body rates see it
    gyro_noise_std_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gyro_cutoff_hz: float = 40.0
    # the state estimate's errors (the truth when zero): sim_bridge.autopilot.estimate
    estimate_error: EstimateErrorParams = field(default_factory=EstimateErrorParams)

    def __post_init__(self) -> None:
        if not 1 <= self.sysid <= 250:
            raise ValueError(f"autopilot.sysid: must be 1..250, got {self.sysid}")
        if not 0 <= self.compid <= 255:
            raise ValueError(f"autopilot.compid: must be 0..255, got {self.compid}")
        if self.instance < 0:
            raise ValueError(f"autopilot.instance: must be >= 0, got {self.instance}")
        if self.signing_key is not None and len(self.signing_key) != 32:
            raise ValueError("autopilot.signing_key: must be 32 bytes")
        if self.initial_armed and self.ground_start:
            raise ValueError("autopilot.initial_armed: a ground-start vehicle starts disarmed")
        for name in ("ready_delay_s", "land_detect_time_s", "failsafe_sink_speed",
                     "takeoff_altitude"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"autopilot.{name}: must be finite and >= 0, got {value!r}")
        if not self.control_rate_hz > 0:
            raise ValueError("autopilot.control_rate_hz: must be > 0")

    @property
    def bind_port(self) -> int:
        return PX4_OFFBOARD_PORT + self.instance if self.offboard_port is None else \
            self.offboard_port

    @property
    def remote_port(self) -> int:
        return PX4_OFFBOARD_REMOTE + self.instance if self.offboard_remote_port is None else \
            self.offboard_remote_port
