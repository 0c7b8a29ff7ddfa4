"""The load's motion-capture source: ODOMETRY (estimator MOCAP) from its own sysid.

A tracker is a separate MAVLink system (sysid 100 by default, HEARTBEAT with
MAV_AUTOPILOT_INVALID); its frames are accepted only from that sysid on the
tracker's own channel, never taken from a vehicle.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from .channel import Channel
from .config import LoadTrackerEndpoint
from .mav import MAVLinkMessage, mavlink
from .telemetry import AttitudeSample, PositionSample, decode_odometry

RECENT_SAMPLES = 128  # 1.3 s at the tracker's 100 Hz: beyond any delay the link flies


class LoadTrackerLink:
    """Latest load position/velocity (tracker frame, NED) and its receive time."""

    def __init__(self, endpoint: LoadTrackerEndpoint, channel: Channel) -> None:
        self.endpoint = endpoint
        self.channel = channel
        self.sysid = endpoint.sysid
        self.position: PositionSample | None = None
        self.attitude: AttitudeSample | None = None
        self.last_heartbeat: float | None = None
        self.first_seen: float | None = None
        self.rejected = 0
        self.last_problem = ""
        # the last samples, for the load at the instant the vehicles were sampled
        self._recent: deque[PositionSample] = deque(maxlen=RECENT_SAMPLES)

    @property
    def found(self) -> bool:
        return self.first_seen is not None

    def accepts(self, msg: MAVLinkMessage) -> bool:
        if msg.get_srcSystem() != self.sysid:
            return False
        return self.endpoint.compid is None or msg.get_srcComponent() == self.endpoint.compid

    def handle(self, msg: MAVLinkMessage, t: float) -> None:
        kind = msg.get_type()
        if kind == "HEARTBEAT":
            self.last_heartbeat = t
            if self.first_seen is None:
                self.first_seen = t
        elif kind == "ODOMETRY":
            if self.first_seen is None:
                self.first_seen = t
            d = decode_odometry(msg, t)
            if self.endpoint.require_mocap and d.estimator_type != mavlink.MAV_ESTIMATOR_TYPE_MOCAP:
                self.rejected += 1
                self.last_problem = f"estimator_type {d.estimator_type} is not MOCAP"
                return
            if d.problem:
                self.rejected += 1
                self.last_problem = d.problem
            if d.position is not None and (self.position is None or t >= self.position.t):
                self.position = d.position
                self._recent.append(d.position)
            if d.attitude is not None:
                self.attitude = d.attitude

    def age(self, now: float) -> float:
        return now - self.position.t if self.position is not None else math.inf

    def position_at(self, t: float) -> tuple[np.ndarray, np.ndarray] | None:
        """The load's (position, velocity) at receive time ``t``, interpolated between the
        samples around it (the oldest or newest kept outside them); None before one.
        The tracker answers no TIMESYNC: its samples are taken as fresh on receipt."""
        rec = self._recent
        if not rec:
            return None
        if t >= rec[-1].t:
            return rec[-1].x, rec[-1].v
        if t <= rec[0].t:
            return rec[0].x, rec[0].v
        j = len(rec) - 1
        while rec[j - 1].t > t:
            j -= 1
        a, b = rec[j - 1], rec[j]
        w = 0.0 if b.t <= a.t else (t - a.t) / (b.t - a.t)
        return a.x + w * (b.x - a.x), a.v + w * (b.v - a.v)
