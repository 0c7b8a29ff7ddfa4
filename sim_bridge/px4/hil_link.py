"""The simulator end of PX4's HIL link: a TCP server on port 4560 + i that PX4 SITL
instance i connects to as a client (``simulator_mavlink``), MAVLink 2 both ways.

PX4 speaks first (SET_MESSAGE_INTERVAL for HIL_STATE_QUATERNION and one HEARTBEAT),
then waits for sensors; it connects once and never reconnects, and after the
simulator closes the socket it spins on EOF (behaviour section 5.4): so the link
is opened once per PX4 process, and a closed peer is final.
"""

from __future__ import annotations

import select
import socket
import struct
from typing import BinaryIO

from ..autopilot.mavlink_io import MAVLinkMessage, _NullFile, mavlink

SIM_SYSID, SIM_COMPID = 255, 0  # what RotorPy's backend uses; PX4 does not filter


class HilLink:
    def __init__(self, name: str, host: str, port: int) -> None:
        self.name = name
        self.port = port
        self.server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self.server.bind((host, port))
        except OSError as exc:
            self.server.close()
            raise OSError(f"{name}: cannot bind TCP {host}:{port}: {exc.strerror}") from exc
        self.server.listen(1)
        self.conn: socket.socket | None = None
        self.closed = False  # the peer went away (final: PX4 does not reconnect)
        self._mav = mavlink.MAVLink(_NullFile(), srcSystem=SIM_SYSID, srcComponent=SIM_COMPID)
        self._mav.robust_parsing = True
        self.received = 0
        # tlogs of the link (both directions), stamped with the simulator's time
        self.record_out: BinaryIO | None = None
        self.record_in: BinaryIO | None = None
        self.stamp_us = 0

    def accept(self, timeout_s: float) -> bool:
        """Wait up to ``timeout_s`` for PX4 to connect; True once connected."""
        if self.conn is not None:
            return True
        ready, _, _ = select.select([self.server], [], [], timeout_s)
        if not ready:
            return False
        self.conn, _ = self.server.accept()
        self.conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.conn.setblocking(False)
        return True

    def fileno(self) -> int:
        return self.conn.fileno() if self.conn is not None else self.server.fileno()

    def send(self, msgs: list[MAVLinkMessage]) -> None:
        if self.conn is None or self.closed:
            return
        buf = bytearray()
        for m in msgs:
            frame = m.pack(self._mav)
            self._mav.seq = (self._mav.seq + 1) & 0xFF
            buf += frame
            if self.record_out is not None:
                self.record_out.write(struct.pack(">Q", self.stamp_us) + frame)
        try:
            self.conn.setblocking(True)
            self.conn.sendall(buf)
        except OSError:
            self.closed = True
        finally:
            if not self.closed:
                self.conn.setblocking(False)

    def receive(self) -> list[MAVLinkMessage]:
        """Everything PX4 sent so far (never blocks); sets ``closed`` on EOF."""
        if self.conn is None or self.closed:
            return []
        out: list[MAVLinkMessage] = []
        while True:
            try:
                data = self.conn.recv(65536)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.closed = True
                break
            if not data:
                self.closed = True
                break
            msgs = self._mav.parse_buffer(data)
            if msgs:
                good = [m for m in msgs if not isinstance(m, mavlink.MAVLink_bad_data)]
                out.extend(good)
                if self.record_in is not None:
                    for m in good:
                        self.record_in.write(struct.pack(">Q", self.stamp_us) + m.get_msgbuf())
        self.received += len(out)
        return out

    def record(self, to_px4: BinaryIO, from_px4: BinaryIO) -> None:
        """Write every frame each way into these tlogs (8-byte big-endian stamp, frame)."""
        self.record_out, self.record_in = to_px4, from_px4

    def close(self) -> None:
        for s in (self.conn, self.server):
            if s is not None:
                s.close()
        for f in (self.record_out, self.record_in):
            if f is not None:
                f.close()
