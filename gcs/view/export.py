"""``cooplift export RUN_DIR``: a finished run's folder as MCAP (Foxglove) and/or a
Rerun recording, rebuilt from what the run wrote: ``mission.yaml`` (the scene's
geometry), ``timeseries.csv`` (one scene per cycle), ``events.jsonl`` and
``flight.tlog`` (the MAVLink frames, MCAP only)."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gcs.mission import MissionError, MissionSpec, load_mission

from .scene import SceneBatch, SceneSpec
from .timeline import engaged_time

TIMESERIES, EVENTS, TLOG, MISSION = "timeseries.csv", "events.jsonl", "flight.tlog", "mission.yaml"


class ExportError(ValueError):
    """A run folder that cannot be exported (one line: what and where)."""


@dataclass(frozen=True)
class ExportResult:
    cycles: int
    events: int
    mavlink_frames: int
    mcap: Path | None
    rrd: Path | None
    png: Path | None = None


def read_timeseries(path: Path) -> tuple[list[str], np.ndarray]:
    """Header and rows of a ``timeseries.csv``; a last line cut short by a killed run
    is dropped (every complete row is kept)."""
    try:
        with path.open(newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if not header:
                raise ExportError(f"{path}: empty (no header line)")
            rows = []
            for line, row in enumerate(reader, start=2):
                if len(row) != len(header):
                    break  # the run was killed while writing this line
                try:
                    rows.append([float(v) for v in row])
                except ValueError as exc:
                    raise ExportError(f"{path}:{line}: not a number: {exc}") from None
    except OSError as exc:
        raise ExportError(f"{path}: cannot read: {exc.strerror or exc}") from None
    return header, np.array(rows, dtype=float).reshape(-1, len(header))


def read_events(path: Path) -> list[dict]:
    """The objects of ``events.jsonl`` (a torn last line is skipped)."""
    if not path.exists():
        return []
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            obj = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(obj, dict) and "t" in obj and "event" in obj:
            out.append(obj)
    return out


def run_mission(run_dir: Path, mission: Path | None) -> MissionSpec:
    path = mission if mission is not None else run_dir / MISSION
    if not path.exists():
        raise ExportError(f"{run_dir}: no {MISSION} (a run from before cooplift wrote one): "
                          f"give the mission file it flew with --mission FILE")
    try:
        return load_mission(path)
    except MissionError as exc:
        raise ExportError(str(exc)) from None


def export_run(run_dir: Path, *, mcap: Path | None = None, rrd: Path | None = None,
               png: Path | None = None, mission: Path | None = None) -> ExportResult:
    """Write the run as MCAP (``mcap``), a Rerun recording (``rrd``) and/or a 3-D
    snapshot of its last instant (``png``)."""
    if not run_dir.is_dir():
        raise ExportError(f"{run_dir}: not a run folder")
    ts = run_dir / TIMESERIES
    if not ts.exists():
        raise ExportError(f"{run_dir}: no {TIMESERIES} (not a cooplift run folder?)")
    spec = run_mission(run_dir, mission)
    header, data = read_timeseries(ts)
    scene = SceneSpec.of_mission(spec)
    expected = [f"x_Q_{spec.n - 1}_x", f"T_{spec.n - 1}"]
    if any(name not in header for name in expected) or f"x_Q_{spec.n}_x" in header:
        raise ExportError(f"{ts}: its columns are not those of {spec.n} vehicles "
                          f"(mission {spec.name})")
    events = read_events(run_dir / EVENTS)
    engaged = engaged_time(events)
    event_times = [float(e["t"]) for e in events]
    frames = 0
    if mcap is not None:
        from .mcap_log import McapLog

        log = McapLog(scene, mcap)
        log.row_offset = engaged or 0.0
        try:
            if len(data):
                log.log_batch(SceneBatch.of_columns(data, header, scene))
            for event in events:
                log.event(event)
            if (run_dir / TLOG).exists():
                frames = log.log_tlog(run_dir / TLOG, event_times, engaged)
        finally:
            log.close()
    if rrd is not None:
        from .rerun_log import RerunView
        from .views import FLUSH_S

        view = RerunView(scene, str(rrd), run_dir.name)
        view.row_offset = engaged or 0.0
        try:
            for rows in _batches(data[:, header.index("t")], FLUSH_S):
                view.log_batch(SceneBatch.of_columns(data[rows], header, scene))
            for event in events:
                view.event(event)
        finally:
            view.close()
    if png is not None and len(data):
        from .snapshot import render_snapshot

        render_snapshot(SceneBatch.of_columns(data, header, scene), scene, png,
                        f"{spec.name} ({spec.controller.kind})")
    return ExportResult(cycles=len(data), events=len(events), mavlink_frames=frames,
                        mcap=mcap, rrd=rrd, png=png if png is not None and len(data) else None)


def _batches(t: np.ndarray, span_s: float) -> list[slice]:
    """Consecutive slices of rows covering ``span_s`` of time each."""
    out, start = [], 0
    for k in range(1, len(t) + 1):
        if k == len(t) or t[k] - t[start] >= span_s:
            out.append(slice(start, k))
            start = k
    return out
