"""A motion-capture tracker of the load: samples the load's position and velocity
on its own schedule, adds seeded Gaussian noise, and releases each sample after
the configured latency, stamped with the capture time.

Its own MAVLink system (HEARTBEAT with MAV_AUTOPILOT_INVALID); the runtime sends
its messages to the ground station only, never to an autopilot port (PX4 would
fuse a mocap ODOMETRY whatever its sysid).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ..autopilot.mavlink_io import MAVLinkMessage, mavlink
from ..runtime.config import MocapConfig

M = mavlink
NAN21 = [math.nan] * 21


class LoadTracker:
    def __init__(self, cfg: MocapConfig, seed: int) -> None:
        self.cfg = cfg
        self.rng = np.random.default_rng(seed)
        self._period_us = int(round(1e6 / cfg.rate_hz))
        self._hb_period_us = int(round(1e6 / cfg.heartbeat_hz)) if cfg.heartbeat_hz > 0 else 0
        self._latency_us = int(round(cfg.latency_s * 1e6))
        self._next_sample_us = 0
        self._next_hb_us = 0
        self._pending: deque[tuple[int, np.ndarray, np.ndarray]] = deque()
        self.outbox: list[MAVLinkMessage] = []
        self.reset_counter = 0

    def next_event_us(self) -> int:
        t = self._next_sample_us
        if self._pending:
            t = min(t, self._pending[0][0] + self._latency_us)
        if self._hb_period_us:
            t = min(t, self._next_hb_us)
        return t

    def wants_sample(self, now_us: int) -> bool:
        return now_us >= self._next_sample_us

    def update(self, now_us: int, x_l: np.ndarray | None, v_l: np.ndarray | None) -> None:
        """Take a sample if one is due (``x_l`` given), release those whose latency passed."""
        cfg = self.cfg
        if self._hb_period_us and now_us >= self._next_hb_us:
            self.outbox.append(M.MAVLink_heartbeat_message(
                M.MAV_TYPE_GENERIC, M.MAV_AUTOPILOT_INVALID, 0, 0, M.MAV_STATE_ACTIVE, 3))
            self._next_hb_us = max(self._next_hb_us + self._hb_period_us, now_us)
        if x_l is not None and now_us >= self._next_sample_us:
            pos = x_l + self.rng.normal(0.0, cfg.noise_std_m, 3) if cfg.noise_std_m else x_l.copy()
            vel = v_l + self.rng.normal(0.0, cfg.noise_std_mps, 3) if cfg.noise_std_mps else \
                v_l.copy()
            self._pending.append((now_us, pos, vel))
            self._next_sample_us += self._period_us
            if self._next_sample_us <= now_us:
                self._next_sample_us = now_us + self._period_us
        while self._pending and self._pending[0][0] + self._latency_us <= now_us:
            t, pos, vel = self._pending.popleft()
            self.outbox.append(self._odometry(t, pos, vel))

    def _odometry(self, t_us: int, pos: np.ndarray, vel: np.ndarray) -> MAVLinkMessage:
        # a point mass has no attitude: identity, body axes along NED, velocity in NED
        return M.MAVLink_odometry_message(
            t_us, M.MAV_FRAME_LOCAL_NED, M.MAV_FRAME_LOCAL_NED, float(pos[0]), float(pos[1]),
            float(pos[2]), [1.0, 0.0, 0.0, 0.0], float(vel[0]), float(vel[1]), float(vel[2]),
            math.nan, math.nan, math.nan, NAN21, NAN21, self.reset_counter,
            M.MAV_ESTIMATOR_TYPE_MOCAP, 100)

    def take_outbox(self) -> list[MAVLinkMessage]:
        box, self.outbox = self.outbox, []
        return box
