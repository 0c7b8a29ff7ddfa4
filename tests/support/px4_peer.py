"""PX4's side of the simulator link for tests without PX4: a TCP client on the HIL port
that speaks PX4's opening bytes, then answers each HIL_SENSOR (``answer``) and records
what the simulator sent."""

from __future__ import annotations

import socket
import threading
from collections.abc import Callable

from pymavlink.dialects.v20 import common as mavlink


def free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Px4Peer(threading.Thread):
    """``answer(sensor) -> bytes`` for each HIL_SENSOR received (b"": no answer);
    ``done(sensor) -> bool`` ends the peer after answering it."""

    def __init__(self, port: int, opening: bytes, answer: Callable[[object], bytes],
                 done: Callable[[object], bool]) -> None:
        super().__init__(daemon=True)
        self.port, self.opening, self.answer, self.done = port, opening, answer, done
        self.received: list = []
        self.error: Exception | None = None
        self.mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
        self.mav.robust_parsing = True

    def run(self) -> None:
        try:
            with socket.create_connection(("127.0.0.1", self.port), timeout=10) as sock:
                sock.sendall(self.opening)  # PX4 speaks first
                while data := sock.recv(65536):
                    for m in self.mav.parse_buffer(data) or []:
                        self.received.append(m)
                        if m.get_type() == "HIL_SENSOR":
                            sock.sendall(self.answer(m))
                            if self.done(m):
                                return
        except Exception as exc:  # the test reports it
            self.error = exc
