"""A minimal pymavlink ground station on real UDP sockets, for the bridge tests.

It listens where PX4 SITL sends (one socket per vehicle), sends to the bridge's
bound ports, and implements the lockstep client side from docs/bridge.md.
"""

from __future__ import annotations

import os
import select
import socket
import time

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

M = mavlink
LOCKSTEP_CMD = 31011


class _Null:
    def write(self, _data: bytes) -> None:
        return None


class Gcs:
    def __init__(self, listen_ports: list[int], bridge_ports: list[int], sysid: int = 255,
                 compid: int = 190, key: bytes | None = None) -> None:
        self.socks = []
        self.tx = []
        self.rx = []
        self.bridge = [("127.0.0.1", p) for p in bridge_ports]
        # datagrams from any other sender are dropped: a bridge left running elsewhere on
        # the machine, sending to one of these ports, must not feed this client
        self.peers = [{peer} for peer in self.bridge]
        for port in listen_ports:
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.bind(("127.0.0.1", port))
            s.setblocking(False)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
            self.socks.append(s)
            tx = M.MAVLink(_Null(), srcSystem=sysid, srcComponent=compid)
            rx = M.MAVLink(_Null())
            rx.robust_parsing = True
            if key is not None:
                for mav in (tx, rx):
                    mav.signing.secret_key = key
                    mav.signing.link_id = 1
                    mav.signing.timestamp = int((time.time() - 1420070400) * 1e5)
                    mav.signing.allow_unsigned_callback = lambda _m, msg_id: msg_id == 0
                tx.signing.sign_outgoing = True
            self.tx.append(tx)
            self.rx.append(rx)
        self.raw: list[tuple[int, bytes]] = []
        self.keep_raw = False
        self.only: set[int] | None = None  # decode only these message ids (fast clients)
        self.time_ms = 0

    def close(self) -> None:
        for s in self.socks:
            s.close()

    def accept_from(self, i: int, addr: tuple[str, int]) -> None:
        """Also take what ``addr`` sends to socket ``i`` (the load tracker's own port)."""
        self.peers[i].add(addr)

    def send(self, i: int, msg, tx=None) -> None:
        self.socks[i].sendto(msg.pack(tx or self.tx[i]), self.bridge[i])

    def send_raw(self, i: int, data: bytes) -> None:
        self.socks[i].sendto(data, self.bridge[i])

    def poll(self, timeout: float = 0.0) -> list[tuple[int, object]]:
        out = []
        ready, _, _ = select.select(self.socks, [], [], timeout)
        for s in ready:
            i = self.socks.index(s)
            while True:
                try:
                    data, addr = s.recvfrom(65535)
                except BlockingIOError:
                    break
                if addr not in self.peers[i]:
                    continue
                if self.keep_raw:
                    self.raw.append((i, data))
                msgs = (self._decode_only(i, data) if self.only is not None
                        else self.rx[i].parse_buffer(data) or [])
                out.extend((i, m) for m in msgs if m.get_type() != "BAD_DATA")
        return out

    def _decode_only(self, i: int, data: bytes) -> list:
        """Walk the MAVLink 2 frames of a datagram, decoding only the wanted ids."""
        out, k = [], 0
        while k + 12 <= len(data) and data[k] == 0xFD:
            n = 12 + data[k + 1] + (13 if data[k + 2] & 1 else 0)
            msgid = data[k + 7] | data[k + 8] << 8 | data[k + 9] << 16
            if msgid in self.only:
                try:
                    out.append(self.rx[i].decode(bytearray(data[k:k + n])))
                except Exception:
                    pass
            k += n
        return out

    def collect(self, seconds: float) -> list[tuple[int, object]]:
        end = time.monotonic() + seconds
        out = []
        while time.monotonic() < end:
            out.extend(self.poll(min(0.02, max(0.0, end - time.monotonic()))))
        return out

    def wait_for(self, pred, timeout: float = 5.0, sink: list | None = None):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for i, m in self.poll(0.02):
                if sink is not None:
                    sink.append((i, m))
                if pred(i, m):
                    return i, m
        raise TimeoutError("no matching message")

    # -------------------------------------------------------------- commands
    def command(self, i: int, sysid: int, command: int, *params: float, compid: int = 1) -> None:
        p = list(params) + [0.0] * (7 - len(params))
        self.send(i, M.MAVLink_command_long_message(sysid, compid, command, 0, *p))

    def setpoint(self, i: int, sysid: int, thrust: float, rates=(0.0, 0.0, 0.0),
                 type_mask: int = 128) -> None:
        self.send(i, M.MAVLink_set_attitude_target_message(
            self.time_ms, sysid, 1, type_mask, [1.0, 0.0, 0.0, 0.0], *rates, thrust))

    # -------------------------------------------------------------- lockstep
    def step(self, sysids: list[int], setpoints: dict[int, float] | None = None,
             sink: list | None = None, timeout: float = 5.0) -> int:
        """One lockstep step: tick every vehicle (setpoint or step command), wait for the
        step markers of all; returns the step's time_boot_ms."""
        for i, sysid in enumerate(sysids):
            if setpoints and i in setpoints:
                self.setpoint(i, sysid, setpoints[i])
            else:
                self.command(i, sysid, LOCKSTEP_CMD, 2)
        pending = set(range(len(sysids)))
        t_ms = -1
        end = time.monotonic() + timeout
        while pending:
            if time.monotonic() > end:
                raise TimeoutError(f"no step marker from vehicles {sorted(pending)}")
            for i, m in self.poll(0.05):
                if (m.get_type() == "COMMAND_ACK" and m.command == LOCKSTEP_CMD
                        and m.progress == 100):
                    pending.discard(i)
                    t_ms = m.result_param2
                elif sink is not None:
                    sink.append((i, m))
        self.time_ms = t_ms
        return t_ms

    def run_steps(self, n: int, sysids: list[int], setpoints: dict[int, float] | None = None,
                  sink: list | None = None) -> int:
        t = -1
        for _ in range(n):
            t = self.step(sysids, setpoints, sink)
        return t


def acks(msgs, command: int | None = None) -> list:
    return [m for _, m in msgs if m.get_type() == "COMMAND_ACK"
            and (command is None or m.command == command)
            and not (m.command == LOCKSTEP_CMD and m.progress == 100)]


def texts(msgs) -> list[str]:
    return [m.text for _, m in msgs if m.get_type() == "STATUSTEXT"]


def last(msgs, mtype: str, i: int | None = None):
    found = [m for j, m in msgs if m.get_type() == mtype and (i is None or j == i)]
    return found[-1] if found else None
