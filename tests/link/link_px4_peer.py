"""A scripted PX4-like autopilot on a real UDP socket, for the link tests.

It is a fixture of the peer, not a mock of the link: it behaves as
../shared/reference/px4-sitl-1.16-behaviour.md records PX4 v1.16 SITL on its
offboard link (binds its port, sends to the GCS port at once, locks onto the first
peer heard, ACKs only to it, ignores target_system 0, ACKs DO_SET_MODE twice,
refuses arming in OFFBOARD without a fresh setpoint with a chunked STATUSTEXT).
"""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Self

from pymavlink.dialects.v20 import common as mavlink

if TYPE_CHECKING:
    from gcs.link import GroundLink

OFFBOARD = 6 << 16
LOITER = 4 << 16 | 3 << 24
ARM_DENIED = "Arming denied: Resolve system health failures first\t"


class _Null:
    def write(self, _b: bytes) -> None:
        return None


def pump_until(link: GroundLink, cond: Callable[[], bool], timeout_s: float = 2.0,
               each: Callable[[], object] | None = None) -> bool:
    """Poll the link (calling ``each`` first, e.g. a peer's step) until ``cond()`` holds or
    ``timeout_s`` passes; whether it held."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if each is not None:
            each()
        link.poll()
        if cond():
            return True
        link.wait_readable(0.01)
    return False


class _PeerThread:
    """A peer whose socket ``self.sock`` is served by ``self._run`` on a daemon thread."""

    sock: socket.socket

    def _init_thread(self) -> None:
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        raise NotImplementedError

    def start(self) -> Self:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.sock.close()


class Px4Peer(_PeerThread):
    """PX4-like vehicle: HEARTBEAT, ATTITUDE_QUATERNION, LOCAL_POSITION_NED, commands.

    bind_port: its own port; remote_port: the GCS port it sends to until it hears a peer.
    """

    def __init__(self, sysid: int, bind_port: int, remote_port: int | None,
                 telemetry_hz: float = 50.0, heartbeat_hz: float = 1.0,
                 position=(0.0, 0.0, 0.0), velocity=(0.0, 0.0, 0.0),
                 quat=(1.0, 0.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0),
                 of_loss_t: float = 1.0, signing_key: bytes | None = None) -> None:
        self.sysid = sysid
        self.mav = mavlink.MAVLink(_Null(), srcSystem=sysid, srcComponent=1)
        self.rx = mavlink.MAVLink(_Null(), srcSystem=sysid, srcComponent=1)
        self.rx.robust_parsing = True
        if signing_key is not None:
            for m, out in ((self.mav, True), (self.rx, False)):
                m.signing.secret_key = signing_key
                m.signing.sign_outgoing = out
                m.signing.link_id = 7
                m.signing.timestamp = int((time.time() - 1420070400) * 100000)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", bind_port))
        self.sock.setblocking(False)
        self.port = self.sock.getsockname()[1]
        self.remote = ("127.0.0.1", remote_port) if remote_port else None
        self.locked: tuple[str, int] | None = None
        self.telemetry_period = 1.0 / telemetry_hz
        self.heartbeat_period = 1.0 / heartbeat_hz
        self.position, self.velocity = list(position), list(velocity)
        self.quat, self.omega = list(quat), list(omega)
        self.of_loss_t = of_loss_t
        self.custom_mode = LOITER
        self.armed = False
        self.in_air = False
        self.silent = False
        self.drop_commands = 0  # ignore the next n commands (retry tests)
        self.in_progress_command: int | None = None
        self.last_setpoint: tuple[float, object] | None = None
        self.setpoints = 0
        self.commands: list[object] = []
        self.acks_sent = 0
        self.unsigned_rejected = 0
        self._init_thread()

    # -- plumbing -------------------------------------------------------------
    def send(self, msg) -> None:
        if self.silent:
            return
        target = self.locked or self.remote
        if target is None:
            return
        buf = msg.pack(self.mav)
        self.mav.seq = (self.mav.seq + 1) % 256
        try:
            self.sock.sendto(buf, target)
        except OSError:
            pass

    def _run(self) -> None:
        next_hb = next_tel = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            if now >= next_hb:
                self._heartbeat()
                next_hb += self.heartbeat_period
            if now >= next_tel:
                self._telemetry(now)
                next_tel += self.telemetry_period
            self._receive()
            time.sleep(0.001)

    def _receive(self) -> None:
        while True:
            try:
                data, addr = self.sock.recvfrom(65535)
            except (BlockingIOError, OSError):
                return
            if self.locked is None:
                self.locked = addr  # PX4 locks onto the first peer for good
            elif addr != self.locked:
                continue
            for m in self.rx.parse_buffer(data) or ():
                if m.get_type() == "BAD_DATA":
                    self.unsigned_rejected += 1
                    continue
                self._handle(m)
            self.rx.buf = bytearray()
            self.rx.buf_index = 0

    # -- behaviour ------------------------------------------------------------
    def _fresh_setpoint(self) -> bool:
        return (self.last_setpoint is not None
                and time.monotonic() - self.last_setpoint[0] < self.of_loss_t)

    def _heartbeat(self) -> None:
        base = 1 | (128 if self.armed else 0) | (0 if self.custom_mode == OFFBOARD else 28)
        status = 4 if self.armed else (3 if self.custom_mode != OFFBOARD
                                        or self._fresh_setpoint() else 0)
        self.send(mavlink.MAVLink_heartbeat_message(2, 12, base, self.custom_mode, status, 3))

    def _telemetry(self, now: float) -> None:
        ms = int(now * 1000) & 0xFFFFFFFF
        q, w = self.quat, self.omega
        self.send(mavlink.MAVLink_attitude_quaternion_message(ms, *q, *w, [0, 0, 0, 0]))
        self.send(mavlink.MAVLink_local_position_ned_message(ms, *self.position, *self.velocity))

    def _ack(self, m, result: int, progress: int = 0) -> None:
        self.acks_sent += 1
        self.send(mavlink.MAVLink_command_ack_message(
            m.command, result, progress, 0, m.get_srcSystem(), m.get_srcComponent()))

    def _text(self, severity: int, text: str, text_id: int) -> None:
        chunks = [text[i:i + 50] for i in range(0, len(text), 50)] or [""]
        for k, c in enumerate(chunks):
            self.send(mavlink.MAVLink_statustext_message(severity, c.encode(),
                                                         text_id if len(chunks) > 1 else 0, k))

    def _handle(self, m) -> None:
        kind = m.get_type()
        if kind == "SET_ATTITUDE_TARGET":
            if m.target_system == self.sysid:
                self.last_setpoint = (time.monotonic(), m)
                self.setpoints += 1
            return
        if kind != "COMMAND_LONG":
            return
        if m.target_system != self.sysid or m.target_component not in (0, 1):
            return  # PX4 1.16: silently ignored, even target_system 0
        self.commands.append(m)
        if self.drop_commands > 0:
            self.drop_commands -= 1
            return
        c = m.command
        if c == self.in_progress_command:
            self._ack(m, mavlink.MAV_RESULT_IN_PROGRESS, 50)
            self.in_progress_command = None
            threading.Timer(0.8, self._ack, (m, mavlink.MAV_RESULT_ACCEPTED)).start()
        elif c == mavlink.MAV_CMD_REQUEST_MESSAGE:
            if int(m.param1) == mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
                self.send(mavlink.MAVLink_autopilot_version_message(
                    0xE8FF, 0x011000FF, 0x011000FF, 0x06122CFF, 1, [0] * 8, [0] * 8, [0] * 8,
                    0, 0, 5283920058631409231, [0] * 18))
                self._ack(m, mavlink.MAV_RESULT_ACCEPTED)
            else:
                self._ack(m, mavlink.MAV_RESULT_DENIED)
        elif c == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL:
            known = int(m.param1) in (mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION,
                                      mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
                                      mavlink.MAVLINK_MSG_ID_ODOMETRY)
            if known and m.param2 > 0:
                self.telemetry_period = m.param2 * 1e-6
            self._ack(m, mavlink.MAV_RESULT_ACCEPTED if known else mavlink.MAV_RESULT_FAILED)
        elif c == mavlink.MAV_CMD_DO_SET_MODE:
            mode = int(m.param2) << 16 | int(m.param3) << 24
            if self.armed and mode == OFFBOARD and not self._fresh_setpoint():
                self._ack(m, mavlink.MAV_RESULT_TEMPORARILY_REJECTED)
                return
            self.custom_mode = mode
            self._ack(m, mavlink.MAV_RESULT_ACCEPTED)
            self._ack(m, mavlink.MAV_RESULT_ACCEPTED)  # PX4 1.16 ACKs DO_SET_MODE twice
        elif c == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
            self._arm_disarm(m)
        else:
            self._ack(m, mavlink.MAV_RESULT_UNSUPPORTED)

    def _arm_disarm(self, m) -> None:
        if m.param1 == 1.0:
            if self.custom_mode == OFFBOARD and not self._fresh_setpoint():
                self._ack(m, mavlink.MAV_RESULT_TEMPORARILY_REJECTED)
                self._text(mavlink.MAV_SEVERITY_CRITICAL, ARM_DENIED, 1)
                return
            self.armed = True
            self._ack(m, mavlink.MAV_RESULT_ACCEPTED)
            self._text(mavlink.MAV_SEVERITY_INFO, "Armed by external command\t", 0)
        elif m.param1 == 0.0:
            if self.in_air and m.param2 != 21196:
                self._ack(m, mavlink.MAV_RESULT_TEMPORARILY_REJECTED)
                self._text(mavlink.MAV_SEVERITY_CRITICAL, "Disarming denied: not landed\t", 0)
                return
            self.armed = False
            self._ack(m, mavlink.MAV_RESULT_ACCEPTED)
            self._text(mavlink.MAV_SEVERITY_INFO, "Disarmed by external command\t", 0)
        else:
            self._ack(m, mavlink.MAV_RESULT_DENIED)


class TrackerPeer(_PeerThread):
    """A motion-capture source: HEARTBEAT (MAV_AUTOPILOT_INVALID) and ODOMETRY (MOCAP)."""

    def __init__(self, remote_port: int, sysid: int = 100, hz: float = 100.0,
                 x=(0.0, 0.0, 2.0), v=(0.0, 0.0, 0.0),
                 estimator=mavlink.MAV_ESTIMATOR_TYPE_MOCAP) -> None:
        self.mav = mavlink.MAVLink(_Null(), srcSystem=sysid, srcComponent=1)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.remote = ("127.0.0.1", remote_port)
        self.period = 1.0 / hz
        self.x, self.v, self.estimator = list(x), list(v), estimator
        self.silent = False
        self._init_thread()

    def _send(self, msg) -> None:
        if not self.silent:
            self.sock.sendto(msg.pack(self.mav), self.remote)
            self.mav.seq = (self.mav.seq + 1) % 256

    def _run(self) -> None:
        k = 0
        nan = float("nan")
        while not self._stop.is_set():
            if k % 100 == 0:
                self._send(mavlink.MAVLink_heartbeat_message(18, 8, 0, 0, 4, 3))
            self._send(mavlink.MAVLink_odometry_message(
                int(time.monotonic() * 1e6), mavlink.MAV_FRAME_LOCAL_NED,
                mavlink.MAV_FRAME_LOCAL_NED, *self.x, [nan, 0, 0, 0], *self.v, nan, nan, nan,
                [nan] * 21, [nan] * 21, 0, self.estimator, 100))
            k += 1
            time.sleep(self.period)
