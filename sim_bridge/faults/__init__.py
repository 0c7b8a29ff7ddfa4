"""Link fault injector: a UDP proxy that loses, delays, jitters, duplicates,
reorders and corrupts datagrams, and blacks the link out, per direction.

Configure with ``LinkFaults`` (one direction) inside a ``ProxyConfig``, run with
``LinkFaultProxy`` (``start()`` for wall clock, ``pump(now)`` for lockstep), read
``counters()``. ``python -m sim_bridge.faults --help`` runs it standalone.
See ``docs/reliability.md``.
"""

from ..clock import Clock, ElapsedClock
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
from .proxy import LinkFaultProxy

__all__ = [
    "DIRECTIONS",
    "DOWNLINK",
    "UPLINK",
    "Clock",
    "ElapsedClock",
    "Delivery",
    "FaultChannel",
    "FaultCounters",
    "LinkFaultProxy",
    "LinkFaults",
    "ProxyConfig",
    "faults_per_direction",
    "parse_address",
]
