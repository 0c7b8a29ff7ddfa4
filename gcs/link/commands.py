"""COMMAND_LONG with MAVSDK/PX4 semantics: one command in flight per vehicle, ACK from
the target sys/comp, timeout + retries, IN_PROGRESS, duplicate-ACK guard, refusal text.

Retries resend the same command with ``confirmation`` incremented (MAVSDK does
the same). An IN_PROGRESS ACK stops the retries (the command arrived) and moves
the deadline to ``in_progress_timeout_s`` after each progress report. After a
refusal the queue keeps collecting the vehicle's STATUSTEXT for a grace period,
because PX4 sends its reason ("Arming denied: ...") around the ACK.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum

from gcs.clock import Clock

from .mav import MAVLinkMessage, mavlink
from .statustext import StatusText

MAV_RESULT_NAMES = {k: v.name.removeprefix("MAV_RESULT_")
                    for k, v in mavlink.enums["MAV_RESULT"].items()}
MAV_CMD_NAMES = {k: v.name.removeprefix("MAV_CMD_") for k, v in mavlink.enums["MAV_CMD"].items()}


@dataclass(frozen=True)
class CommandTiming:
    """Retry policy (from LinkConfig)."""

    timeout_s: float
    retries: int
    in_progress_timeout_s: float
    ack_dedupe_s: float
    statustext_grace_s: float
    report_severity_max: int = mavlink.MAV_SEVERITY_WARNING


@dataclass(frozen=True)
class CommandResult:
    """Outcome of one command. result: MAV_RESULT, or None if no ACK ever came.

    texts: every STATUSTEXT the target sent from the first send until the end of the
    grace period; ``reason`` joins the ones at WARNING severity or worse.
    """

    vehicle: str
    command: int
    result: int | None
    attempts: int
    elapsed_s: float
    texts: tuple[StatusText, ...] = ()
    progress: int | None = None
    report_severity_max: int = mavlink.MAV_SEVERITY_WARNING

    @property
    def accepted(self) -> bool:
        return self.result == mavlink.MAV_RESULT_ACCEPTED

    @property
    def command_name(self) -> str:
        return MAV_CMD_NAMES.get(self.command, str(self.command))

    @property
    def result_name(self) -> str:
        if self.result is None:
            return "NO_ACK"
        return MAV_RESULT_NAMES.get(self.result, str(self.result))

    @property
    def reason(self) -> str:
        """Why it failed, in PX4's words when PX4 gave any ('' when accepted)."""
        if self.accepted:
            return ""
        said = "; ".join(t.text for t in self.texts if t.severity <= self.report_severity_max)
        if self.result is None:
            base = f"no COMMAND_ACK after {self.attempts} attempts ({self.elapsed_s:.2f} s)"
        else:
            base = self.result_name
        return f"{base}: {said}" if said else base

    def __str__(self) -> str:
        if self.accepted:
            return f"{self.vehicle}: {self.command_name} accepted"
        return f"{self.vehicle}: {self.command_name} refused ({self.reason})"


class _State(Enum):
    QUEUED = "queued"
    SENT = "sent"
    IN_PROGRESS = "in_progress"
    GRACE = "grace"
    DONE = "done"


@dataclass
class PendingCommand:
    """A command on its way; ``done`` once ``result`` is set. Advanced by ``poll()``."""

    command: int
    target_system: int
    target_component: int
    params: tuple[float, ...]
    state: _State = _State.QUEUED
    attempts: int = 0
    first_sent_at: float | None = None
    deadline: float = 0.0
    ack_result: int | None = None
    progress: int | None = None
    texts: list[StatusText] = field(default_factory=list)
    result: CommandResult | None = None
    submitted_at: float = 0.0
    queue: CommandQueue | None = field(default=None, repr=False)

    @property
    def done(self) -> bool:
        return self.result is not None

    def message(self) -> MAVLinkMessage:
        p = list(self.params) + [0.0] * (7 - len(self.params))
        return mavlink.MAVLink_command_long_message(
            self.target_system, self.target_component, self.command,
            max(self.attempts - 1, 0) % 256, *p)


