"""The ground station's clocks, the one place it reads time (logic takes a clock object
and never calls ``time`` itself).

``WallClock``: monotonic seconds, the run's clock against real vehicles and the bound of
every blocking wait. ``UnixClock``: calendar seconds, for tlog stamps and signing
timestamps only. ``ManualClock``: moves only when told, the lockstep pacer's clock (set
from the bridge's step markers) and the clock of tests and replays.
(``sim_bridge`` keeps its own clocks: it shares no code with the ground station.)"""

from __future__ import annotations

import time
from typing import Protocol


class Clock(Protocol):
    """Anything with ``now() -> seconds`` (monotonic within one run)."""

    def now(self) -> float: ...


class WallClock:
    """Monotonic wall time in seconds (the default outside lockstep)."""

    def now(self) -> float:
        return time.monotonic()


class UnixClock:
    """Unix time in seconds: only for tlog stamps and signing timestamps, which
    the MAVLink tools expect in calendar time."""

    def now(self) -> float:
        return time.time()


class ManualClock:
    """A clock that moves only when told to (tests, replay)."""

    def __init__(self, start: float = 0.0) -> None:
        self._t = float(start)

    def now(self) -> float:
        return self._t

    def advance(self, dt: float) -> None:
        if dt < 0.0:
            raise ValueError(f"dt: must be >= 0, got {dt!r}")
        self._t += dt

    def advance_to(self, t: float) -> None:
        """Move to ``t`` if it is later (a step marker that arrived late changes nothing)."""
        if t > self._t:
            self._t = float(t)

    def set(self, t: float) -> None:
        if t < self._t:
            raise ValueError(f"t: clock cannot go back ({t!r} < {self._t!r})")
        self._t = float(t)
