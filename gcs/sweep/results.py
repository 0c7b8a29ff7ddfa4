"""A sweep's results folder: rows as they arrive, then the tables and the summary.

``DIR/``
- ``sweep.json``: what was run (the sweep, its base mission, the fingerprint of its
  runs) so that ``--resume`` continues only the same sweep;
- ``runs.jsonl``: one row per finished run, appended and flushed as it arrives (an
  interrupted sweep loses nothing; ``--resume`` skips the run ids found here);
- ``runs.parquet`` and ``runs.csv``: every row, sorted by run id: ``run_id``, one
  column per parameter (its key path), every ``metrics.json`` key, ``status``,
  ``success``, ``error``, then ``run_wall_s`` and ``worker`` (timing columns,
  ``TIMING_COLUMNS``, are the only ones that differ between two runs of one sweep);
- ``summary.json``: counts per status, success rate, percentiles of every numeric
  metric, the worst runs with their parameters and a mission file each in
  ``DIR/worst/run-<id>.yaml`` (``cooplift sim`` re-runs it alone).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections import Counter
from pathlib import Path
from typing import Any

import yaml

from .run_one import STATUSES
from .sampling import Run, Sweep, apply_overrides

TIMING_COLUMNS = ("wall_seconds", "kernels_prepare_s", "kernels_compiled", "run_wall_s",
                  "worker", "pacing.late", "pacing.stalls", "pacing.partial")
PERCENTILES = (5, 25, 50, 75, 95)
SORT_METRIC = "final_load_error_m"
Row = dict[str, Any]


class ResultsError(ValueError):
    """The results folder cannot take this sweep (one line, naming the folder)."""


def fingerprint(sweep: Sweep) -> str:
    """Identity of a sweep's runs: its spec, the base mission and every run's values."""
    text = json.dumps({"spec": sweep.spec.model_dump(mode="json"),
                       "mission": sweep.base.model_dump(mode="json"),
                       "runs": [[r.run_id, r.params] for r in sweep.runs]},
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


class ResultsDir:
    """The results folder of one sweep; ``open(resume)`` returns the rows already there."""

    def __init__(self, out: Path, sweep: Sweep) -> None:
        self.out = out
        self.sweep = sweep
        self.jsonl = out / "runs.jsonl"
        self._file: Any = None

    def open(self, resume: bool) -> dict[int, Row]:
        """Create or reopen the folder; ResultsError for a folder of another sweep, or
        one with results when not resuming."""
        try:
            self.out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ResultsError(f"{self.out}: cannot create the results folder: "
                               f"{exc.strerror or exc}") from None
        meta_path = self.out / "sweep.json"
        fp = fingerprint(self.sweep)
        done: dict[int, Row] = {}
        if self.jsonl.exists() and self.jsonl.stat().st_size > 0:
            if not resume:
                raise ResultsError(f"{self.out}: holds a sweep's results already (--resume "
                                   "to continue it, or another --out)")
            old = json.loads(meta_path.read_text()) if meta_path.exists() else {}
            if old.get("fingerprint") != fp:
                raise ResultsError(f"{self.out}: holds the results of another sweep (its "
                                   "file, mission or samples changed); use another --out")
            done = read_rows(self.jsonl)
        meta = {"name": self.sweep.spec.name, "sweep_file": str(self.sweep.path),
                "mission_file": str(self.sweep.mission_path), "runs": len(self.sweep.runs),
                "fingerprint": fp, "spec": self.sweep.spec.model_dump(mode="json")}
        meta_path.write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")
        # rewrite the rows kept (a line cut by a kill is dropped), then append
        with self.jsonl.open("w", encoding="utf-8") as f:
            for row in sorted(done.values(), key=lambda r: r["run_id"]):
                f.write(json.dumps(row) + "\n")
        self._file = self.jsonl.open("a", encoding="utf-8")
        return done

    def append(self, row: Row) -> Row:
        """Write the row (flushed); returns it as read back (the table's values)."""
        line = json.dumps(_jsonable(row), default=str)
        self._file.write(line + "\n")
        self._file.flush()
        return json.loads(line)

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


def _jsonable(row: Row) -> Row:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in row.items()}


def read_rows(path: Path) -> dict[int, Row]:
    """Rows of a ``runs.jsonl`` by run id (a last line cut short is skipped)."""
    rows: dict[int, Row] = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(row, dict) and isinstance(row.get("run_id"), int):
            rows[row["run_id"]] = row
    return rows


def columns(rows: list[Row], params: list[str]) -> list[str]:
    """The table's columns: run id, parameters, metrics (first seen order), status,
    success, error, timing."""
    head = ["run_id", *params]
    tail = ["status", "success", "error", "run_wall_s", "worker"]
    middle: list[str] = []
    seen = set(head) | set(tail)
    for row in rows:
        for key in row:
            if key not in seen:
                seen.add(key)
                middle.append(key)
    return head + middle + tail


