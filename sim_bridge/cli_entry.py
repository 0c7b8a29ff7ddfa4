"""``cooplift bridge MISSION [--realtime|--lockstep]``: the bridge half of the command.

``gcs/app/cli.py`` reads the mission, builds the bridge's configuration, physics,
rate loops and initial state, and calls ``bridge_command``. Exit codes: 0 when
stopped by Ctrl-C or SIGTERM, 3 when a UDP port cannot be bound.
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable, Sequence

from .autopilot.rate_loop import RateLoopParams
from .bridge import LOCKSTEP, REALTIME, run_bridge
from .physics import PhysicsParams
from .runtime.config import BridgeConfig

EXIT_OK = 0
EXIT_PORT_IN_USE = 3


def _sigterm_as_interrupt(_signum: int, _frame: object) -> None:
    raise KeyboardInterrupt


def bridge_command(config: BridgeConfig, physics: PhysicsParams,
                   rate_loops: Sequence[RateLoopParams], initial_state: object,
                   realtime: bool = False, out: Callable[[str], object] = print) -> int:
    """Run until Ctrl-C; prints the endpoints first. Returns the exit code."""
    mode = REALTIME if realtime else LOCKSTEP
    try:
        previous = signal.signal(signal.SIGTERM, _sigterm_as_interrupt)
    except ValueError:  # not the main thread: Ctrl-C handling is the caller's
        previous = None
    try:
        run_bridge(config, physics, rate_loops, initial_state, mode,
                   on_ready=lambda text: out(text + "\nCtrl-C stops the bridge."))
    except OSError as exc:
        print(f"cooplift bridge: {exc}", file=sys.stderr)
        return EXIT_PORT_IN_USE
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    out("cooplift bridge: stopped")
    return EXIT_OK
