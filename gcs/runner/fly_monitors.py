"""The monitors ``cooplift fly`` adds to the shared safety monitor (``monitor.py``).

``monitor.SafetyMonitor`` (run inside ``ControlCycle``) already checks tilt,
sustained thrust saturation, load error and the geofence on the measured state.
Over the wire the ground station must also watch what it receives:

- a vehicle lost: no HEARTBEAT for ``heartbeat_timeout_s`` (PX4 sends 1 Hz; twice
  that while its telemetry still arrives: on a lossy link three heartbeats in a row
  go missing far more often than a vehicle), or its attitude/position telemetry
  older than ``telemetry_timeout_s``;
- load data lost: the tracker's ODOMETRY older than ``telemetry_timeout_s``;
- a cable going slack, for ``slack_time_s``: the tension the controller's model
  needs, T_id (eq. 5 with the flat outputs), below ``min_tension_n``, or the
  measured distance |x_l - x_Qi| shorter than ``slack_length_ratio`` l_i (the cable
  cannot be taut);
- a vehicle that leaves OFFBOARD by itself while flying (a failsafe).

Telemetry gaps (a source silent longer than ``gap_s``) are counted for the
metrics and reported as events, whether or not they end the flight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gcs.link import GroundLink, Measurements

from .events import EventLog

# heartbeats may be missing this many timeouts while the vehicle's telemetry flows
HEARTBEAT_GRACE = 2.0


OFFBOARD_CONFIRM_S = 1.5  # s: PX4's heartbeat comes at 1 Hz


@dataclass(frozen=True)
class FlyMonitorSettings:
    """telemetry_timeout_s, heartbeat_timeout_s, gap_s, slack_time_s: s.
    min_tension_n: N. cable_lengths: m per vehicle (None without a load).
    slack_length_ratio: fraction of l_i below which a cable is slack."""

    telemetry_timeout_s: float = 0.5
    heartbeat_timeout_s: float = 3.0
    gap_s: float = 0.05
    min_tension_n: float = 0.5
    slack_time_s: float = 0.2
    slack_length_ratio: float = 0.9
    cable_lengths: tuple[float, ...] | None = None


class FlyMonitor:
    def __init__(self, settings: FlyMonitorSettings, events: EventLog) -> None:
        self.s = settings
        self.events = events
        self.gaps = 0
        self._gap_since: dict[str, float] = {}
        self._slack_since: dict[int, float] = {}
        self._offboard_seen: tuple[float, set[int]] = (math.nan, set())

    # -- telemetry gaps ---------------------------------------------------------
    def observe(self, t_run: float, m: Measurements) -> None:
        """Count gaps: a source whose newest sample is older than ``gap_s``."""
        for src, age in m.ages.items():
            if age > self.s.gap_s and math.isfinite(age):
                self._gap_since.setdefault(src, t_run - age)
            elif src in self._gap_since and age <= self.s.gap_s:
                start = self._gap_since.pop(src)
                self.gaps += 1
                self.events.emit(t_run, "telemetry_gap", source=src,
                                 duration_s=round(t_run - age - start, 4))

    def finish(self, t_run: float) -> None:
        for src, start in self._gap_since.items():
            self.gaps += 1
            self.events.emit(t_run, "telemetry_gap", source=src,
                             duration_s=round(t_run - start, 4), open=True)
        self._gap_since.clear()

    # -- link ---------------------------------------------------------------------
    def check_link(self, now: float, m: Measurements, link: GroundLink,
                   looking_since: float | None = None) -> str | None:
        """Every vehicle (and the tracker) that stopped talking, in one line (None: fine).
        In lockstep a dead link stops the bridge for everyone: all are then named.
        ``looking_since``: when the ground station looked again after stalling itself
        (``pacing.OwnStallWatch``); no source is silent for longer than it has looked."""
        lost = []
        cap = math.inf if looking_since is None else max(now - looking_since, 0.0)
        for v in link.vehicles:
            age = min(v.heartbeat_age(now), cap)
            stale = [(part, a) for part in ("attitude", "position")
                     if (a := min(m.ages.get(f"{v.name}.{part}", math.inf), cap))
                     > self.s.telemetry_timeout_s]
            limit = self.s.heartbeat_timeout_s
            if age > limit and (stale or age > HEARTBEAT_GRACE * limit):
                alive = "" if stale else ", its telemetry still arriving"
                lost.append(f"{v.name}: heartbeat lost (last one {_age(age)} ago{alive}, "
                            f"limit {limit * (1 if stale else HEARTBEAT_GRACE):g} s)")
            elif stale:
                part, a = stale[0]
                lost.append(f"{v.name}: telemetry lost ({part} {_age(a)} old, limit "
                            f"{self.s.telemetry_timeout_s:g} s)")
        a = m.ages.get("load")
        a = None if a is None else min(a, cap)
        if a is not None and a > self.s.telemetry_timeout_s:
            lost.append(f"load tracker: data lost ({_age(a)} old, limit "
                        f"{self.s.telemetry_timeout_s:g} s)")
        return "; ".join(lost) if lost else None

    def check_offboard(self, link: GroundLink, since: float) -> str | None:
        """A vehicle out of OFFBOARD since it was switched there at ``since``: its
        heartbeat showed OFFBOARD and then another mode, or still shows another mode
        ``OFFBOARD_CONFIRM_S`` after the switch. Real PX4 may send one heartbeat of its
        old mode after acknowledging the switch (its status follows the acknowledgement
        by a commander cycle): seen 10 ms after the ACK, AUTO.LOITER, on one of eight
        real-PX4 runs."""
        t0, seen = self._offboard_seen
        if t0 != since:
            seen = set()
            self._offboard_seen = (since, seen)
        for v in link.vehicles:
            hb = v.heartbeat
            if hb is None or hb.t <= since:
                continue
            if hb.mode == "OFFBOARD":
                seen.add(v.index)
            elif v.index in seen or hb.t > since + OFFBOARD_CONFIRM_S:
                return f"{v.name}: left OFFBOARD (now {hb.mode}, armed {hb.armed})"
        return None

    # -- cables -------------------------------------------------------------------
    def check_cables(self, t: float, m: Measurements, desired_tensions: np.ndarray | None,
                     names: list[str]) -> str | None:
        """Slack cables, each condition held for ``slack_time_s``. The length test uses
        fresh positions only (a stale vehicle is the link monitor's business), each
        moved to the snapshot time with its velocity: the tracker and the vehicles
        sample at their own instants, which at 3 m/s is centimetres apart, and a slow
        link delivers a vehicle's samples late (their age from their own stamps where
        TIMESYNC gave the vehicle's clock: ``Measurements.timing``)."""
        lengths = self.s.cable_lengths
        if lengths is None or m.x_l is None:
            return None
        age_l = m.ages.get("load", math.inf)
        x_l = m.x_l + m.v_l * age_l if math.isfinite(age_l) else m.x_l
        tm = m.timing
        slack: dict[int, str] = {}
        for i, ell in enumerate(lengths):
            age = m.ages.get(f"{names[i]}.position", math.inf)
            if age > self.s.gap_s or age_l > self.s.gap_s:
                continue
            if tm is not None and tm.synced[i] and math.isfinite(tm.position_age[i]):
                age = float(tm.position_age[i])
            d = float(np.linalg.norm(x_l - (m.x_Q[i] + m.v_Q[i] * age)))
            if d < self.s.slack_length_ratio * ell:
                slack[i] = f"slack (vehicle-load distance {d:.3f} m, cable {ell:g} m)"
        if desired_tensions is not None:
            for i, T in enumerate(np.asarray(desired_tensions, dtype=float)):
                if T < self.s.min_tension_n and i not in slack:
                    slack[i] = (f"estimated tension {T:.3f} N below "
                                f"{self.s.min_tension_n:g} N")
        for i in list(self._slack_since):
            if i not in slack:
                del self._slack_since[i]
        for i, what in slack.items():
            start = self._slack_since.setdefault(i, t)
            if t - start >= self.s.slack_time_s:
                return f"cable {i}: {what} for {t - start:.2f} s at t = {t:.3f} s"
        return None


def _age(a: float) -> str:
    return "never heard" if math.isinf(a) else f"{a:.2f} s"
