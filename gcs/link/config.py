"""Parameters of the ground link, built by the mission layer (one dataclass per concern).

Defaults follow PX4/MAVSDK practice (px4-mavlink.md section 6): GCS ids 255/190,
1 Hz heartbeat, commands with a 0.5 s timeout and 3 retries, heartbeat timeout 3 s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from .connection import parse_url
from .mav import mavlink
from .thrust_model import ThrustModel

PX4_AUTOPILOT_COMPID = 1
DEFAULT_TRACKER_SYSID = 100
PX4_SITL_GCS_PORT = 14540  # + instance: where PX4 SITL's offboard link sends
# the bridge's tracker sends to the GCS port of vehicle 0 by default (docs/bridge.md)
DEFAULT_TRACKER_URL = f"udpin://127.0.0.1:{PX4_SITL_GCS_PORT}"


def sitl_vehicle_url(instance: int) -> str:
    """Loopback listening URL of PX4 SITL instance i's offboard link (14540 + i)."""
    if not isinstance(instance, int) or instance < 0:
        raise ValueError(f"instance: must be an integer >= 0, got {instance!r}")
    return f"udpin://127.0.0.1:{PX4_SITL_GCS_PORT + instance}"


def _check_id(name: str, value: int, lo: int = 1) -> None:
    if not isinstance(value, int) or not lo <= value <= 255:
        raise ValueError(f"{name}: must be an integer in [{lo}, 255], got {value!r}")


def _check_pos(name: str, value: float, allow_zero: bool = False) -> None:
    ok = isinstance(value, int | float) and math.isfinite(value)
    ok = ok and (value >= 0.0 if allow_zero else value > 0.0)
    if not ok:
        raise ValueError(f"{name}: must be finite and {'>=' if allow_zero else '>'} 0, "
                         f"got {value!r}")


@dataclass(frozen=True)
class VehicleEndpoint:
    """One vehicle: where to reach it and what the link must know about it.

    url: connection string (``udpin://127.0.0.1:14540``, ``udpout://host:port``,
    ``tcp://host:port``, ``/dev/ttyUSB0:921600``). sysid: expected MAVLink system
    id, or None to take the first autopilot heard on ``url`` (then the url must not
    be shared). compid: the autopilot component (PX4: 1).
    thrust_model: newtons -> normalized thrust (needed by ``send_rates_thrust_n``).
    local_origin_ned: m, where this vehicle's LOCAL_NED origin lies in the load
    tracker's frame (PX4 SITL instances each start their own origin).
    """

    url: str
    sysid: int | None = None
    compid: int = PX4_AUTOPILOT_COMPID
    name: str | None = None
    thrust_model: ThrustModel | None = None
    local_origin_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def validate(self, where: str) -> None:
        parse_url(self.url, where=f"{where}.url")
        if self.sysid is not None:
            _check_id(f"{where}.sysid", self.sysid)
        _check_id(f"{where}.compid", self.compid)
        if len(self.local_origin_ned) != 3 or not all(
                math.isfinite(float(v)) for v in self.local_origin_ned):
            raise ValueError(f"{where}.local_origin_ned: expected 3 finite numbers, "
                             f"got {self.local_origin_ned!r}")


@dataclass(frozen=True)
class LoadTrackerEndpoint:
    """The motion-capture source of the load's pose (ODOMETRY from its own sysid).

    require_mocap: accept only ODOMETRY whose estimator_type is MOCAP.
    """

    url: str
    sysid: int = DEFAULT_TRACKER_SYSID
    compid: int | None = None
    require_mocap: bool = True

    def validate(self, where: str) -> None:
        parse_url(self.url, where=f"{where}.url")
        _check_id(f"{where}.sysid", self.sysid)
        if self.compid is not None:
            _check_id(f"{where}.compid", self.compid)


def _default_rates() -> dict[str, float]:
    # the controller's inputs, at or above a 100 Hz outer loop (PX4 defaults: 47 / 28 Hz)
    return {"ATTITUDE_QUATERNION": 100.0, "LOCAL_POSITION_NED": 100.0}


