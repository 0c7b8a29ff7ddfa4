"""Ctrl-C as a flag read between cycles, for the loops of ``sim`` and ``fly``.

Raised at any bytecode, a KeyboardInterrupt can land inside a compiled kernel's
call, which then fails as a SystemError and loses the partial run; so the first
Ctrl-C only sets ``pressed`` (and calls ``on_press``: fly's operator abort), and
the loop stops at its next cycle. A second Ctrl-C raises KeyboardInterrupt at once
(fly has sent its abort by then). Installed from the main thread only (signal
handlers live there); elsewhere it does nothing.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable
from typing import Any


class CtrlC:
    def __init__(self, on_press: Callable[[], None] | None = None) -> None:
        self.on_press = on_press
        self.pressed = False
        self._previous: Any = None

    def __enter__(self) -> CtrlC:
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def _handle(self, _sig: int, _frame: Any) -> None:
        if self.pressed:
            raise KeyboardInterrupt
        self.pressed = True
        if self.on_press is not None:
            self.on_press()

    def __exit__(self, *_exc: object) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
