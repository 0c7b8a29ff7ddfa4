"""Per-vehicle status as seen in the MAVLink traffic of a flight (``flight.tlog``).

HEARTBEAT -> mode, armed, link age; SYS_STATUS / BATTERY_STATUS -> battery;
ATTITUDE / ATTITUDE_QUATERNION -> tilt; SET_ATTITUDE_TARGET sent by the ground
station -> thrust %.
COMMAND_LONG / COMMAND_ACK and STATUSTEXT become event-log lines.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

from gcs.link.px4_modes import mode_name

from .tlog_follow import TlogRecord

_ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
_NOT_A_VEHICLE = (mavlink.MAV_TYPE_GCS, mavlink.MAV_TYPE_ONBOARD_CONTROLLER)
# Commands that are transport, not operations: MAV_CMD_USER_2 is the embedded
# bridge's lockstep step (docs/bridge.md, "Lockstep"), one per control cycle.
QUIET_COMMANDS = frozenset({mavlink.MAV_CMD_USER_2})
_SET_ATTITUDE_TARGET = mavlink.MAVLINK_MSG_ID_SET_ATTITUDE_TARGET
_COMMAND_LONG = mavlink.MAVLINK_MSG_ID_COMMAND_LONG
_COMMAND_ACK = mavlink.MAVLINK_MSG_ID_COMMAND_ACK
_ATTITUDE_QUATERNION = mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION
# Read from the bytes without the CRC: a quaternion this far from unit norm is a
# damaged frame, not an attitude.
_UNIT_NORM_TOLERANCE = 0.05
# What a vehicle sends that the table or the log shows (everything else only
# refreshes its link age).
_TELEMETRY = frozenset({
    mavlink.MAVLINK_MSG_ID_HEARTBEAT, mavlink.MAVLINK_MSG_ID_SYS_STATUS,
    mavlink.MAVLINK_MSG_ID_BATTERY_STATUS, mavlink.MAVLINK_MSG_ID_ATTITUDE,
    _COMMAND_ACK, mavlink.MAVLINK_MSG_ID_STATUSTEXT,
})


@dataclass
class VehicleStatus:
    """What the operator sees of one vehicle. NaN / None: not seen yet."""

    sysid: int
    mode: str = "?"
    armed: bool | None = None
    last_heartbeat: float = math.nan  # Unix s (tlog stamp)
    last_seen: float = math.nan  # Unix s of its newest frame of any kind
    battery_pct: float = math.nan
    battery_v: float = math.nan
    thrust_pct: float = math.nan
    tilt_deg: float = math.nan

    def link_age(self, now: float) -> float:
        """Seconds since anything came from the vehicle (heartbeats are only 1 Hz)."""
        return now - self.last_seen


def tilt_of_quaternion(w: float, x: float, y: float, z: float) -> float | None:
    """Angle (deg) between body z and NED z of the body->NED quaternion (w, x, y, z):
    acos(R_33), R_33 = 1 - 2 (x^2 + y^2) for a unit quaternion. None if not unit."""
    norm2 = w * w + x * x + y * y + z * z
    if not abs(norm2 - 1.0) <= 2.0 * _UNIT_NORM_TOLERANCE:
        return None
    r33 = 1.0 - 2.0 * (x * x + y * y) / norm2
    return math.degrees(math.acos(max(-1.0, min(1.0, r33))))


def _cmd_name(command: int) -> str:
    entry = mavlink.enums["MAV_CMD"].get(command)
    return entry.name.removeprefix("MAV_CMD_") if entry is not None else str(command)


def _result_name(result: int) -> str:
    entry = mavlink.enums["MAV_RESULT"].get(result)
    return entry.name.removeprefix("MAV_RESULT_") if entry is not None else str(result)


class VehicleTracker:
    """Folds tlog messages into ``VehicleStatus`` per system id.

    ``ground_sysid`` is the ground station's own id (the mission's
    ``connections.own_sysid``): its frames are what was sent, not telemetry.
    """

    def __init__(self, ground_sysid: int) -> None:
        self.ground_sysid = ground_sysid
        self.vehicles: dict[int, VehicleStatus] = {}

    def _vehicle(self, sysid: int) -> VehicleStatus:
        if sysid not in self.vehicles:
            self.vehicles[sysid] = VehicleStatus(sysid)
        return self.vehicles[sysid]

    def ordered(self) -> list[VehicleStatus]:
        return [self.vehicles[k] for k in sorted(self.vehicles)]

    def feed_record(self, rec: TlogRecord) -> str | None:
        """Take one tlog record, decoding only the frames that matter (the stream of
        setpoints and lockstep acknowledgements is read from the bytes)."""
        if rec.sysid == self.ground_sysid:
            if rec.msgid == _SET_ATTITUDE_TARGET:
                target, thrust = rec.fields("target_system", "thrust")
                self._vehicle(target).thrust_pct = 100.0 * float(thrust)
                return None
            if rec.msgid != _COMMAND_LONG or rec.fields("command")[0] in QUIET_COMMANDS:
                return None
            return self.feed(rec.unix_time, rec.msg)
        v = self.vehicles.get(rec.sysid)
        if v is not None:
            v.last_seen = rec.unix_time
            if rec.msgid == _ATTITUDE_QUATERNION:
                tilt = tilt_of_quaternion(*rec.fields("q1", "q2", "q3", "q4"))
                if tilt is not None:
                    v.tilt_deg = tilt
                return None
        if rec.msgid == _COMMAND_ACK and rec.fields("command")[0] in QUIET_COMMANDS:
            return None
        if rec.msgid not in _TELEMETRY:
            return None
        return self.feed(rec.unix_time, rec.msg)

    def feed(self, unix_time: float, msg: object) -> str | None:
        """Take one message; returns an event-log line when it is worth one."""
        if msg is None:
            return None
        kind = msg.get_type()
        src = msg.get_srcSystem()
        if src == self.ground_sysid:
            return self._sent(kind, msg)
        if src in self.vehicles:
            self.vehicles[src].last_seen = unix_time
        if kind == "HEARTBEAT":
            if msg.type in _NOT_A_VEHICLE or msg.autopilot == mavlink.MAV_AUTOPILOT_INVALID:
                return None
            v = self._vehicle(src)
            was_armed = v.armed
            v.last_heartbeat = v.last_seen = unix_time
            v.mode = mode_name(msg.custom_mode)
            v.armed = bool(msg.base_mode & _ARMED)
            if was_armed is not None and was_armed != v.armed:
                return f"vehicle {src}: {'ARMED' if v.armed else 'disarmed'} ({v.mode})"
        elif kind == "SYS_STATUS" and src in self.vehicles:
            v = self.vehicles[src]
            if msg.battery_remaining >= 0:
                v.battery_pct = float(msg.battery_remaining)
            if msg.voltage_battery != 0xFFFF:
                v.battery_v = msg.voltage_battery / 1000.0
        elif kind == "BATTERY_STATUS" and src in self.vehicles:
            if msg.battery_remaining >= 0:
                self.vehicles[src].battery_pct = float(msg.battery_remaining)
        elif kind == "ATTITUDE" and src in self.vehicles:
            c = math.cos(msg.roll) * math.cos(msg.pitch)
            self.vehicles[src].tilt_deg = math.degrees(math.acos(max(-1.0, min(1.0, c))))
        elif kind == "COMMAND_ACK" and msg.command not in QUIET_COMMANDS:
            return f"vehicle {src}: {_cmd_name(msg.command)} {_result_name(msg.result)}"
        elif kind == "STATUSTEXT":
            return f"vehicle {src}: {msg.text.rstrip(chr(0))}"
        return None

    def _sent(self, kind: str, msg: object) -> str | None:
        if kind == "SET_ATTITUDE_TARGET":
            self._vehicle(msg.target_system).thrust_pct = 100.0 * float(msg.thrust)
        elif kind == "COMMAND_LONG" and msg.command == mavlink.MAV_CMD_DO_SET_MODE:
            mode = mode_name(int(msg.param2) << 16 | int(msg.param3) << 24)
            return f"-> vehicle {msg.target_system}: DO_SET_MODE {mode}"
        elif kind == "COMMAND_LONG" and msg.command not in QUIET_COMMANDS:
            return (f"-> vehicle {msg.target_system}: {_cmd_name(msg.command)} "
                    f"({msg.param1:g}, {msg.param2:g})")
        return None