def _column_values(values: list[Any]) -> list[Any]:
    """Ints and floats mixed in one column become floats (one Arrow type)."""
    kinds = {type(v) for v in values if v is not None}
    if kinds == {int, float}:
        return [None if v is None else float(v) for v in values]
    if len(kinds) > 1:
        return [None if v is None else str(v) for v in values]
    return values


def write_tables(rows: list[Row], params: list[str], out: Path) -> tuple[Path, Path]:
    """``runs.parquet`` and ``runs.csv`` of the rows, sorted by run id."""
    import pyarrow as pa
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    rows = sorted(rows, key=lambda r: r["run_id"])
    cols = columns(rows, params)
    table = pa.table({c: _column_values([r.get(c) for r in rows]) for c in cols})
    pq.write_table(table, out / "runs.parquet")
    pacsv.write_csv(table, out / "runs.csv")
    return out / "runs.parquet", out / "runs.csv"


def read_table(out: Path) -> list[Row]:
    """The rows of ``runs.parquet`` (for tests and tools)."""
    import pyarrow.parquet as pq

    return pq.read_table(out / "runs.parquet").to_pylist()


def deterministic(rows: list[Row]) -> list[Row]:
    """The rows without their timing columns, sorted by run id: what the same seed
    reproduces exactly."""
    return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS}
            for r in sorted(rows, key=lambda r: r["run_id"])]


def _numeric_columns(rows: list[Row], skip: set[str]) -> list[str]:
    out: list[str] = []
    for key in columns(rows, []):
        if key in skip or key in TIMING_COLUMNS:
            continue
        vals = [r.get(key) for r in rows]
        if any(isinstance(v, int | float) and not isinstance(v, bool) for v in vals):
            out.append(key)
    return out


def percentiles(values: list[float]) -> dict[str, float] | None:
    import numpy as np

    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return None
    out = {"count": int(v.size), "min": float(v.min()), "mean": float(v.mean())}
    out.update({f"p{p}": float(np.percentile(v, p)) for p in PERCENTILES})
    out["max"] = float(v.max())
    return out


def worst_runs(rows: list[Row], k: int) -> list[Row]:
    """The k worst: runs that did not succeed first (errors, then aborts, ...), then by
    final load error, largest first."""
    rank = {s: i for i, s in enumerate(("error", "aborted", "infeasible", "invalid",
                                        "missed", "ok"))}

    def key(r: Row) -> tuple[int, float, int]:
        err = r.get(SORT_METRIC)
        err_v = err if isinstance(err, int | float) and math.isfinite(err) else math.inf
        return rank.get(r.get("status", "error"), 0), -err_v, r["run_id"]

    return sorted(rows, key=key)[:k]


def write_worst_mission(sweep: Sweep, row: Row, folder: Path) -> Path | None:
    """The worst run as a mission file of its own (None if its values do not validate)."""
    params = {k: row.get(k) for k in sweep.keys}
    try:
        spec = apply_overrides(sweep.base_data, params, "worst run")
    except ValueError:
        return None
    data = spec.model_dump(mode="json")
    data["name"] = f"{sweep.spec.name}-run{row['run_id']}"
    data["description"] = (f"run {row['run_id']} of sweep {sweep.spec.name} "
                           f"({row.get('status')}): " + ", ".join(
                               f"{k} = {v!r}" for k, v in params.items()))
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"run-{row['run_id']}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def summarize(sweep: Sweep, rows: list[Row], out: Path, extra: dict[str, Any]) -> dict[str, Any]:
    """``summary.json`` of the rows; the worst runs' mission files beside it."""
    params = sweep.keys
    counts = Counter(r.get("status", "error") for r in rows)
    ok = counts.get("ok", 0)
    worst = []
    for r in worst_runs(rows, sweep.spec.worst):
        mission = write_worst_mission(sweep, r, out / "worst")
        worst.append({"run_id": r["run_id"], "status": r.get("status"),
                      "error": r.get("error", ""), "params": {k: r.get(k) for k in params},
                      SORT_METRIC: r.get(SORT_METRIC),
                      "mission_file": str(mission) if mission is not None else None})
    summary = {
        "sweep": sweep.spec.name, "mission": str(sweep.mission_path), "mode": sweep.spec.mode,
        "seed": sweep.spec.seed, "runs": len(rows), "planned_runs": len(sweep.runs),
        "status_counts": {s: counts.get(s, 0) for s in STATUSES},
        "succeeded": ok, "success_rate": ok / len(rows) if rows else None,
        "success": sweep.spec.success.model_dump(),
        "metrics": {c: percentiles([r.get(c) for r in rows])
                    for c in _numeric_columns(rows, set(params) | {"run_id"})},
        "worst_runs": worst, **extra,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str) + "\n",
                                      encoding="utf-8")
    return summary


def pending(runs: list[Run], done: dict[int, Row]) -> list[Run]:
    return [r for r in runs if r.run_id not in done]
