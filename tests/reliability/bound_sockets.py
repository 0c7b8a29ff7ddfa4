"""Which IPv4/IPv6 addresses a process has bound, read from /proc (Linux).

A socket's inode appears in ``/proc/<pid>/fd`` as ``socket:[inode]``; the tables
``/proc/net/{udp,tcp,udp6,tcp6}`` map inodes to local addresses (hex, the IPv4
address in host byte order).
"""

from __future__ import annotations

import os
import socket
import struct
from dataclasses import dataclass
from pathlib import Path

TCP_LISTEN = "0A"
# /proc/net tables are produced a page at a time: a socket opened or closed elsewhere
# meanwhile can shift the rest and hide a line from one read; the union of a few does not
READS = 3


@dataclass(frozen=True)
class BoundSocket:
    proto: str  # udp, tcp, udp6, tcp6
    host: str
    port: int
    listening_or_bound: bool  # UDP: always; TCP: LISTEN sockets only


def _socket_inodes(pid: int) -> set[int]:
    out = set()
    fd_dir = Path(f"/proc/{pid}/fd")
    for fd in fd_dir.iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue  # closed meanwhile
        if target.startswith("socket:["):
            out.add(int(target[8:-1]))
    return out


def _decode(proto: str, hex_addr: str) -> tuple[str, int]:
    addr, port = hex_addr.split(":")
    raw = bytes.fromhex(addr)
    if proto.endswith("6"):
        words = struct.unpack("<4I", raw)
        host = socket.inet_ntop(socket.AF_INET6, struct.pack(">4I", *words))
    else:
        host = socket.inet_ntoa(struct.pack("<I", struct.unpack(">I", raw)[0]))
    return host, int(port, 16)


def bound_sockets(pid: int) -> list[BoundSocket]:
    """Every UDP socket and listening TCP socket of ``pid`` with its local address."""
    inodes = _socket_inodes(pid)
    out = []
    for proto in ("udp", "tcp", "udp6", "tcp6"):
        table = Path(f"/proc/{pid}/net/{proto}")
        if not table.exists():
            continue
        lines: dict[int, str] = {}
        for _ in range(READS):
            for line in table.read_text().splitlines()[1:]:
                fields = line.split()
                if len(fields) > 9 and int(fields[9]) in inodes:
                    lines.setdefault(int(fields[9]), line)
        for line in lines.values():
            fields = line.split()
            if int(fields[9]) not in inodes:
                continue
            host, port = _decode(proto, fields[1])
            if proto.startswith("tcp") and fields[3] != TCP_LISTEN:
                continue
            out.append(BoundSocket(proto, host, port, True))
    return out


def children(pid: int) -> list[int]:
    """Direct child processes of ``pid`` (started from any of its threads)."""
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*/children"):
        try:
            out += [int(p) for p in task.read_text().split()]
        except OSError:
            continue
    return sorted(set(out))
