"""Configuration of the link fault injector: what to do to each direction of a link.

``LinkFaults`` describes one direction (ground->vehicle is the *uplink*,
vehicle->ground the *downlink*); ``ProxyConfig`` places the proxy between the two
UDP endpoints and gives each direction its faults. Both validate themselves on
construction and name the offending field in their ``ValueError``. Times are
seconds of the proxy's clock (the wall clock starts at 0 when the proxy is made;
an external clock is the caller's, e.g. the bridge's simulated time).
"""

from __future__ import annotations

import ipaddress
import math
import socket
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, fields
from typing import Any

Address = tuple[str, int]

UPLINK = "uplink"
DOWNLINK = "downlink"
DIRECTIONS = (UPLINK, DOWNLINK)


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _require_probability(name: str, value: object) -> None:
    if not _is_number(value) or not math.isfinite(value) or not 0.0 <= value <= 1.0:
        raise ValueError(f"{name}: must be a probability in [0, 1], got {value!r}")


def _require_duration(name: str, value: object) -> None:
    if not _is_number(value) or not math.isfinite(value) or value < 0.0:
        raise ValueError(f"{name}: must be a finite number of seconds >= 0, got {value!r}")


def _require_int(name: str, value: object, minimum: int) -> None:
    if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
        raise ValueError(f"{name}: must be an integer >= {minimum}, got {value!r}")


def _normalise_blackouts(name: str, value: object) -> tuple[tuple[float, float], ...]:
    if isinstance(value, str | bytes) or not isinstance(value, Iterable):
        raise ValueError(f"{name}: must be a list of (t_start, t_end) pairs, got {value!r}")
    windows = []
    for k, window in enumerate(value):
        where = f"{name}[{k}]"
        try:
            t_start, t_end = window
        except (TypeError, ValueError):
            raise ValueError(f"{where}: must be a (t_start, t_end) pair, got {window!r}") from None
        _require_duration(f"{where}.t_start", t_start)
        _require_duration(f"{where}.t_end", t_end)
        if not t_end > t_start:
            raise ValueError(f"{where}: t_end must be > t_start, got {window!r}")
        windows.append((float(t_start), float(t_end)))
    return tuple(sorted(windows))


@dataclass(frozen=True)
class LinkFaults:
    """Faults applied to one direction of a link, each datagram independently.

    Order per datagram: blackout, loss, corruption, delay+jitter, duplication,
    reordering. Every datagram consumes the same random draws whatever happens to
    it, so datagram k's fate depends only on ``seed`` and k.

    - ``loss``: probability a datagram is dropped.
    - ``delay_s``: fixed one-way latency added to every datagram.
    - ``jitter_s``: latency spread, uniform in ``[-jitter_s, +jitter_s]`` around
      ``delay_s`` and clipped at 0; a spread larger than the gap between two
      datagrams reorders them, as on a real network.
    - ``duplicate``: probability a second copy is delivered (own jitter draw).
    - ``reorder``: probability a datagram is held back and delivered right behind
      the next datagram of the same direction (a swap); if no next datagram comes
      within ``reorder_hold_s``, it goes out then, in order.
    - ``corrupt``: probability a datagram gets ``corrupt_bits`` distinct random bits
      flipped (a per-datagram rate, not a bit error rate).
    - ``blackouts``: ``(t_start, t_end)`` windows, seconds; everything arriving
      with ``t_start <= t < t_end`` is dropped.
    - ``seed``: seed of this direction's random stream.
    """

    loss: float = 0.0
    delay_s: float = 0.0
    jitter_s: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0
    reorder_hold_s: float = 0.05
    corrupt: float = 0.0
    corrupt_bits: int = 1
    blackouts: tuple[tuple[float, float], ...] = ()
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("loss", "duplicate", "reorder", "corrupt"):
            _require_probability(name, getattr(self, name))
        for name in ("delay_s", "jitter_s", "reorder_hold_s"):
            _require_duration(name, getattr(self, name))
        _require_int("corrupt_bits", self.corrupt_bits, 1)
        _require_int("seed", self.seed, 0)
        object.__setattr__(self, "blackouts", _normalise_blackouts("blackouts", self.blackouts))

    @property
    def is_clean(self) -> bool:
        """True when this direction passes every datagram untouched and on time."""
        return (
            self.loss == self.duplicate == self.reorder == self.corrupt == 0.0
            and self.delay_s == self.jitter_s == 0.0
            and not self.blackouts
        )

    def in_blackout(self, t: float) -> bool:
        return any(t_start <= t < t_end for t_start, t_end in self.blackouts)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], where: str = "faults") -> LinkFaults:
        """Build from a mapping (e.g. a mission's ``faults`` section); unknown keys
        and bad values raise ``ValueError`` naming ``where.key``."""
        if not isinstance(values, Mapping):
            raise ValueError(f"{where}: must be a mapping, got {type(values).__name__}")
        known = {f.name for f in fields(cls)}
        for key in values:
            if key not in known:
                raise ValueError(f"{where}.{key}: unknown fault setting")
        try:
            return cls(**dict(values))
        except ValueError as exc:
            raise ValueError(f"{where}.{exc}") from None


