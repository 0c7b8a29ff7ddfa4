"""Free loopback UDP ports for tests that run next to others probing ports too."""

from __future__ import annotations

import os
import random
import socket
import time


def udp_ports_free(base: int, count: int) -> bool:
    """Whether ports base .. base + count - 1 all bind for UDP on 127.0.0.1 (released again)."""
    socks = []
    try:
        for p in range(base, base + count):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            socks.append(s)
            s.bind(("127.0.0.1", p))
    except OSError:
        return False
    finally:
        for s in socks:
            s.close()
    return True


def free_port_bases(count: int, span: int = 1) -> list[int]:
    """``count`` bases of ``span`` consecutive free loopback UDP ports, far apart."""
    rng = random.Random(os.getpid() ^ time.monotonic_ns())
    out: list[int] = []
    while len(out) < count:
        base = rng.randrange(20000, 60000)
        if any(abs(base - b) <= span for b in out):
            continue
        if udp_ports_free(base, span):
            out.append(base)
    return out
