"""The terminal side of ``cooplift fly``: a rich progress bar and the closing summary."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table


class ProgressBar:
    """``update(tau, total)`` from the flight loop; drawn only on a terminal."""

    def __init__(self, enabled: bool, title: str) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.title = title
        self._bar: Progress | None = None
        self._task: Any = None

    def update(self, tau: float, total: float) -> None:
        if not self.enabled:
            return
        if self._bar is None:
            self._bar = Progress(TextColumn(self.title), BarColumn(),
                                 TextColumn("{task.completed:.1f}/{task.total:.1f} s"),
                                 TimeRemainingColumn(), transient=True,
                                 console=Console(stderr=True))
            self._bar.start()
            self._task = self._bar.add_task(self.title, total=total)
        self._bar.update(self._task, completed=min(tau, total), total=total)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None

    @property
    def callback(self) -> Callable[[float, float], None]:
        return self.update


def _fmt(v: Any, unit: str = "", digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}f}{unit}"
    return f"{v}{unit}"


def print_summary(metrics: dict[str, Any], out_dir: Any, console: Console | None = None) -> None:
    """The mission's result in a few lines: outcome first, then the figures."""
    console = console or Console()
    ok = metrics.get("completed")
    head = ("[bold green]completed[/]" if ok else
            f"[bold red]aborted[/]: {metrics.get('abort_reason')}")
    console.print(f"[bold]{metrics['mission']}[/] ({metrics['controller']}) over MAVLink: {head}")
    t = Table(show_header=False, box=None, pad_edge=False)
    rows = [
        ("mission time flown", _fmt(metrics.get("sim_seconds"), " s", 2)),
        ("wall time", _fmt(metrics.get("wall_seconds"), " s", 2)),
        ("final load error", _fmt(metrics.get("final_load_error_m"), " m")),
        ("mean load error (2nd half)", _fmt(metrics.get("mean_load_error_m"), " m")),
        ("max thrust", _fmt(metrics.get("max_thrust_n"), " N", 2)),
        ("max tilt", _fmt(metrics.get("max_tilt_deg"), " deg", 1)),
        ("setpoints sent", _fmt(metrics.get("setpoints_sent"))),
        ("telemetry gaps", _fmt(metrics.get("telemetry_gaps"))),
        ("last phase", _fmt(metrics.get("phase"))),
        ("results", str(out_dir)),
    ]
    for k, v in rows:
        t.add_row(k, v)
    console.print(t)
