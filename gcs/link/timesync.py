"""MAVLink TIMESYNC with one autopilot: the round-trip time of the link and the offset
of the autopilot's clock from the ground station's, so that each sample's own stamp
(time_boot_ms, time_usec) says how old it is.

The protocol (MAVLink's, PX4 ``src/modules/mavlink/mavlink_timesync.cpp``): the ground
station sends TIMESYNC(tc1 = 0, ts1 = its time in ns); the autopilot answers at once
with tc1 = its own time in ns and ts1 echoed. With the reply received at ``now``,
rtt = now - ts1 and, assuming the two directions take equally long,
offset = tc1 - (ts1 + now) / 2 (autopilot clock minus ours). A one-way delay cannot
be told from a clock offset without a shared clock, so the uplink delay is estimated
as rtt / 2: an asymmetric link shows up as a bias of the sample ages, of the same
size with the opposite sign.

The offset is taken from the reply with the smallest round trip among the last
``window`` (the one least lengthened by queueing or jitter, as NTP does); the round
trip reported is their median.

Where the two clocks are one by construction (``shared_clock``: a lockstep bridge,
whose simulated time is the link's clock), the offset is 0 and each reply measures
the uplink itself, tc1 - ts1: in lockstep the autopilot answers at the start of the
step it was asked in and the answer is read at its end, so the round trip's halves
differ by a step and half of it would be wrong by half a step.
"""

from __future__ import annotations

import math
import statistics
from collections import deque

from .mav import MAVLinkMessage, mavlink

MAX_RTT_S = 5.0  # a reply this late is a stale echo, not a measurement
PENDING = 32  # requests remembered for their replies


class TimeSync:
    """TIMESYNC state of one autopilot: ``request(now)`` to send, ``on_message`` for
    replies, then ``rtt_s``, ``offset_s``, ``uplink_s`` and ``age(t_source, now)``."""

    def __init__(self, window: int = 16, shared_clock: bool = False) -> None:
        self.shared_clock = shared_clock
        self._pending: deque[int] = deque(maxlen=PENDING)
        # (rtt, offset, uplink) per reply
        self._samples: deque[tuple[float, float, float]] = deque(maxlen=window)
        self.replies = 0
        self.rejected = 0
        # the estimates, updated with each reply (a control cycle reads them every time)
        self._rtt = math.nan
        self._offset = math.nan
        self._uplink = 0.0

    def request(self, now: float) -> MAVLinkMessage:
        ts1 = int(round(now * 1e9))
        self._pending.append(ts1)
        return mavlink.MAVLink_timesync_message(0, ts1)

    def on_message(self, msg: MAVLinkMessage, now: float) -> bool:
        """Take a TIMESYNC from the autopilot; True if it answered one of our requests.
        Its own requests (tc1 = 0) and echoes of stamps we did not send are ignored."""
        if msg.tc1 == 0:
            return False
        if msg.ts1 not in self._pending:
            self.rejected += 1
            return False
        self._pending.remove(msg.ts1)
        sent = msg.ts1 * 1e-9
        rtt = now - sent
        if not 0.0 <= rtt <= MAX_RTT_S:
            self.rejected += 1
            return False
        t_vehicle = msg.tc1 * 1e-9
        if self.shared_clock:
            self._samples.append((rtt, 0.0, min(max(t_vehicle - sent, 0.0), rtt)))
        else:
            self._samples.append((rtt, t_vehicle - 0.5 * (sent + now), 0.5 * rtt))
        self.replies += 1
        samples = self._samples
        self._rtt = statistics.median(s[0] for s in samples)
        self._offset = min(samples)[1]
        self._uplink = statistics.median(s[2] for s in samples)
        return True

    @property
    def synced(self) -> bool:
        return bool(self._samples)

    @property
    def rtt_s(self) -> float:
        """Median round trip of the recent replies (NaN before the first)."""
        return self._rtt

    @property
    def offset_s(self) -> float:
        """Autopilot clock minus ours, s, from the fastest recent reply (NaN before one)."""
        return self._offset

    @property
    def uplink_s(self) -> float:
        """Estimated delay from us to the autopilot (median of the recent replies): half
        the round trip, or measured with a shared clock; 0 before the first reply."""
        return self._uplink

    def age(self, t_source: float, now: float) -> float:
        """How old a sample the autopilot stamped ``t_source`` (its clock, s) is at our
        ``now``; NaN before the first reply."""
        return now - (t_source - self._offset) if self._samples else math.nan
