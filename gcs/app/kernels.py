"""Compile (first run) or load (cached) every Numba kernel a run uses, before it starts.

Numba compiles a kernel at its first call and caches it beside its source
(``cache=True``). On a fresh clone the paper circle's ground station and plant are
about a hundred compilations, tens of seconds on two cores; paid inside a flight,
that is a ground station that stops looking at its links while the vehicles' clocks
run (the first ``make demo`` aborted on "heartbeat lost"). So every command warms
its kernels up front, before any link opens or any clock starts, by running its own
code for two cycles on the mission's nominal start: the same functions with the
same argument types as the run, so that nothing compiles afterwards
(``tests/runner/test_kernels.py`` holds every command to that).

The controller's side (``warm_controller``) imports nothing of ``sim_bridge``:
flying real vehicles warms only what the ground station runs.
"""

from __future__ import annotations

import copy
import pickle
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numba.core import event

from gcs.link.snapshot import Measurements
from gcs.runner.cycle import ControlCycle, NominalReference

WARM_CYCLES = 2  # the second cycle takes the paths that need a previous command


@dataclass
class CompileCount:
    """Numba compilations seen inside ``counting_compiles`` (cache loads are not)."""

    functions: int = 0
    wall_s: float = 0.0  # the whole preparation (compiling and loading), set by ``prepare``


class _CompileListener(event.Listener):
    def __init__(self, count: CompileCount, on_first: Callable[[], None] | None) -> None:
        self.count = count
        self.on_first = on_first

    def on_start(self, ev: event.Event) -> None:
        if self.count.functions == 0 and self.on_first is not None:
            self.on_first()
        self.count.functions += 1

    def on_end(self, ev: event.Event) -> None:
        return None


@contextmanager
def counting_compiles(on_first: Callable[[], None] | None = None) -> Iterator[CompileCount]:
    """Count the Numba compilations (not cache loads) of the block; ``on_first`` runs
    when the first one starts."""
    count = CompileCount()
    listener = _CompileListener(count, on_first)
    event.register("numba:compile", listener)
    try:
        yield count
    finally:
        event.unregister("numba:compile", listener)


def nominal_measurement(t: float, trajectory: Any, flat_model: Any, n: int,
                        has_load: bool) -> Measurements:
    """The mission's nominal state at ``t``: load (or vehicles) on the reference, vehicles
    at their nominal positions (eq. 1 on the flat map), level, at rest in rotation."""
    jet = np.asarray(trajectory.jet(t), dtype=float)
    x_ld, v_ld = jet[0].copy(), jet[1].copy()
    if has_load:
        x_Q = NominalReference(flat_model).quad_positions(jet)
    else:
        x_Q = np.tile(x_ld, (n, 1))
    quat = np.tile(np.array([1.0, 0.0, 0.0, 0.0]), (n, 1))
    return Measurements(t=t, x_Q=np.ascontiguousarray(x_Q), v_Q=np.tile(v_ld, (n, 1)),
                       quat=quat, omega=np.zeros((n, 3)),
                       x_l=x_ld if has_load else None, v_l=v_ld if has_load else None)


def warm_controller(make_cycle: Callable[[], ControlCycle], trajectory: Any, flat_model: Any,
                    n: int, has_load: bool, period_s: float) -> None:
    """Run a fresh control cycle (controller, latency prediction, logging maths) on the
    nominal state; ``make_cycle`` must not share state with the run's. A ground-to-ground
    controller (one with a ``plan``) is run from the start and from its carry's start
    too: the cooperative law first flies there, and must not compile in flight."""
    cycle = make_cycle()
    plan = getattr(cycle.controller, "plan", None)
    for t0 in [0.0] if plan is None else [0.0, plan.starts["carry"]]:
        for k in range(WARM_CYCLES):
            cycle.step(nominal_measurement(t0 + k * period_s, trajectory, flat_model, n,
                                           has_load))


def warm_plant(physics: Any, rate_loops: Sequence[Any], initial_state: Any,
               ideal_thrust: bool = False) -> None:
    """Step a throw-away plant through every entry the simulator and the bridge call."""
    from sim_bridge.physics import NonFiniteStateError
    from sim_bridge.plant import Plant

    plant = Plant(physics, list(rate_loops), copy.deepcopy(initial_state))
    n = plant.n
    try:
        if ideal_thrust:
            for i in range(n):
                plant.set_thrust_vector(i, np.array([0.0, 0.0, -1.0]))
        else:
            for i in range(n):  # the bridge's per-vehicle path, then sim's batched one
                plant.set_rate_setpoint(i, np.zeros(3), 0.5)
            plant.set_rate_setpoints(np.zeros((n, 3)), np.full(n, 0.5))
        for _ in range(WARM_CYCLES):
            plant.advance(1)
            plant.snapshot()
        plant.accelerations()
    except NonFiniteStateError:
        pass  # a throw-away state: what mattered was compiling on the way


