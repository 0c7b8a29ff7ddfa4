"""Feeding a ``RunModel``: from a running flight's growing files (``LiveSource``)
or from a past run's directory at a chosen pace (``ReplaySource``).

Files of a run directory (``cooplift sim|fly --out DIR``): timeseries.csv,
events.jsonl, flight.tlog, metrics.json; the launcher adds stdout.txt/stderr.txt.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gcs.clock import Clock, UnixClock
from gcs.exit_codes import MEANING as EXIT_MEANING
from gcs.view.timeline import Timeline

from .followers import CsvFollower, JsonlFollower, TlogFollower, TlogRecord
from .model import RunModel, event_time, shown_column
from .process import FlightProcess
from .tails import LineTail

TIMESERIES, EVENTS, TLOG, METRICS = "timeseries.csv", "events.jsonl", "flight.tlog", "metrics.json"
RUN_FILES = (TIMESERIES, EVENTS, TLOG, METRICS)
_TENSION_COL = re.compile(r"^T_(\d+)$")
# The lifecycle's last phase (gcs.runner.lifecycle.Phase.DONE): only outputs follow.
FINAL_PHASES = ("DONE",)


def read_metrics(run_dir: Path) -> dict[str, Any] | None:
    try:
        data = json.loads((run_dir / METRICS).read_text(encoding="utf-8"))
    except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):
        return None
    return data if isinstance(data, dict) else None


def is_run_dir(path: Path) -> bool:
    return path.is_dir() and any((path / f).exists() for f in RUN_FILES)


def past_runs(root: Path) -> list[Path]:
    """Run directories under ``root`` (itself, or one/two levels down), newest first."""
    if not root.is_dir():
        return []
    found = {p for p in [root, *root.glob("*"), *root.glob("*/*")] if is_run_dir(p)}
    return sorted(found, key=lambda p: p.stat().st_mtime, reverse=True)


def plot_files(run_dir: Path) -> list[Path]:
    return sorted(run_dir.glob("*.png")) if run_dir.is_dir() else []


PROGRESS_PREFIXES = ("cooplift: compiling", "cooplift: kernels")


class LiveSource:
    """Follows a running flight; ``poll()`` returns True when something changed."""

    def __init__(self, model: RunModel, process: FlightProcess,
                 unix_clock: Clock | None = None) -> None:
        self.model = model
        self.process = process
        out = process.request.out_dir
        self.out_dir = out
        self.unix_clock = unix_clock or UnixClock()
        self._csv = CsvFollower(out / TIMESERIES, shown_column)
        self._events = JsonlFollower(out / EVENTS)
        self._tlog = TlogFollower(out / TLOG)
        # the child's own progress lines before its links open (compiling the kernels on
        # a first run): shown in the event log, not only after a failure
        self._stderr = LineTail(process.stderr_path)
        self.finished = False

    def now(self) -> float:
        return self.unix_clock.now()

    def _drain(self) -> bool:
        changed = False
        for row in self._csv.poll():
            self.model.add_row(row)
            changed = True
        for obj in self._events.poll():
            self.model.add_event(obj)
            changed = True
        for rec in self._tlog.poll():
            self.model.add_record(rec)
            changed = True
        for line in self._stderr.lines():
            if line.startswith(PROGRESS_PREFIXES):
                self.model.log(line.strip())
                changed = True
        return changed

    def poll(self) -> bool:
        if self.finished:
            return False
        code = self.process.poll()
        changed = self._drain()
        if changed:
            self.process.note_progress()
        if self.model.phase in FINAL_PHASES:
            self.process.note_finishing()
        if code is not None:
            self._drain()
            self.finished = True
            self.model.exit_code = code
            self.model.metrics = read_metrics(self.out_dir)
            meaning = EXIT_MEANING.get(code, f"killed by signal {-code}" if code < 0
                                       else "failed")
            if self.process.abort_started is not None and code != 0:
                meaning = "aborted by the operator" + (
                    f" (after {', '.join(self.process.signals_sent)})"
                    if len(self.process.signals_sent) > 1 else "")
            self.model.log(f"process exited with code {code}: {meaning}")
            if code != 0:
                for line in self.process.stderr_tail():
                    self.model.log(line)
            changed = True
        return changed


@dataclass(frozen=True)
class ReplaySettings:
    speed: float = 1.0  # replayed seconds per wall second
    speeds: tuple[float, ...] = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0)


def run_shape(run_dir: Path) -> tuple[int, float]:
    """(vehicles, last t) of a past run from its time series (0, 0 when absent)."""
    rows = CsvFollower(run_dir / TIMESERIES)
    data = rows.poll()
    n = sum(1 for c in rows.header if _TENSION_COL.match(c))
    last = data[-1].get("t", 0.0) if data else 0.0
    return n, (last if math.isfinite(last) else 0.0)


class ReplaySource:
    """A past run replayed: rows, events and MAVLink frames are released into the
    model as the replay clock (run time, ``Timeline``) passes their time."""

    def __init__(self, model: RunModel, run_dir: Path, clock: Clock,
                 settings: ReplaySettings | None = None) -> None:
        self.model = model
        self.run_dir = run_dir
        self.clock = clock
        self.settings = settings or ReplaySettings()
        self.speed = self.settings.speed
        self._rows = CsvFollower(run_dir / TIMESERIES).poll()
        self._events = JsonlFollower(run_dir / EVENTS).poll()
        self._frames: list[TlogRecord] = TlogFollower(run_dir / TLOG).poll()
        frames = self._frames
        self.timeline = Timeline.of(
            [t for t in (event_time(e) for e in self._events) if t is not None],
            next((event_time(e) for e in self._events if e.get("event") == "engaged"), None),
            (frames[0].unix_time, frames[-1].unix_time) if frames else None)
        self._i = self._j = self._k = 0
        ends = [self._row_time(self._rows[-1])] if self._rows else []
        ends += [t for t in (event_time(e) for e in self._events) if t is not None]
        ends += [self.timeline.tlog_time(self._frames[-1].unix_time)] if self._frames else []
        starts = [self._row_time(self._rows[0])] if self._rows else []
        self.cursor = min(starts + [0.0])
        self.end = max(ends + [self.cursor])
        self.paused = False
        self._last_wall = clock.now()
        self.finished = False

    def _row_time(self, row: dict[str, float]) -> float:
        return row.get("t", 0.0) + self.timeline.row_offset

    def now(self) -> float:
        """The Unix time of the replay cursor (for the link ages)."""
        return self.timeline.unix_time(self.cursor)

    def toggle_pause(self) -> None:
        self.paused = not self.paused

    def change_speed(self, step: int) -> None:
        speeds = self.settings.speeds
        i = min(range(len(speeds)), key=lambda k: abs(speeds[k] - self.speed))
        self.speed = speeds[max(0, min(len(speeds) - 1, i + step))]

    def poll(self) -> bool:
        wall = self.clock.now()
        if not self.paused and not self.finished:
            self.cursor += (wall - self._last_wall) * self.speed
        self._last_wall = wall
        changed = False
        while self._i < len(self._rows) and self._row_time(self._rows[self._i]) <= self.cursor:
            self.model.add_row(self._rows[self._i])
            self._i += 1
            changed = True
        while self._j < len(self._events):
            t = event_time(self._events[self._j])
            if t is not None and t > self.cursor:
                break
            self.model.add_event(self._events[self._j])
            self._j += 1
            changed = True
        while (self._k < len(self._frames)
               and self.timeline.tlog_time(self._frames[self._k].unix_time) <= self.cursor):
            self.model.add_record(self._frames[self._k])
            self._k += 1
            changed = True
        if not self.finished and self.cursor >= self.end:
            self.finished = True
            self.model.metrics = read_metrics(self.run_dir)
            self.model.log(f"replay of {self.run_dir} finished")
            changed = True
        return changed
