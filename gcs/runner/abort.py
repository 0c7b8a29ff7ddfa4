"""The abort action, always sent to every vehicle, never waiting on one that is silent.

Actions (mission ``abort.action``): ``land`` (default: every vehicle to
AUTO.LOITER, hold ``hold_s``, then AUTO.LAND), ``hold`` (AUTO.LOITER only) and
``disarm`` (forced disarm: the vehicles fall; for a test stand). Each stage fires
its command to all vehicles before looking at any answer (commands still queued
for a vehicle are dropped first, so nothing waits behind them), then waits at most
``stage_timeout_s`` on the run's clock and on the wall clock. ``step`` is called
once per cycle by the lifecycle, so the lockstep bridge keeps stepping meanwhile.
"""

from __future__ import annotations

from dataclasses import dataclass

from gcs.clock import Clock
from gcs.link import GroundLink, PendingCommand

from .events import EventLog

ABORT_ACTIONS = ("land", "hold", "disarm")


@dataclass(frozen=True)
class AbortSettings:
    """action: one of ABORT_ACTIONS. hold_s: s in AUTO.LOITER before AUTO.LAND.
    stage_timeout_s: s, bound on each stage's wait (run clock and wall clock)."""

    action: str = "land"
    hold_s: float = 1.0
    stage_timeout_s: float = 2.5

    def __post_init__(self) -> None:
        if self.action not in ABORT_ACTIONS:
            raise ValueError(f"abort.action: expected one of {ABORT_ACTIONS}, got {self.action!r}")


def _stages(action: str) -> list[str]:
    return {"land": ["AUTO.LOITER", "AUTO.LAND"], "hold": ["AUTO.LOITER"],
            "disarm": ["DISARM"]}[action]


class AbortSequence:
    """``start(now, reason)`` then ``step(now) -> done`` every cycle."""

    def __init__(self, link: GroundLink, settings: AbortSettings, events: EventLog,
                 wall: Clock, t0: float = 0.0) -> None:
        self.link = link
        self.s = settings
        self.events = events
        self.wall = wall
        self.t0 = t0
        self.stages = _stages(settings.action)
        self.results: dict[str, list[str]] = {}
        self._stage = -1
        self._pending: list[tuple[int, PendingCommand]] = []
        self._started_at = (0.0, 0.0)
        self._hold_until: float | None = None
        self.done = False

    def start(self, now: float) -> None:
        for v in self.link.vehicles:
            v.commands.cancel_all(now)  # an OFFBOARD/ARM retry must not delay the abort
        self._next_stage(now)

    def fire_only(self, now: float) -> None:
        """Hard exit (second Ctrl-C): send every stage's first command, wait for none."""
        for v in self.link.vehicles:
            v.commands.cancel_all(now)
        self._fire(self.stages[0], now)
        self.link.poll()

    def _fire(self, what: str, now: float) -> list[tuple[int, PendingCommand]]:
        out = []
        for v in self.link.vehicles:
            if v.sysid is None:
                continue  # never discovered: nowhere to send
            if what == "DISARM":
                out.append((v.index, self.link.disarm_async(v.index, force=True)))
            else:
                out.append((v.index, self.link.set_mode_async(v.index, what)))
        return out

    def _next_stage(self, now: float) -> None:
        self._stage += 1
        if self._stage >= len(self.stages):
            self.done = True
            self.events.emit(now - self.t0, "abort_done", results=self.results)
            return
        what = self.stages[self._stage]
        self._pending = self._fire(what, now)
        self._started_at = (now, self.wall.now())
        self.events.emit(now - self.t0, "abort_command", command=what,
                         vehicles=[i for i, _ in self._pending])

    def step(self, now: float) -> bool:
        if self.done:
            return True
        if self._hold_until is not None:
            if now < self._hold_until:
                return False
            self._hold_until = None
            self._next_stage(now)
            return self.done
        t_start, w_start = self._started_at
        waited = max(now - t_start, self.wall.now() - w_start)
        if not all(p.done for _, p in self._pending) and waited < self.s.stage_timeout_s:
            return False
        what = self.stages[self._stage]
        lines = []
        for i, p in self._pending:
            if not p.done:
                self.link.vehicles[i].commands.abandon(p, now)
            lines.append(str(p.result) if p.result is not None else f"vehicle {i}: no answer")
        self.results[what] = lines
        self.events.emit(now - self.t0, "abort_result", command=what, results=lines)
        if what == "AUTO.LOITER" and self._stage + 1 < len(self.stages) and self.s.hold_s > 0:
            self._hold_until = now + self.s.hold_s
            return False
        self._next_stage(now)
        return self.done
