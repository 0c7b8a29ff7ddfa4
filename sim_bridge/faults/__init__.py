"""Link fault injector: a UDP proxy that loses, delays, jitters, duplicates,
reorders and corrupts datagrams, and blacks the link out, per direction.

Configure with ``LinkFaults`` (one direction) inside a ``ProxyConfig``, run with
``LinkFaultProxy`` (``start()`` for wall clock, ``pump(now)`` for lockstep), read
``counters()``. ``python -m sim_bridge.faults --help`` runs it standalone.
See ``docs/reliability.md``.
"""

from .channel import Delivery, FaultChannel
from .config import (
    DIRECTIONS,
    DOWNLINK,
    UPLINK,
    LinkFaults,
    ProxyConfig,
    faults_per_direction,
    parse_address,
)
from .counters import FaultCounters
from .proxy import Clock, LinkFaultProxy, WallClock

__all__ = [
    "DIRECTIONS",
    "DOWNLINK",
    "UPLINK",
    "Clock",
    "Delivery",
    "FaultChannel",
    "FaultCounters",
    "LinkFaultProxy",
    "LinkFaults",
    "ProxyConfig",
    "WallClock",
    "faults_per_direction",
    "parse_address",
]
