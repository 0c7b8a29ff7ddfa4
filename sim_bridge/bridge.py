"""The simulation bridge: emulated PX4 autopilots and the load tracker on UDP.

``run_bridge(...)`` blocks (Ctrl-C stops it cleanly); ``Bridge`` runs the same in
a background thread for an embedding process (``cooplift fly`` without
``--connect``). In a process of its own it is ``cooplift bridge`` (``gcs.app.fly``'s
``BridgeProcess`` starts one for ``fly --bridge-process``).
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

__all__ = ["LOCKSTEP", "REALTIME", "AutopilotConfig", "Bridge", "BridgeConfig",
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
