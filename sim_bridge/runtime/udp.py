"""UDP endpoints as PX4 SITL opens them: bind a port, send to a fixed remote port
until a peer is heard, then lock onto that first peer for good."""

from __future__ import annotations

import socket

from ..autopilot.mavlink_io import LinkCodec, MAVLinkMessage

MAX_DATAGRAM = 1400  # PX4 fills UDP datagrams up to about the Ethernet MTU
RECV_SIZE = 65535


class UdpEndpoint:
    def __init__(self, host: str, bind_port: int, remote_port: int, codec: LinkCodec,
                 name: str) -> None:
        self.name = name
        self.codec = codec
        self.remote: tuple[str, int] = (host, remote_port)
        self.locked: tuple[str, int] | None = None
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self.sock.bind((host, bind_port))
        except OSError as exc:
            self.sock.close()
            raise OSError(f"{name}: cannot bind UDP {host}:{bind_port}: {exc.strerror}") from exc
        self.sock.setblocking(False)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 20)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
        self.address = self.sock.getsockname()
        self.received = 0
        self.ignored = 0

    def fileno(self) -> int:
        return self.sock.fileno()

    def receive(self, limit: int = 4096) -> list[MAVLinkMessage]:
        """Drain up to ``limit`` datagrams; decode those of the locked peer."""
        out: list[MAVLinkMessage] = []
        for _ in range(limit):
            try:
                data, addr = self.sock.recvfrom(RECV_SIZE)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:  # e.g. an ICMP error reported on the socket
                continue
            self.received += 1
            if self.locked is None:
                self.locked = addr
            elif addr != self.locked:
                self.ignored += 1
                continue
            out.extend(self.codec.decode(data))
        return out

    def send(self, msgs: list[MAVLinkMessage]) -> None:
        if not msgs:
            return
        target = self.locked or self.remote
        buf = bytearray()
        for m in msgs:
            frame = self.codec.encode(m)
            if buf and len(buf) + len(frame) > MAX_DATAGRAM:
                self._sendto(bytes(buf), target)
                buf = bytearray()
            buf += frame
        if buf:
            self._sendto(bytes(buf), target)

    def _sendto(self, data: bytes, target: tuple[str, int]) -> None:
        try:
            self.sock.sendto(data, target)
        except OSError:
            pass  # nobody listening, or a full buffer: UDP drops, as PX4's link would

    def close(self) -> None:
        self.sock.close()
