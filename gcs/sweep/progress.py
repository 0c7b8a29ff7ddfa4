"""The sweep's progress bar (rich): runs done, failed, elapsed and ETA, on stderr."""

from __future__ import annotations

import sys
from typing import Any


class SweepProgress:
    """``with SweepProgress(total, enabled) as bar: bar.advance(row)``; does nothing
    when not enabled (not a TTY, or --quiet)."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = total
        self.enabled = enabled and total > 0
        self.failed = 0
        self._bar: Any = None
        self._task: Any = None

    def __enter__(self) -> SweepProgress:
        if self.enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                                 TextColumn("runs, {task.fields[failed]} failed"),
                                 TimeElapsedColumn(), TextColumn("ETA"),
                                 TimeRemainingColumn(), console=Console(file=sys.stderr),
                                 transient=False)
            self._bar.start()
            self._task = self._bar.add_task("sweep", total=self.total, failed=0)
        return self

    def advance(self, row: dict[str, Any]) -> None:
        if not row.get("success"):
            self.failed += 1
        if self._bar is not None:
            self._bar.update(self._task, advance=1, failed=self.failed)

    def __exit__(self, *_exc: object) -> None:
        if self._bar is not None:
            self._bar.stop()
