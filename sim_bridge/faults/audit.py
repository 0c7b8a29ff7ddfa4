"""What reaches a running bridge's autopilots, counted and reported.

``LinkAudit.install(runtime)`` wraps the codec of every vehicle endpoint of a
``BridgeRuntime`` (after ``open()``; the endpoints and engine are the runtime's
public attributes). The wrapper decodes exactly as before and, on the side:

- counts the setpoints each autopilot received (``SET_ATTITUDE_TARGET``) and when
  the last one arrived (simulated time), to compare with what the ground station
  sent;
- classifies every frame the codec rejected: ``unsigned`` (no signature on a signed
  link, other than the ids PX4 lets through), ``bad_signature`` (wrong key or a
  forged signature), ``replayed`` (a correct signature whose timestamp is not newer
  than one already seen on its stream: an old frame sent again), ``malformed``;
- with ``notify=True``, reports rejections to the ground station as a STATUSTEXT
  warning from the vehicle (at most one per ``notify_period_s`` of simulated time),
  so they land in the ground station's log. PX4 drops rejected frames silently;
  this report is the emulator's addition, for tests and for users of the bridge.

Datagrams from addresses other than the peer a link locked onto never reach the
codec: ``UdpEndpoint.ignored`` counts them, and the report includes it.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass, field

from ..autopilot.mavlink_io import LinkCodec, MAVLinkMessage
from ..autopilot.signing import UNSIGNED_ALLOWED_IDS

SEVERITY_WARNING = 4
MAVLINK2_MAGIC = 0xFD
MAVLINK1_MAGIC = 0xFE
SIGNED_FLAG = 0x01
SIGNATURE_LEN = 13
HEADER_LEN = 10
CRC_LEN = 2
REASONS = ("unsigned", "bad_signature", "replayed", "malformed")
SETPOINT = "SET_ATTITUDE_TARGET"


@dataclass
class LinkCounts:
    """Counters of one vehicle link."""

    setpoints: int = 0
    first_setpoint_s: float | None = None
    last_setpoint_s: float | None = None
    decoded: int = 0
    rejected: dict[str, int] = field(default_factory=lambda: dict.fromkeys(REASONS, 0))
    setpoint_walls: list[float] = field(default_factory=list)  # arrivals, on ``wall``

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())

    def as_dict(self) -> dict:
        return {"setpoints": self.setpoints, "first_setpoint_s": self.first_setpoint_s,
                "last_setpoint_s": self.last_setpoint_s, "decoded": self.decoded,
                "rejected": dict(self.rejected), "setpoint_walls": list(self.setpoint_walls)}


def _frames(data: bytes) -> list[bytes]:
    """Split a datagram into frames by their length bytes (rest: one malformed piece)."""
    out, i = [], 0
    while i < len(data):
        magic = data[i]
        if magic == MAVLINK2_MAGIC and i + 3 <= len(data):
            n = HEADER_LEN + data[i + 1] + CRC_LEN
            n += SIGNATURE_LEN if data[i + 2] & SIGNED_FLAG else 0
        elif magic == MAVLINK1_MAGIC and i + 2 <= len(data):
            n = 6 + data[i + 1] + CRC_LEN
        else:
            out.append(data[i:])
            break
        out.append(data[i:i + n])
        i += n
    return out


class _AuditedCodec:
    """Decodes through ``inner`` and tells the audit about each datagram."""

    def __init__(self, inner: LinkCodec, on_decoded: Callable[[bytes, list, int], None]) -> None:
        self._inner = inner
        self._on_decoded = on_decoded

    def decode(self, data: bytes) -> list[MAVLinkMessage]:
        before = self._inner.dropped
        msgs = self._inner.decode(data)
        self._on_decoded(data, msgs, self._inner.dropped - before)
        return msgs

    def __getattr__(self, name: str):  # encode, set_source, dropped, ...
        return getattr(self._inner, name)


class LinkAudit:
    """Per-vehicle counts of what the autopilots received and rejected."""

    def __init__(self, keys: list[bytes | None], now: Callable[[], float],
                 notify: Callable[[int, str], None] | None = None,
                 notify_period_s: float = 1.0, wall: Callable[[], float] | None = None) -> None:
        if notify_period_s <= 0:
            raise ValueError(f"notify_period_s: must be > 0, got {notify_period_s!r}")
        self.keys = keys
        self.now = now
        self.wall = wall  # given: every setpoint's arrival is recorded on this clock
        self.notify = notify
        self.notify_period_s = notify_period_s
        self.counts = [LinkCounts() for _ in keys]
        self.ignored: list[Callable[[], int]] = [lambda: 0 for _ in keys]
        self._streams: list[dict[tuple[int, int, int], int]] = [{} for _ in keys]
        self._reported = [0 for _ in keys]
        self._last_notice = [float("-inf") for _ in keys]

    @classmethod
    def install(cls, runtime, notify: bool = False, notify_period_s: float = 1.0,
                wall: Callable[[], float] | None = None) -> LinkAudit:
        """Wrap the offboard-link codec of every vehicle of an opened ``BridgeRuntime``.
        ``wall``: a clock to stamp each setpoint's arrival with (e.g. one shared with
        the ground station's process), or None."""
        engine = runtime.engine
        keys = [cfg.signing_key for cfg in runtime.config.autopilots]

        def tell(i: int, text: str) -> None:
            engine.autopilots[i].statustext(text, SEVERITY_WARNING)

        audit = cls(keys, lambda: engine.now, tell if notify else None, notify_period_s, wall)
        for i, links in enumerate(runtime.endpoints.vehicles):
            ep = links[0]
            ep.codec = _AuditedCodec(ep.codec, lambda d, m, r, i=i: audit.observe(i, d, m, r))
            audit.ignored[i] = lambda ep=ep: ep.ignored
        return audit

    # -- observation (in the bridge's thread) ------------------------------------------
    def observe(self, i: int, data: bytes, msgs: list[MAVLinkMessage], rejected: int) -> None:
        c = self.counts[i]
        c.decoded += len(msgs)
        for m in msgs:
            if m.get_type() == SETPOINT:
                t = self.now()
                c.setpoints += 1
                c.last_setpoint_s = t
                if c.first_setpoint_s is None:
                    c.first_setpoint_s = t
                if self.wall is not None:
                    c.setpoint_walls.append(self.wall())
        if self.keys[i] is not None:
            self._track_streams(i, data, rejected)
        elif rejected:
            c.rejected["malformed"] += rejected
        if rejected and self.notify is not None:
            self._maybe_notify(i)

    def _track_streams(self, i: int, data: bytes, rejected: int) -> None:
        """Classify this datagram's frames. pymavlink's count of rejections counts the
        pieces its resynchronising parser made of a bad frame, not frames: it only tells
        that something was dropped; the frames are counted here."""
        key = self.keys[i]
        c = self.counts[i]
        found = 0
        for frame in _frames(data):
            reason = self._classify(i, key, frame)
            if reason is not None:
                c.rejected[reason] += 1
                found += 1
        if rejected and not found:
            c.rejected["malformed"] += 1

    def _classify(self, i: int, key: bytes, frame: bytes) -> str | None:
        if len(frame) < HEADER_LEN + CRC_LEN or frame[0] != MAVLINK2_MAGIC:
            return "malformed" if frame and frame[0] != MAVLINK1_MAGIC else "unsigned"
        msgid = frame[7] | frame[8] << 8 | frame[9] << 16
        if not frame[2] & SIGNED_FLAG:
            return None if msgid in UNSIGNED_ALLOWED_IDS else "unsigned"
        if len(frame) != HEADER_LEN + frame[1] + CRC_LEN + SIGNATURE_LEN:
            return "malformed"
        signed_part, signature = frame[:-6], frame[-6:]
        if hashlib.sha256(key + signed_part).digest()[:6] != signature:
            return "bad_signature"
        link_id = frame[-13]
        timestamp = int.from_bytes(frame[-12:-6], "little")
        stream = (link_id, frame[5], frame[6])
        last = self._streams[i].get(stream)
        if last is not None and timestamp <= last:
            return "replayed"
        self._streams[i][stream] = timestamp
        return None

    def _maybe_notify(self, i: int) -> None:
        t = self.now()
        if t - self._last_notice[i] < self.notify_period_s:
            return
        self._last_notice[i] = t
        c = self.counts[i]
        new = c.rejected_total - self._reported[i]
        self._reported[i] = c.rejected_total
        parts = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in c.rejected.items() if v)
        self.notify(i, f"Rejected {new} MAVLink frames ({parts})"[:100])

    # -- results ---------------------------------------------------------------------
    def as_dict(self) -> list[dict]:
        return [dict(c.as_dict(), ignored_datagrams=self.ignored[i]())
                for i, c in enumerate(self.counts)]

    def report(self) -> list[str]:
        """One line per vehicle: setpoints received, frames rejected and why."""
        lines = []
        for i, c in enumerate(self.counts):
            why = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in c.rejected.items() if v)
            lines.append(f"vehicle {i}: {c.setpoints} setpoints received; rejected "
                         f"{c.rejected_total} frames{f' ({why})' if why else ''}; ignored "
                         f"{self.ignored[i]()} datagrams from other addresses")
        return lines