def plant_cache_is_cold() -> bool:
    """Whether the plant's main kernel has no cache index yet (a fresh clone). Reads
    Numba's cache layout; where that is not as expected, answers False (no child)."""
    from sim_bridge import plant

    try:
        return not Path(plant._advance._cache._cache_file._index_path).exists()
    except AttributeError:
        return False


def plant_compiles(physics: Any, rate_loops: Sequence[Any], initial_state: Any,
                   ideal_thrust: bool = False) -> int:
    """``warm_plant``, returning how many kernels it compiled (run in a child process)."""
    with counting_compiles() as count:
        warm_plant(physics, rate_loops, initial_state, ideal_thrust)
    return count.functions


class _PlantChild:
    """``plant_compiles`` in a fresh interpreter (``python -c``, arguments pickled on its
    stdin): unlike multiprocessing's spawn, it does not re-import the caller's
    ``__main__``, so a user's script without a main guard works too."""

    CODE = ("import pickle, sys; from gcs.app.kernels import plant_compiles; "
            "print(plant_compiles(*pickle.load(sys.stdin.buffer)))")

    def __init__(self, args: tuple[Any, ...]) -> None:
        self.proc = subprocess.Popen([sys.executable, "-c", self.CODE], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        assert self.proc.stdin is not None
        self.proc.stdin.write(pickle.dumps(args))
        self.proc.stdin.close()

    def result(self) -> int:
        """Kernels the child compiled (0 if it failed: they then compile here)."""
        assert self.proc.stdout is not None
        out = self.proc.stdout.read()
        self.proc.wait()
        try:
            return int(out.decode().strip().splitlines()[-1]) if self.proc.returncode == 0 else 0
        except (ValueError, IndexError):
            return 0


class _Announcer:
    """Says once per process that kernels are compiling, at the first compilation of a
    command (the preflight's flat maps compile before ``prepare`` runs), and once that
    they are ready."""

    def __init__(self) -> None:
        self.since: float | None = None
        self.done = False

    def __call__(self) -> None:
        if self.since is None:
            self.since = time.perf_counter()
            print("cooplift: compiling the Numba kernels (first run only; cached "
                  "afterwards) ...", file=sys.stderr, flush=True)

    def ready(self, label: str, compiled: int) -> None:
        if self.since is not None and not self.done:
            self.done = True
            print(f"cooplift: kernels {label} ready, {time.perf_counter() - self.since:.1f} s "
                  f"after compiling started ({compiled} compiled by the preparation)",
                  file=sys.stderr, flush=True)


ANNOUNCE = _Announcer()


@contextmanager
def announcing() -> Iterator[None]:
    """Around a whole command (``gcs.app.cli.main``): its first compilation is announced."""
    with counting_compiles(on_first=ANNOUNCE):
        yield


def prepare(label: str, warmers: Sequence[Callable[[], None]],
            plant_beside: tuple[Any, ...] | None = None) -> CompileCount:
    """Run the warmers, announcing a compilation (``ANNOUNCE``) if one happens.

    ``plant_beside``: ``warm_plant``'s arguments. On a cold cache the plant's kernels
    then compile in a child process while the warmers run here (Numba compiles under
    one lock per process: two processes use both cores), and load here afterwards;
    on a warm cache they just load here (a child would cost more than it saves).
    """
    start = time.perf_counter()
    warmers = list(warmers)
    beside = plant_beside is not None and plant_cache_is_cold()
    if plant_beside is not None and not beside:
        warmers.append(lambda: warm_plant(*plant_beside))
    child_compiled = 0
    with counting_compiles(on_first=ANNOUNCE) as count:
        if beside:
            ANNOUNCE()
            child = _PlantChild(plant_beside)
            for warm in warmers:
                warm()
            child_compiled = child.result()
            warm_plant(*plant_beside)  # loads what the child cached
        else:
            for warm in warmers:
                warm()
    count.functions += child_compiled
    count.wall_s = time.perf_counter() - start
    ANNOUNCE.ready(label, count.functions)
    return count
