"""The simulation bridge: emulated PX4 autopilots and the load tracker on UDP.

``run_bridge(...)`` blocks (Ctrl-C stops it cleanly); ``Bridge`` runs the same in
a background thread for an embedding process (``cooplift fly`` without
``--connect``), ``BridgeProcess`` in a child process (its own core and GIL).
See ``docs/bridge.md`` for ports, behaviour and the lockstep protocol.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from typing import Any

from .autopilot.config import AutopilotConfig
from .autopilot.modes import Mode
from .autopilot.rate_loop import RateLoopParams
from .physics import PhysicsParams
from .runtime.config import BridgeConfig, LockstepConfig, MocapConfig, default_bridge_config
from .runtime.loop import LOCKSTEP, REALTIME, BridgeRuntime

__all__ = ["LOCKSTEP", "REALTIME", "AutopilotConfig", "Bridge", "BridgeConfig", "BridgeProcess",
           "LockstepConfig", "MocapConfig", "Mode", "default_bridge_config", "run_bridge"]


class Bridge:
    """An embedded bridge: ``start()`` binds the ports and returns; ``stop()`` joins."""

    def __init__(self, config: BridgeConfig, physics: PhysicsParams,
                 rate_loops: Sequence[RateLoopParams], initial_state: object,
                 clock_mode: str = LOCKSTEP) -> None:
        self.runtime = BridgeRuntime(config, physics, rate_loops, initial_state, clock_mode)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.error: BaseException | None = None

    @property
    def engine(self):
        return self.runtime.engine

    def describe(self) -> str:
        return self.runtime.describe()

    def start(self) -> Bridge:
        self.runtime.open()
        self._thread = threading.Thread(target=self._run, name="cooplift-bridge", daemon=True)
        self._thread.start()
        return self

    def _run(self) -> None:
        try:
            self.runtime.run(self._stop)
        except BaseException as exc:  # reported by stop(); the thread must not die silently
            self.error = exc
        finally:
            self.runtime.close()

    def stop(self, timeout: float = 5.0) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None
        if self.error is not None:
            raise RuntimeError(f"bridge: the loop failed: {self.error!r}") from self.error

    def __enter__(self) -> Bridge:
        return self.start()

    def __exit__(self, *_exc: object) -> None:
        self.stop()


def run_bridge(config: BridgeConfig, physics: PhysicsParams, rate_loops: Sequence[RateLoopParams],
               initial_state: object, clock_mode: str = LOCKSTEP,
               on_ready: Callable[[str], object] = print) -> None:
    """Run the bridge in this thread until Ctrl-C (KeyboardInterrupt) or SIGTERM."""
    runtime = BridgeRuntime(config, physics, rate_loops, initial_state, clock_mode)
    runtime.open()
    stop = threading.Event()
    try:
        on_ready(runtime.describe())
        runtime.run(stop)
    except KeyboardInterrupt:
        pass
    finally:
        runtime.close()


def opened_in_child(open_: Callable[[], object], conn: Any) -> bool:
    """Open a bridge in a spawned child: an OSError (a port taken...) goes to the parent
    as ``("error", text)`` on ``conn`` and reads False (the child then ends)."""
    try:
        open_()
    except OSError as exc:
        conn.send(("error", str(exc)))
        return False
    return True


def _process_main(args: tuple, clock_mode: str, stop, conn) -> None:
    runtime = BridgeRuntime(*args, clock_mode=clock_mode)
    if not opened_in_child(runtime.open, conn):
        return
    conn.send(("ready", runtime.describe()))
    flag = threading.Event()
    threading.Thread(target=lambda: (stop.wait(), flag.set()), daemon=True).start()
    try:
        runtime.run(flag)
    except KeyboardInterrupt:
        pass
    finally:
        runtime.close()


class BridgeProcess:
    """The bridge in its own process (a second core for the physics and the
    autopilots, no GIL shared with the ground station). Same start/stop as Bridge;
    the engine is not reachable from here."""

    def __init__(self, config: BridgeConfig, physics: PhysicsParams,
                 rate_loops: Sequence[RateLoopParams], initial_state: object,
                 clock_mode: str = LOCKSTEP, start_timeout: float = 60.0) -> None:
        import multiprocessing as mp

        self._ctx = mp.get_context("spawn")  # no fork of a ground station's threads
        self._args = (config, physics, list(rate_loops), initial_state)
        self._mode = clock_mode
        self._timeout = start_timeout
        self._stop = self._ctx.Event()
        self._proc = None
        self.endpoints = ""

    def start(self) -> BridgeProcess:
        parent, child = self._ctx.Pipe()
        self._proc = self._ctx.Process(target=_process_main, name="cooplift-bridge",
                                       args=(self._args, self._mode, self._stop, child),
                                       daemon=True)
        self._proc.start()
        if not parent.poll(self._timeout):
            self.stop()
            raise RuntimeError("bridge: the bridge process did not start")
        kind, text = parent.recv()
        if kind == "error":
            self._proc.join(5)
            raise OSError(text)
        self.endpoints = text
        return self

    def describe(self) -> str:
        return self.endpoints

    def stop(self, timeout: float = 5.0) -> None:
        self._stop.set()
        if self._proc is not None:
            self._proc.join(timeout)
            if self._proc.is_alive():
                self._proc.terminate()
                self._proc.join(timeout)
            self._proc = None

    def __enter__(self) -> BridgeProcess:
        return self.start()

    def __exit__(self, *_exc: object) -> None:
        self.stop()
