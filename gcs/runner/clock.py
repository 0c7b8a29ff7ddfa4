"""Clocks: the one place wall time is read (logic takes a clock object)."""

from __future__ import annotations

import time
from typing import Protocol


class Clock(Protocol):
    def now(self) -> float: ...


class WallClock:
    """Monotonic wall time in seconds (for wall_seconds and real-time pacing)."""

    def now(self) -> float:
        return time.perf_counter()


class ManualClock:
    """A clock that moves only when told (tests, lockstep)."""

    def __init__(self, start: float = 0.0) -> None:
        self._t = start

    def now(self) -> float:
        return self._t

    def advance(self, dt: float) -> None:
        self._t += dt
