"""How the flight loop's cycles are paced: the bridge's lockstep, or the wall clock.

Both pacers own the clock the run's logic reads (``pacer.clock.now()``) and end
each cycle with ``end_cycle(link, ticked)``; the lifecycle does not know which
one it runs on (issue: "on the clock the bridge provides in lockstep, or on the
wall clock against real vehicles, with no other difference").

Lockstep (``docs/bridge.md``): the bridge advances one step once every vehicle was
ticked, by a SET_ATTITUDE_TARGET or a COMMAND_LONG ``MAV_CMD_USER_2`` (31011) with
param1 = 2, and answers each tick source with a step marker: COMMAND_ACK 31011,
progress 100, result_param2 = simulated ms, last in that vehicle's datagram of the
step (the tracker's is sent first). So a cycle ends once every vehicle's marker
is in: then all of the step's telemetry is. A vehicle whose link died must not
hold the others: once one marker arrived the rest get ``partial_grace_s``; and a
bridge that stops stepping must not hang the ground station: after
``stall_timeout_s`` of wall time the clock advances by the wall time waited, so
the monitors (heartbeat and telemetry timeouts) keep running.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from gcs.clock import Clock, ManualClock, WallClock
from gcs.link import GroundLink
from gcs.link.mav import MAVLinkMessage, mavlink
from gcs.link.vehicle import VehicleLink

LOCKSTEP_COMMAND = 31011  # MAV_CMD_USER_2, the bridge's lockstep command
LOCKSTEP_STEP = 2
STEP_MARKER_PROGRESS = 100
# a cycle whose own work took this long (wall s) was the ground station stalling
# (its work is about a millisecond): 25 control periods, a tenth of a heartbeat period
OWN_STALL_S = 0.25

Tap = Callable[[int, MAVLinkMessage, float], bool]


def tap_vehicle_frames(link: GroundLink, tap: Tap) -> None:
    """Call ``tap(vehicle index, msg, t)`` for every frame of a vehicle, before the link
    handles it; a True return consumes the frame (``GroundLink.listeners``)."""

    def listener(v: VehicleLink, msg: MAVLinkMessage, t: float) -> bool:
        return tap(v.index, msg, t)

    link.listeners.append(listener)


class Pacer(Protocol):
    clock: Clock
    stats: PacingStats
    own: OwnStallWatch

    def attach(self, link: GroundLink) -> None: ...

    def end_cycle(self, link: GroundLink, ticked: set[int]) -> None: ...

    def prime(self, link: GroundLink) -> None: ...


@dataclass
class PacingStats:
    """cycles: ended cycles. late: cycles whose work ran past the next cycle's due time
    (wall pacer). stalls: lockstep waits that timed out; partial: lockstep steps ended
    without every vehicle's marker. send_wall: wall time of each cycle's end (the
    moment its setpoints were out), for jitter figures."""

    cycles: int = 0
    late: int = 0
    stalls: int = 0
    partial: int = 0
    send_wall: list[float] = field(default_factory=list)
    keep_send_times: bool = False
    # the ground station's own stalls: (run clock when it looked again, wall s it did not)
    own_stalls: list[tuple[float, float]] = field(default_factory=list)


class OwnStallWatch:
    """Tells "a vehicle went silent" from "the ground station did not look".

    Frames are stamped when the link reads them, so a ground station that stopped
    (swapped out, suspended, a slow disk) and then drains a backlog has not lost its
    vehicles; in lockstep its clock even jumps when the bridge ran on without it. The
    watch measures the wall time between the end of one cycle and the start of the
    next (the ground station's own work) and, past ``threshold_s``, records a stall;
    ``resumed_at`` (run clock) is when it looked again: no source can be judged silent
    for longer than the ground station has been looking since.
    """

    def __init__(self, threshold_s: float, wall: Clock, clock: Clock,
                 stats: PacingStats) -> None:
        self.threshold_s = threshold_s
        self.wall = wall
        self.clock = clock
        self.stats = stats
        self.resumed_at: float | None = None
        self._left = None  # wall time the previous cycle ended
        self._stalled = 0.0

    def cycle_starts(self) -> float:
        now = self.wall.now()
        self._stalled = 0.0 if self._left is None else now - self._left
        return now

    def cycle_ends(self) -> None:
        if self._stalled > self.threshold_s:
            self.resumed_at = self.clock.now()
            self.stats.own_stalls.append((self.resumed_at, self._stalled))
            self._stalled = 0.0
        self._left = self.wall.now()


class LockstepPacer:
    """Steps the bridge once per cycle; the run's clock is the bridge's simulated time.

    step_s: the bridge's lockstep step (the control period). stall_timeout_s: wall
    time to wait for a step marker before advancing the clock without one.
    partial_grace_s: wall time the other vehicles' markers get once one arrived.
    Both are long against a step (a busy machine must not cost determinism) and
    short against the monitors' timeouts (a dead bridge still trips them at once).
    """

    def __init__(self, step_s: float, stall_timeout_s: float = 1.0,
                 partial_grace_s: float = 0.2, wall: Clock | None = None,
                 own_stall_s: float = OWN_STALL_S) -> None:
        if not step_s > 0 or not stall_timeout_s > 0 or not partial_grace_s > 0:
            raise ValueError("lockstep: step_s, stall_timeout_s and partial_grace_s must be > 0")
        self.step_s = step_s
        self.stall_timeout_s = stall_timeout_s
        self.partial_grace_s = partial_grace_s
        self.clock = ManualClock()  # the bridge's simulated time as last seen (s)
        self.wall = wall if wall is not None else WallClock()
        self.stats = PacingStats()
        self.own = OwnStallWatch(own_stall_s, self.wall, self.clock, self.stats)
        self._markers: dict[int, int] = {}  # vehicle -> newest marker (ms)
        self._last_marker_ms = -1
        self._silent: set[int] = set()

    def attach(self, link: GroundLink) -> None:
        tap_vehicle_frames(link, self._tap)

    def _tap(self, i: int, msg: MAVLinkMessage, _t: float) -> bool:
        if msg.get_type() != "COMMAND_ACK" or msg.command != LOCKSTEP_COMMAND:
            return False
        if msg.progress == STEP_MARKER_PROGRESS:
            self._markers[i] = max(self._markers.get(i, -1), int(msg.result_param2))
        return True  # lockstep ACKs are not answers to the link's commands

    def prime(self, link: GroundLink) -> None:
        """Step once before discovery where a vehicle's address is already known (an
        idle lockstep bridge sends its first heartbeat only after a second)."""
        self.end_cycle(link, set())

    def tick(self, link: GroundLink, i: int) -> None:
        """Tick vehicle i without a setpoint (outside OFFBOARD, or while aborting)."""
        v = link.vehicles[i]
        if v.sysid is None:
            return
        v.send(mavlink.MAVLink_command_long_message(v.sysid, v.compid, LOCKSTEP_COMMAND, 0,
                                                    LOCKSTEP_STEP, 0, 0, 0, 0, 0, 0))

    def end_cycle(self, link: GroundLink, ticked: set[int]) -> None:
        start = self.own.cycle_starts()
        try:
            self._step(link, ticked, start)
        finally:
            self.own.cycle_ends()

    def _step(self, link: GroundLink, ticked: set[int], start: float) -> None:
        link.send_due()  # heartbeats and commands before the ticks, none mid-step
        for i in range(len(link.vehicles)):
            if i not in ticked:
                self.tick(link, i)
        self.stats.cycles += 1
        if self.stats.keep_send_times:
            self.stats.send_wall.append(start)
        # wait for the vehicles that sent the last marker (a silent one is not waited for
        # again until it speaks: a dead link costs one grace period, not one per cycle)
        expect = {i for i in range(len(link.vehicles)) if i not in self._silent}
        first: float | None = None
        # what arrives now was sent at the end of the step the ticks asked for (its
        # samples stamped then): receive times, hence ages, on that instant
        step_end = self.clock.now() + self.step_s
        while True:
            link.receive(at=step_end)  # nothing sent mid-step (GroundLink.receive)
            now = self.wall.now()
            fresh = {i for i, m in self._markers.items() if m > self._last_marker_ms}
            if fresh and first is None:
                first = now
            if fresh and (fresh >= expect or now - first >= self.partial_grace_s):
                if len(fresh) < len(link.vehicles):
                    self.stats.partial += 1
                self._silent = set(range(len(link.vehicles))) - fresh
                self._last_marker_ms = max(self._markers[i] for i in fresh)
                self.clock.advance_to(self._last_marker_ms / 1000.0)
                return
            waited = now - start
            if not fresh and waited >= self.stall_timeout_s:
                self.stats.stalls += 1
                self.clock.advance(max(self.step_s, waited))
                return
            limit = self.partial_grace_s if fresh else self.stall_timeout_s
            link.wait_readable(min(0.005, max(limit - waited, 0.0)))


class WallPacer:
    """Cycles at ``rate_hz`` on the wall clock, pumping the link while it waits."""

    def __init__(self, rate_hz: float, clock: Clock | None = None,
                 own_stall_s: float = OWN_STALL_S) -> None:
        if not rate_hz > 0:
            raise ValueError("rate_hz: must be > 0")
        self.period = 1.0 / rate_hz
        self.clock = clock if clock is not None else WallClock()
        self.stats = PacingStats()
        self.own = OwnStallWatch(own_stall_s, self.clock, self.clock, self.stats)
        self._due: float | None = None

    def attach(self, link: GroundLink) -> None:
        return None

    def prime(self, link: GroundLink) -> None:
        return None

    def end_cycle(self, link: GroundLink, ticked: set[int]) -> None:
        now = self.own.cycle_starts()
        try:
            self._wait(link, now)
        finally:
            self.own.cycle_ends()

    def _wait(self, link: GroundLink, now: float) -> None:
        self.stats.cycles += 1
        if self.stats.keep_send_times:
            self.stats.send_wall.append(now)
        due = (now if self._due is None else self._due) + self.period
        if now > due:  # this cycle's work ran past the next one's start: do not burst
            self.stats.late += 1
            due = now
        self._due = due
        while True:
            link.poll()
            left = due - self.clock.now()
            if left <= 0.0:
                return
            link.wait_readable(left)
