"""The bridge's clocks: simulated time is an integer count of physics steps.

``StepClock`` maps it to the wall clock (real time, or a multiple of it).
``ElapsedClock`` is monotonic seconds since construction (the fault proxies' clock;
``Clock`` is what they accept, so tests drive them on simulated time).
``LockstepGate`` lets it advance one step period at a time, only once every
gated vehicle has been ticked by the ground station (``docs/bridge.md``).
The time source is injectable so tests can drive both without sleeping.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Protocol


class Clock(Protocol):
    def now(self) -> float: ...


class ElapsedClock:
    """Monotonic seconds since construction."""

    def __init__(self) -> None:
        self._origin = time.monotonic()

    def now(self) -> float:
        return time.monotonic() - self._origin


class StepClock:
    def __init__(self, dt: float, rate: float = 1.0,
                 time_source: Callable[[], float] = time.monotonic) -> None:
        if not dt > 0 or not rate > 0:
            raise ValueError("clock: dt and rate must be > 0")
        self.dt = dt
        self.rate = rate
        self.time_source = time_source
        self.wall0 = time_source()

    def start(self, k0: int = 0) -> None:
        """Step ``k0`` is now."""
        self.wall0 = self.time_source() - k0 * self.dt / self.rate

    def now(self) -> float:
        return self.time_source()

    def step_now(self) -> int:
        return int(math.floor((self.time_source() - self.wall0) * self.rate / self.dt + 1e-9))

    def wall_of(self, k: float) -> float:
        return self.wall0 + k * self.dt / self.rate


class LockstepGate:
    """Which gated vehicles have ticked since the last step."""

    def __init__(self, n: int, step_k: int) -> None:
        if step_k < 1:
            raise ValueError("lockstep.step_s: must be at least one physics step")
        self.step_k = step_k
        self.gated = set(range(n))
        self.ticked: set[int] = set()
        self.tick_source: dict[int, tuple[int, int]] = {}

    def tick(self, i: int, source: tuple[int, int]) -> None:
        if i in self.gated:
            self.ticked.add(i)
            self.tick_source[i] = source

    def ready(self) -> bool:
        return bool(self.gated) and self.ticked >= self.gated

    def consume(self) -> list[tuple[int, tuple[int, int]]]:
        """Clear the ticks; returns (vehicle, tick source) to notify of the step."""
        done = [(i, self.tick_source[i]) for i in sorted(self.gated)]
        self.ticked.clear()
        return done

    def set_gated(self, i: int, gated: bool) -> None:
        if gated:
            self.gated.add(i)
        else:
            self.gated.discard(i)
            self.ticked.discard(i)