class CommandQueue:
    """Per-vehicle command sender. ``tick`` drives timeouts; ``on_ack``/``on_text`` feed it."""

    def __init__(self, vehicle: str, own_sysid: int, own_compid: int,
                 timing: CommandTiming, send: Callable[[MAVLinkMessage], bool],
                 wall: Clock) -> None:
        self.vehicle = vehicle
        self._own = (own_sysid, own_compid)
        self._t = timing
        self._send = send
        self._queue: deque[PendingCommand] = deque()
        self._active: PendingCommand | None = None
        # Timed on the link's clock, so that a lockstep run takes the same steps whatever
        # the machine's speed; on the wall only while that clock stands still (a blocking
        # helper waiting in lockstep, where duplicates still follow within milliseconds).
        self._wall = wall
        self._last_done: dict[int, tuple[float, float]] = {}  # command -> (link, wall)
        self.stray_acks = 0

    def submit(self, now: float, command: int, target_system: int, target_component: int,
               params: tuple[float, ...]) -> PendingCommand:
        if len(params) > 7:
            raise ValueError(f"params: COMMAND_LONG has 7 parameters, got {len(params)}")
        pc = PendingCommand(command, target_system, target_component, tuple(map(float, params)),
                            submitted_at=now, queue=self)
        self._queue.append(pc)
        self.tick(now)
        return pc

    @property
    def busy(self) -> bool:
        return self._active is not None or bool(self._queue)

    def _transmit(self, pc: PendingCommand, now: float) -> None:
        pc.attempts += 1
        if pc.first_sent_at is None:
            pc.first_sent_at = now
        pc.deadline = now + self._t.timeout_s
        self._send(pc.message())

    def _finish(self, pc: PendingCommand, now: float) -> None:
        start = pc.first_sent_at if pc.first_sent_at is not None else pc.submitted_at
        pc.result = CommandResult(self.vehicle, pc.command, pc.ack_result, pc.attempts,
                                  now - start, tuple(pc.texts), pc.progress,
                                  self._t.report_severity_max)
        pc.state = _State.DONE
        self._last_done[pc.command] = (now, self._wall.now())
        if pc is self._active:
            self._active = None

    def tick(self, now: float) -> None:
        pc = self._active
        if pc is not None and now >= pc.deadline:
            if pc.state is _State.SENT and pc.attempts <= self._t.retries:
                self._transmit(pc, now)
            else:  # no ACK after the retries, progress stopped, or grace over
                self._finish(pc, now)
        if self._active is None and self._queue:
            nxt = self._queue[0]
            last = self._last_done.get(nxt.command)
            # a duplicate ACK of the previous identical command must not answer this one
            if last is not None and not self._dedupe_over(last, now):
                return
            self._queue.popleft()
            self._active = nxt
            nxt.state = _State.SENT
            self._transmit(nxt, now)

    def _dedupe_over(self, done_at: tuple[float, float], now: float) -> bool:
        link_t, wall_t = done_at
        if now > link_t:
            return now >= link_t + self._t.ack_dedupe_s
        return self._wall.now() >= wall_t + self._t.ack_dedupe_s

    def on_ack(self, msg: MAVLinkMessage, now: float) -> None:
        pc = self._active
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        to_us = (msg.target_system in (0, self._own[0])
                 and msg.target_component in (0, self._own[1]))
        if (pc is None or pc.state not in (_State.SENT, _State.IN_PROGRESS)
                or msg.command != pc.command or src != (pc.target_system, pc.target_component)
                or not to_us):
            self.stray_acks += 1
            return
        if msg.result == mavlink.MAV_RESULT_IN_PROGRESS:
            pc.state = _State.IN_PROGRESS
            pc.progress = msg.progress
            pc.deadline = now + self._t.in_progress_timeout_s
            return
        pc.ack_result = msg.result
        if msg.result == mavlink.MAV_RESULT_ACCEPTED or self._t.statustext_grace_s <= 0.0:
            self._finish(pc, now)  # the next queued command goes out at the next tick
        else:
            pc.state = _State.GRACE
            pc.deadline = now + self._t.statustext_grace_s

    def on_text(self, text: StatusText) -> None:
        pc = self._active
        if pc is not None and pc.first_sent_at is not None and text.t >= pc.first_sent_at:
            pc.texts.append(text)

    def abandon(self, pc: PendingCommand, now: float) -> None:
        """Give up on one command (a caller's wall-time guard ran out): finish it unanswered."""
        if pc.done:
            return
        if pc is self._active:
            self._finish(pc, now)
        else:
            self._queue.remove(pc)
            self._finish(pc, now)

    def cancel_all(self, now: float) -> None:
        """Finish everything pending as unanswered (used on close)."""
        if self._active is not None:
            self._finish(self._active, now)
        while self._queue:
            pc = self._queue.popleft()
            self._finish(pc, now)
