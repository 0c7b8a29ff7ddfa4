"""Command, parameter and housekeeping message handlers of the emulated PX4.

Acceptance rules and results as PX4 v1.16 SITL answered them (the capture): a
command is taken only when target_system is our sysid (0 is ignored) and
target_component is 0 or ours; others get no ACK. DO_SET_MODE is acknowledged
twice, PARAM_SET echoed twice, a read of an unknown parameter gets no reply.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from . import messages
from .mavlink_io import MAVLinkMessage, mavlink
from .modes import FLAG_CUSTOM_MODE_ENABLED, Mode, mode_from_request
from .params import HASH_CHECK_NAME, wire_to_value
from .statustext import SEVERITY_CRITICAL
from .telemetry import HEARTBEAT_ID, STREAMABLE

if TYPE_CHECKING:
    from .px4 import EmulatedPX4

M = mavlink
ACCEPTED = M.MAV_RESULT_ACCEPTED
TEMPORARILY_REJECTED = M.MAV_RESULT_TEMPORARILY_REJECTED
DENIED = M.MAV_RESULT_DENIED
UNSUPPORTED = M.MAV_RESULT_UNSUPPORTED
FAILED = M.MAV_RESULT_FAILED
FORCE_MAGIC = 21196
AUTOPILOT_VERSION_ID = M.MAVLINK_MSG_ID_AUTOPILOT_VERSION
MODE_NAMES = {Mode.OFFBOARD: "Offboard", Mode.MANUAL: "Manual", Mode.ACRO: "Acro",
              Mode.STABILIZED: "Stabilized", Mode.TERMINATION: "Termination"}


def _for_us(ap: EmulatedPX4, target_system: int, target_component: int) -> bool:
    return target_system == ap.sysid and target_component in (0, ap.compid)


def _ack(ap: EmulatedPX4, msg: MAVLinkMessage, command: int, result: int, link: int) -> None:
    ap.send(M.MAVLink_command_ack_message(command, result, 0, 0, msg.get_srcSystem(),
                                          msg.get_srcComponent()), link)


def on_command_long(ap: EmulatedPX4, msg: MAVLinkMessage, link: int, now: float) -> None:
    if not _for_us(ap, msg.target_system, msg.target_component):
        return
    params = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)
    _command(ap, msg, int(msg.command), params, link, now)


def on_command_int(ap: EmulatedPX4, msg: MAVLinkMessage, link: int, now: float) -> None:
    if not _for_us(ap, msg.target_system, msg.target_component):
        return
    params = (msg.param1, msg.param2, msg.param3, msg.param4, float(msg.x), float(msg.y), msg.z)
    _command(ap, msg, int(msg.command), params, link, now)


def _command(ap: EmulatedPX4, msg: MAVLinkMessage, command: int, p: tuple, link: int,
             now: float) -> None:
    handler = _COMMANDS.get(command)
    if handler is None:
        _ack(ap, msg, command, UNSUPPORTED, link)
        return
    handler(ap, msg, command, p, link, now)


def _int_param(value: float) -> int | None:
    try:
        return int(round(value))
    except (ValueError, OverflowError):
        return None


def _arm_disarm(ap, msg, command, p, link, now) -> None:
    want = _int_param(p[0])
    forced = _int_param(p[1]) == FORCE_MAGIC
    if want not in (0, 1):
        _ack(ap, msg, command, DENIED, link)
        return
    if want == 1:
        if ap.armed:
            _ack(ap, msg, command, ACCEPTED, link)
            return
        if not ap.checks_pass(now) or ap.mode in (Mode.MANUAL, Mode.ACRO, Mode.STABILIZED,
                                                   Mode.AUTO_LAND, Mode.AUTO_RTL,
                                                   Mode.AUTO_DESCEND, Mode.TERMINATION):
            _ack(ap, msg, command, TEMPORARILY_REJECTED, link)
            ap.statustext("Arming denied: Resolve system health failures first", SEVERITY_CRITICAL)
            return
        _ack(ap, msg, command, ACCEPTED, link)
        ap.arm(now)
        return
    if not ap.armed:
        _ack(ap, msg, command, ACCEPTED, link)
        return
    if not ap.land.landed and not forced:
        _ack(ap, msg, command, TEMPORARILY_REJECTED, link)
        ap.statustext("Disarming denied: not landed", SEVERITY_CRITICAL)
        return
    _ack(ap, msg, command, ACCEPTED, link)
    ap.disarm("Disarmed by external command", now)


def _set_mode_to(ap, msg, command, mode: Mode | None, link, now) -> int:
    if mode is None:
        return TEMPORARILY_REJECTED
    if ap.armed and not ap.can_run(mode, now):
        name = MODE_NAMES.get(mode, mode.name)
        ap.statustext(f"Switching to {name} is currently not possible", SEVERITY_CRITICAL)
        return TEMPORARILY_REJECTED
    ap.set_mode(mode, now, user=True)
    return ACCEPTED


def _do_set_mode(ap, msg, command, p, link, now) -> None:
    base = _int_param(p[0])
    if base is None or not base & FLAG_CUSTOM_MODE_ENABLED:
        result = DENIED
    else:
        result = _set_mode_to(ap, msg, command, mode_from_request(p[1], p[2]), link, now)
    # PX4 v1.16 acknowledged every DO_SET_MODE twice (two handlers answer it)
    _ack(ap, msg, command, result, link)
    _ack(ap, msg, command, result, link)


def _nav_mode(mode: Mode):
    def handler(ap, msg, command, p, link, now) -> None:
        _ack(ap, msg, command, _set_mode_to(ap, msg, command, mode, link, now), link)
    return handler


def _takeoff(ap, msg, command, p, link, now) -> None:
    if not ap.armed:
        _ack(ap, msg, command, TEMPORARILY_REJECTED, link)
        return
    _ack(ap, msg, command, _set_mode_to(ap, msg, command, Mode.AUTO_TAKEOFF, link, now), link)


def _message_name(value: float) -> tuple[int | None, str | None]:
    msg_id = _int_param(value)
    return msg_id, STREAMABLE.get(msg_id) if msg_id is not None else None


def _set_message_interval(ap, msg, command, p, link, now) -> None:
    msg_id, name = _message_name(p[0])
    interval = _int_param(p[1])
    if msg_id == HEARTBEAT_ID or name is None or interval is None or interval < -1:
        _ack(ap, msg, command, FAILED, link)
        return
    ap.schedules[link].set_interval(name, interval, int(round(now * 1e6)))
    _ack(ap, msg, command, ACCEPTED, link)


def _get_message_interval(ap, msg, command, p, link, now) -> None:
    msg_id, name = _message_name(p[0])
    if msg_id is None:
        _ack(ap, msg, command, DENIED, link)
        return
    interval = 0 if name is None else ap.schedules[link].interval_of(name)
    if msg_id == HEARTBEAT_ID:
        interval = 1_000_000
    ap.send(M.MAVLink_message_interval_message(msg_id & 0xFFFF, interval), link)
    _ack(ap, msg, command, ACCEPTED, link)


def _request_message(ap, msg, command, p, link, now) -> None:
    msg_id, name = _message_name(p[0])
    if msg_id == AUTOPILOT_VERSION_ID:
        reply = messages.autopilot_version(ap)
    elif name is not None:
        reply = messages.build(ap, name, now)
    else:
        reply = None
    if reply is None:
        _ack(ap, msg, command, DENIED, link)
        return
    ap.send(reply, link)  # PX4: the reply first, then the ACK
    _ack(ap, msg, command, ACCEPTED, link)


def _autopilot_capabilities(ap, msg, command, p, link, now) -> None:
    ap.send(messages.autopilot_version(ap), link)
    _ack(ap, msg, command, ACCEPTED, link)


_COMMANDS = {
    M.MAV_CMD_COMPONENT_ARM_DISARM: _arm_disarm,
    M.MAV_CMD_DO_SET_MODE: _do_set_mode,
    M.MAV_CMD_NAV_LAND: _nav_mode(Mode.AUTO_LAND),
    M.MAV_CMD_NAV_RETURN_TO_LAUNCH: _nav_mode(Mode.AUTO_RTL),
    M.MAV_CMD_NAV_LOITER_UNLIM: _nav_mode(Mode.AUTO_LOITER),
    M.MAV_CMD_NAV_TAKEOFF: _takeoff,
    M.MAV_CMD_SET_MESSAGE_INTERVAL: _set_message_interval,
    M.MAV_CMD_GET_MESSAGE_INTERVAL: _get_message_interval,
    M.MAV_CMD_REQUEST_MESSAGE: _request_message,
    M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: _autopilot_capabilities,
}


# ---------------------------------------------------------------- parameters
def _param_name(raw: object) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", "replace")
    return str(raw).split("\x00", 1)[0]


def on_param_request_read(ap, msg, link, now) -> None:
    if not _for_us(ap, msg.target_system, msg.target_component):
        return
    if msg.param_index >= 0:
        name = ap.params.name_at(msg.param_index)
    else:
        name = _param_name(msg.param_id)
        if name != HASH_CHECK_NAME and name not in ap.params:
            name = None
    if name is not None:  # PX4: no reply for an unknown parameter
        ap.send(ap.params.value_message(name), link)


def on_param_request_list(ap, msg, link, now) -> None:
    if not _for_us(ap, msg.target_system, msg.target_component):
        return
    for name in ap.params.names():
        ap.send(ap.params.value_message(name), link)
    ap.send(ap.params.value_message(HASH_CHECK_NAME), link)


def on_param_set(ap, msg, link, now) -> None:
    if not _for_us(ap, msg.target_system, msg.target_component):
        return
    name = _param_name(msg.param_id)
    if name not in ap.params:
        return
    ap.params.set(name, wire_to_value(msg.param_value, ap.params.ptype(name)))
    # PX4 v1.16 echoed every PARAM_SET twice; a refused value echoes the kept one
    ap.send(ap.params.value_message(name), link)
    ap.send(ap.params.value_message(name), link)


# ---------------------------------------------------------------- housekeeping
def on_timesync(ap, msg, link, now) -> None:
    if msg.tc1 == 0:  # a request: answer with our time
        ap.send(M.MAVLink_timesync_message(int(now * 1e9), msg.ts1), link)


def on_ping(ap, msg, link, now) -> None:
    if msg.target_system == 0:
        ap.send(M.MAVLink_ping_message(msg.time_usec, msg.seq, msg.get_srcSystem(),
                                       msg.get_srcComponent()), link)


def on_mission_request_list(ap, msg, link, now) -> None:
    if _for_us(ap, msg.target_system, msg.target_component):
        ap.send(M.MAVLink_mission_count_message(msg.get_srcSystem(), msg.get_srcComponent(), 0,
                                                getattr(msg, "mission_type", 0)), link)