@dataclass(frozen=True)
class LinkConfig:
    """Everything ``GroundLink`` needs; validated on construction (ValueError names the field).

    telemetry_rates_hz: message name -> Hz requested with SET_MESSAGE_INTERVAL after
    discovery (0 restores PX4's default, -1 stops the stream).
    ack_dedupe_s: PX4 1.16 acknowledges DO_SET_MODE twice, up to ~11 ms apart; the
    same command is not resent to a vehicle until this long after its ACK.
    statustext_grace_s: after a refusal, how long to keep collecting PX4's reason text.
    timesync_hz: TIMESYNC requests per second to each vehicle (``gcs.link.timesync``:
    round trip, clock offset, sample ages); 0: none. shared_clock: the vehicles' clocks
    are the link's (a lockstep bridge): TIMESYNC then measures the uplink delay itself.
    signing_key: 32-byte MAVLink 2 key; when set, every frame out is signed and
    unsigned input is dropped except HEARTBEAT/RADIO_STATUS/ADSB/COLLISION.
    """

    vehicles: tuple[VehicleEndpoint, ...]
    load_tracker: LoadTrackerEndpoint | None = None
    own_sysid: int = 255
    own_compid: int = mavlink.MAV_COMP_ID_MISSIONPLANNER
    heartbeat_hz: float = 1.0
    command_timeout_s: float = 0.5
    command_retries: int = 3
    command_in_progress_timeout_s: float = 3.0
    ack_dedupe_s: float = 0.1
    statustext_grace_s: float = 0.25
    statustext_chunk_timeout_s: float = 0.5
    telemetry_timeout_s: float = 0.5
    heartbeat_timeout_s: float = 3.0
    telemetry_rates_hz: Mapping[str, float] = field(default_factory=_default_rates)
    request_autopilot_version: bool = True
    signing_key: bytes | None = None
    tlog_path: str | Path | None = None
    max_datagrams_per_poll: int = 10_000
    tcp_connect_timeout_s: float = 2.0
    statustext_history: int = 200
    timesync_hz: float = 5.0
    shared_clock: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "vehicles", tuple(self.vehicles))
        if not self.vehicles:
            raise ValueError("vehicles: at least one vehicle is needed")
        for i, v in enumerate(self.vehicles):
            if not isinstance(v, VehicleEndpoint):
                raise ValueError(f"vehicles[{i}]: expected VehicleEndpoint, got {type(v).__name__}")
            v.validate(f"vehicles[{i}]")
        if self.load_tracker is not None:
            self.load_tracker.validate("load_tracker")
        self._check_sharing()
        _check_id("own_sysid", self.own_sysid)
        _check_id("own_compid", self.own_compid, lo=0)
        for name in ("heartbeat_hz", "command_timeout_s", "command_in_progress_timeout_s",
                     "telemetry_timeout_s", "heartbeat_timeout_s",
                     "statustext_chunk_timeout_s", "tcp_connect_timeout_s"):
            _check_pos(name, getattr(self, name))
        for name in ("ack_dedupe_s", "statustext_grace_s", "timesync_hz"):
            _check_pos(name, getattr(self, name), allow_zero=True)
        if not isinstance(self.command_retries, int) or self.command_retries < 0:
            raise ValueError(f"command_retries: must be an integer >= 0, "
                             f"got {self.command_retries!r}")
        for name in ("max_datagrams_per_poll", "statustext_history"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"{name}: must be an integer >= 1, got {value!r}")
        for name, hz in self.telemetry_rates_hz.items():
            if f"MAVLINK_MSG_ID_{name}" not in vars(mavlink):
                raise ValueError(f"telemetry_rates_hz: unknown message {name!r}")
            ok = isinstance(hz, int | float) and math.isfinite(hz)
            if not (ok and (hz > 0 or hz in (0, -1))):
                raise ValueError(f"telemetry_rates_hz.{name}: must be > 0, 0 or -1, got {hz!r}")
        if self.signing_key is not None and (
                not isinstance(self.signing_key, bytes) or len(self.signing_key) != 32):
            raise ValueError("signing_key: must be 32 bytes")

    def _check_sharing(self) -> None:
        by_url: dict[str, list[int]] = {}
        for i, v in enumerate(self.vehicles):
            by_url.setdefault(parse_url(v.url).key, []).append(i)
        for idx in by_url.values():
            if len(idx) > 1:
                for i in idx:
                    if self.vehicles[i].sysid is None:
                        raise ValueError(f"vehicles[{i}].sysid: required when several vehicles "
                                         f"share {self.vehicles[i].url}")
            sysids = [self.vehicles[i].sysid for i in idx]
            if len(set(sysids)) != len(sysids):
                raise ValueError(f"vehicles[{idx[-1]}].sysid: two vehicles on "
                                 f"{self.vehicles[idx[0]].url} have sysid {sysids[-1]}")
        if self.load_tracker is not None:
            key = parse_url(self.load_tracker.url).key
            for i in by_url.get(key, []):
                if self.vehicles[i].sysid == self.load_tracker.sysid:
                    raise ValueError(f"load_tracker.sysid: {self.load_tracker.sysid} is also "
                                     f"vehicles[{i}].sysid on the same port")

    def vehicle_name(self, i: int) -> str:
        v = self.vehicles[i]
        return v.name if v.name else f"vehicle {i}"
