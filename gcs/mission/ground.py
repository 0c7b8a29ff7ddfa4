"""Ground-station sections of a mission (used by ``fly`` and ``bridge``; optional).

Defaults let a simulation-only mission leave them out entirely.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, Strict

from .types import NonNegativeReal, PositiveReal, RateHz, Seconds, Section, SysId

ConnectionString = Annotated[str, Strict(), Field(min_length=1, max_length=500)]


class ConnectionsSpec(Section):
    """Where the vehicles and the load tracker are (MAVLink connection strings).

    ``vehicles`` empty means: the embedded bridge's defaults (PX4 SITL ports).
    """

    vehicles: list[ConnectionString] = Field(default_factory=list, max_length=16)
    load_tracker: ConnectionString | None = None
    own_sysid: SysId = 255
    own_compid: Annotated[int, Strict(), Field(ge=0, le=255)] = 190


class EndSpec(Section):
    """What the vehicles do when the trajectory ends."""

    action: Literal["hold", "land"] = "hold"


class MonitorSpec(Section):
    """Runtime monitors of ``fly`` (and the aborts of ``sim``)."""

    telemetry_timeout_s: PositiveReal = 0.5
    max_load_error_m: PositiveReal = 5.0
    saturation_time_s: PositiveReal = 1.0  # thrust saturated longer than this: abort


class AbortSpec(Section):
    action: Literal["land", "hold", "disarm"] = "land"


class BridgeSpec(Section):
    """The embedded simulator bridge: motion capture and MAVLink identities."""

    mocap_rate_hz: RateHz = 100.0
    mocap_noise_m: NonNegativeReal = 0.0
    mocap_latency_s: NonNegativeReal = 0.0
    sysid_start: SysId = 1
    signing_key_file: str | None = None
    heartbeat_timeout_s: Seconds = 1.0