def faults_per_direction(
    values: Mapping[str, Any], where: str = "faults"
) -> tuple[LinkFaults, LinkFaults]:
    """``(uplink, downlink)`` from one mapping: top-level settings apply to both
    directions, optional ``uplink:`` / ``downlink:`` sub-mappings override them,
    e.g. ``{"loss": 0.05, "downlink": {"delay_s": 0.02}}``."""
    if not isinstance(values, Mapping):
        raise ValueError(f"{where}: must be a mapping, got {type(values).__name__}")
    common = {k: v for k, v in values.items() if k not in DIRECTIONS}
    LinkFaults.from_mapping(common, where)  # names a bad shared setting at its own place
    pair = []
    for name in DIRECTIONS:
        own = values.get(name, {})
        # Every field validates alone, so a valid override of valid settings is valid.
        LinkFaults.from_mapping(own, f"{where}.{name}")
        pair.append(LinkFaults.from_mapping({**common, **own}, f"{where}.{name}"))
    return pair[0], pair[1]


def parse_address(text: str, name: str) -> Address:
    """``"host:port"`` -> ``(ip, port)``, resolving the host once."""
    host, sep, port_text = text.rpartition(":")
    if not sep or not host or not port_text.isdigit():
        raise ValueError(f"{name}: expected HOST:PORT, got {text!r}")
    return resolve_address((host.strip("[]"), int(port_text)), name)


def resolve_address(address: Address, name: str) -> Address:
    try:
        host, port = address
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a (host, port) pair, got {address!r}") from None
    if not isinstance(port, int) or isinstance(port, bool) or not 0 <= port <= 65535:
        raise ValueError(f"{name}: port must be an integer in [0, 65535], got {port!r}")
    if not isinstance(host, str) or not host:
        raise ValueError(f"{name}: host must be a non-empty string, got {host!r}")
    try:
        ip = socket.getaddrinfo(host, port, socket.AF_INET, socket.SOCK_DGRAM)[0][4][0]
    except (OSError, UnicodeError):
        raise ValueError(f"{name}: cannot resolve IPv4 host {host!r}") from None
    return (ip, port)


def _is_loopback(ip: str) -> bool:
    return ipaddress.ip_address(ip).is_loopback


@dataclass(frozen=True)
class ProxyConfig:
    """Where the proxy sits and what it does to each direction.

    - ``listen``: address the proxy binds for the ground-station side; ground
      stations send here and hear the vehicle's replies from here.
    - ``forward``: the vehicle's address; uplink datagrams go there. Datagrams
      from ``forward`` are downlink on either socket (PX4 sends to its remote port
      before it hears from anyone, so this may be the ``listen`` port).
    - ``forward_bind``: local address of the socket that talks to the vehicle
      (port 0: ephemeral).
    - ``ground``: fixed ground-station address for the downlink; ``None`` sends
      to the last peer heard on ``listen`` (downlink before then is counted
      ``no_peer`` and dropped).
    - ``max_queue``: bound on datagrams held per direction; more are dropped
      (``overflow``).
    - ``read_batch``: most datagrams read per socket per pump, so a flood cannot
      starve delivery.
    - ``poll_s``: longest sleep of the wall-clock thread (bounds stop latency).
    - ``allow_remote``: bind non-loopback addresses only when set.
    """

    listen: Address
    forward: Address
    uplink: LinkFaults = field(default_factory=LinkFaults)
    downlink: LinkFaults = field(default_factory=LinkFaults)
    forward_bind: Address = ("127.0.0.1", 0)
    ground: Address | None = None
    max_queue: int = 4096
    read_batch: int = 256
    poll_s: float = 0.02
    allow_remote: bool = False

    def __post_init__(self) -> None:
        for name in ("listen", "forward", "forward_bind", "ground"):
            value = getattr(self, name)
            if value is not None or name != "ground":
                object.__setattr__(self, name, resolve_address(value, name))
        for name in DIRECTIONS:
            if not isinstance(getattr(self, name), LinkFaults):
                raise ValueError(f"{name}: must be a LinkFaults, got {getattr(self, name)!r}")
        _require_int("max_queue", self.max_queue, 1)
        _require_int("read_batch", self.read_batch, 1)
        _require_duration("poll_s", self.poll_s)
        if self.poll_s <= 0.0:
            raise ValueError(f"poll_s: must be > 0, got {self.poll_s!r}")
        if not isinstance(self.allow_remote, bool):
            raise ValueError(f"allow_remote: must be a bool, got {self.allow_remote!r}")
        if not self.allow_remote:
            for name in ("listen", "forward_bind"):
                ip = getattr(self, name)[0]
                if not _is_loopback(ip):
                    raise ValueError(
                        f"{name}: {ip} is not a loopback address (set allow_remote to bind it)"
                    )
