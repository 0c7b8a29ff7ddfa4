"""The lifecycle's vocabulary: phases, exit codes, the plan it follows, its result."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from gcs.link.mav import mavlink

from .abort import AbortSettings
from .takeoff import TakeoffParams

BAD_STATES = (mavlink.MAV_STATE_CRITICAL, mavlink.MAV_STATE_EMERGENCY,
              mavlink.MAV_STATE_FLIGHT_TERMINATION)


class Phase(StrEnum):
    CONNECT = "CONNECT"
    PREFLIGHT = "PREFLIGHT"
    STREAM = "STREAM"
    OFFBOARD = "OFFBOARD"
    ARM = "ARM"
    TAKEOFF = "TAKEOFF"
    FLY = "FLY"
    END = "END"
    DISARM = "DISARM"
    ABORT = "ABORT"
    DONE = "DONE"


STREAMING = (Phase.STREAM, Phase.OFFBOARD, Phase.ARM, Phase.TAKEOFF, Phase.FLY, Phase.END)
MONITORED = STREAMING + (Phase.DISARM,)


@dataclass(frozen=True)
class FlyPlan:
    """What the lifecycle needs from the mission (times in s).

    feasibility_problem: the preflight's first violation (None: feasible).
    stream_s: setpoints streamed before OFFBOARD. preflight_timeout_s: to get fresh
    telemetry and health. ground_settle_s, ground_still_mps: a vehicle on the ground is
    anchored once its position estimate has moved slower than this for that long.
    min_battery: fraction (0..1) below which preflight fails.
    telemetry_rates_hz: message -> Hz asked of every vehicle (SET_MESSAGE_INTERVAL).
    land_timeout_s: END land -> everyone disarmed. disarm_after_s: landed this long
    and still armed -> DISARM sent. max_wall_s: wall-time guard of the whole run.
    """

    mission: str
    n: int
    has_load: bool
    duration_s: float  # the reference's (a ground-to-ground mission's whole timeline)
    control_period_s: float
    end_action: str = "hold"
    abort: AbortSettings = field(default_factory=AbortSettings)
    feasibility_problem: str | None = None
    connect_timeout_s: float = 10.0
    preflight_timeout_s: float = 5.0
    ground_settle_s: float = 1.0
    ground_still_mps: float = 0.2
    stream_s: float = 0.5
    min_battery: float = 0.2
    land_timeout_s: float = 60.0
    disarm_after_s: float = 3.0
    takeoff: TakeoffParams = field(default_factory=TakeoffParams)
    telemetry_rates_hz: dict[str, float] = field(default_factory=dict)
    max_wall_s: float | None = None
    ground_to_ground: bool = False  # the vehicles take off, pick up, set down and land
    # ground to ground: where each vehicle stands at the start (NED), to anchor its
    # position estimate's origin there in preflight; None: not anchored
    anchor_stands: tuple[tuple[float, float, float], ...] | None = None


@dataclass
class FlyResult:
    exit_code: int
    completed: bool
    abort_reason: str | None
    phase: Phase  # the last phase before DONE
    tau: float  # s of mission time flown (take-off included)
    takeoff_s: float
    cycles: int = 0
    setpoints_sent: int = 0
    telemetry_gaps: int = 0
    link_problems: list[str] = field(default_factory=list)
