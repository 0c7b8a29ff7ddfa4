"""Helpers of the fault-injector tests: a manual clock, loopback sockets, tagged datagrams."""

from __future__ import annotations

import select
import socket
import struct

from sim_bridge.faults import LinkFaultProxy


class ManualClock:
    """External clock for lockstep tests: time moves only when the test says."""

    def __init__(self, t: float = 0.0) -> None:
        self.t = t

    def now(self) -> float:
        return self.t


def udp_socket() -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
    return sock


def drain(sock: socket.socket, wait_s: float = 0.0) -> list[bytes]:
    """Every datagram readable now; with ``wait_s``, keep reading until that long idle."""
    out = []
    while select.select([sock], [], [], wait_s)[0]:
        out.append(sock.recv(65535))
    return out


def tagged(k: int, size: int = 16) -> bytes:
    """Datagram carrying its index in the first 4 bytes."""
    return struct.pack("<I", k) + bytes(max(0, size - 4))


def tag(data: bytes) -> int:
    return struct.unpack_from("<I", data)[0]


class Link:
    """ground <-> proxy <-> vehicle on loopback."""

    def __init__(self, proxy: LinkFaultProxy, ground: socket.socket, vehicle: socket.socket):
        self.proxy = proxy
        self.ground = ground
        self.vehicle = vehicle

    def up(self, data: bytes) -> None:
        self.ground.sendto(data, self.proxy.listen_address)

    def down(self, data: bytes) -> None:
        self.vehicle.sendto(data, self.proxy.vehicle_side_address)


def lockstep_uplink(link: Link, clock: ManualClock, n: int, dt: float,
                    t_end: float | None = None, size: int = 16) -> list[tuple[float, int, bytes]]:
    """Send datagram k at t = k dt, pump every dt until ``t_end``, and return what the
    vehicle got as ``(pump time, tag, bytes)``: a lockstep run on real sockets."""
    got = []
    steps = n if t_end is None else max(n, int(round(t_end / dt)) + 1)
    for k in range(steps):
        clock.t = k * dt
        if k < n:
            link.up(tagged(k, size))
        link.proxy.pump()
        got.extend((clock.t, tag(d), d) for d in drain(link.vehicle))
    return got
