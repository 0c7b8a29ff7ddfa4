"""One vehicle on the wire: identity, heartbeat state (mode, armed), telemetry, texts,
and its command queue."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from gcs.clock import Clock

from .channel import Channel
from .commands import CommandQueue, CommandTiming
from .config import VehicleEndpoint
from .mav import MAVLinkMessage, mavlink
from .px4_modes import mode_name
from .setpoints import RatesThrust
from .statustext import StatusText, StatusTextAssembler
from .telemetry import VehicleTelemetry
from .timesync import TimeSync


@dataclass(frozen=True)
class AutopilotInfo:
    """AUTOPILOT_VERSION, decoded. flight_sw: 'major.minor.patch' (PX4 packs 0xMMmmpp_T)."""

    capabilities: int
    flight_sw_version: int
    middleware_sw_version: int
    os_sw_version: int
    board_version: int
    vendor_id: int
    product_id: int
    uid: int

    @property
    def flight_sw(self) -> str:
        v = self.flight_sw_version
        return f"{(v >> 24) & 0xFF}.{(v >> 16) & 0xFF}.{(v >> 8) & 0xFF}"

    def has(self, capability: int) -> bool:
        return bool(self.capabilities & capability)


@dataclass(frozen=True)
class HeartbeatState:
    t: float
    mav_type: int
    autopilot: int
    base_mode: int
    custom_mode: int
    system_status: int

    @property
    def armed(self) -> bool:
        return bool(self.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)

    @property
    def mode(self) -> str:
        return mode_name(self.custom_mode)


class VehicleLink:
    """State of vehicle ``index``; fed by ``GroundLink.poll`` with its own frames only."""

    def __init__(self, index: int, name: str, endpoint: VehicleEndpoint, channel: Channel,
                 own_sysid: int, own_compid: int, timing: CommandTiming,
                 chunk_timeout_s: float, wall: Clock, text_history: int,
                 shared_clock: bool = False) -> None:
        self.index = index
        self.name = name
        self.endpoint = endpoint
        # where its local NED origin lies in the mission's frame (re-anchored on the ground
        # for a ground-to-ground mission: a GPS-fed EKF sets it at its first fix)
        self.origin_ned = np.asarray(endpoint.local_origin_ned, dtype=float).copy()
        self.channel = channel
        self.sysid: int | None = endpoint.sysid
        self.compid = endpoint.compid
        self.bound = False  # True once a heartbeat fixed the sysid
        self.first_seen: float | None = None
        self.heartbeat: HeartbeatState | None = None
        self.autopilot: AutopilotInfo | None = None
        self.telemetry = VehicleTelemetry()
        self.timesync = TimeSync(shared_clock=shared_clock)
        # bounded for a long flight; the tlog keeps every text
        self.texts: deque[StatusText] = deque(maxlen=text_history)
        self._assembler = StatusTextAssembler(chunk_timeout_s)
        self.commands = CommandQueue(name, own_sysid, own_compid, timing, self._send, wall)
        self.message_intervals: dict[int, float] = {}
        self.last_setpoint: tuple[float, RatesThrust] | None = None
        self.setpoints_sent = 0

    def anchor_origin(self, stands_at: np.ndarray) -> np.ndarray | None:
        """Move the local origin so that the latest position estimate reads ``stands_at``
        (NED, mission frame); the shift made (m), or None without an estimate."""
        pos = self.telemetry.position
        if pos is None:
            return None
        shift = np.asarray(stands_at, dtype=float) - (pos.x + self.origin_ned)
        self.origin_ned = self.origin_ned + shift
        return shift

    def _send(self, msg: MAVLinkMessage) -> bool:
        return self.channel.send_to(msg, self.sysid) if self.sysid is not None else False

    def send(self, msg: MAVLinkMessage) -> bool:
        return self._send(msg)

    # -- identity -------------------------------------------------------------
    def claims(self, msg: MAVLinkMessage) -> bool:
        """Is this frame from our autopilot (sysid, compid)?"""
        return (self.sysid is not None and msg.get_srcSystem() == self.sysid
                and msg.get_srcComponent() == self.compid)

    def can_bind(self, msg: MAVLinkMessage, taken: set[int]) -> bool:
        """An autopilot HEARTBEAT that identifies this still-unbound vehicle."""
        if self.bound or msg.get_type() != "HEARTBEAT":
            return False
        if msg.autopilot == mavlink.MAV_AUTOPILOT_INVALID or msg.type == mavlink.MAV_TYPE_GCS:
            return False
        if msg.get_srcComponent() != self.compid:
            return False
        if self.sysid is not None:
            return msg.get_srcSystem() == self.sysid
        return msg.get_srcSystem() not in taken

    def bind(self, sysid: int, t: float) -> None:
        self.sysid = sysid
        self.bound = True
        self.first_seen = t

    # -- frames ---------------------------------------------------------------
    def handle(self, msg: MAVLinkMessage, t: float) -> None:
        kind = msg.get_type()
        if self.telemetry.update(msg, t):
            return
        if kind == "HEARTBEAT":
            self.heartbeat = HeartbeatState(t, msg.type, msg.autopilot, msg.base_mode,
                                            msg.custom_mode, msg.system_status)
        elif kind == "TIMESYNC":
            self.timesync.on_message(msg, t)
        elif kind == "COMMAND_ACK":
            self.commands.on_ack(msg, t)
        elif kind == "STATUSTEXT":
            st = self._assembler.feed(t, msg.severity, msg.text, msg.id, msg.chunk_seq)
            if st is not None:
                self._add_text(st)
        elif kind == "AUTOPILOT_VERSION":
            self.autopilot = AutopilotInfo(
                msg.capabilities, msg.flight_sw_version, msg.middleware_sw_version,
                msg.os_sw_version, msg.board_version, msg.vendor_id, msg.product_id, msg.uid)
        elif kind == "MESSAGE_INTERVAL":
            self.message_intervals[msg.message_id] = float(msg.interval_us)
        elif kind == "PING" and msg.target_system == 0 and msg.target_component == 0:
            # a ping request: answer it, as MAVSDK does, so PX4 can measure latency
            self.send(mavlink.MAVLink_ping_message(msg.time_usec, msg.seq,
                                                   msg.get_srcSystem(), msg.get_srcComponent()))

    def _add_text(self, st: StatusText) -> None:
        self.texts.append(st)
        self.commands.on_text(st)

    def tick(self, now: float) -> None:
        for st in self._assembler.expire(now):
            self._add_text(st)
        self.commands.tick(now)

    # -- derived state --------------------------------------------------------
    @property
    def found(self) -> bool:
        return self.bound

    @property
    def armed(self) -> bool | None:
        return self.heartbeat.armed if self.heartbeat is not None else None

    @property
    def mode(self) -> str | None:
        return self.heartbeat.mode if self.heartbeat is not None else None

    def heartbeat_age(self, now: float) -> float:
        return now - self.heartbeat.t if self.heartbeat is not None else math.inf

    def texts_since(self, t: float) -> list[StatusText]:
        return [s for s in self.texts if s.t >= t]
