"""Per-cycle log rows: a CSV written and flushed row by row (nothing is lost on abort).

The columns are fixed by the number of vehicles; ``columns(n)`` names them. The
rows are also kept in memory (a few thousand per run) for the metrics and plots.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import numpy as np


def columns(n: int) -> list[str]:
    """CSV header for n vehicles (SI units, NED)."""
    cols = ["t"]
    cols += [f"x_l_{a}" for a in "xyz"] + [f"x_ld_{a}" for a in "xyz"]
    cols += [f"e_l_{a}" for a in "xyz"] + ["e_l_norm"]
    for i in range(n):
        cols += [f"T_{i}"]  # cable tension, N (nan when not measured)
    for i in range(n):
        cols += [f"thrust_{i}", f"thrust_norm_{i}"]  # commanded N and normalized
    for i in range(n):
        cols += [f"rate_{i}_{a}" for a in "xyz"]  # commanded body rates FRD, rad/s
    for i in range(n):
        cols += [f"x_Q_{i}_{a}" for a in "xyz"] + [f"x_Qd_{i}_{a}" for a in "xyz"]
    for i in range(n):
        cols += [f"tilt_{i}_deg"]
    cols += ["V_load", "V_cable", "V_inner", "V_total"]
    return cols


@dataclass(frozen=True)
class CycleRecord:
    """One control cycle, everything in SI / NED (arrays per vehicle)."""

    t: float
    x_l: np.ndarray  # (3,) load position (or vehicle 0 without a load)
    x_ld: np.ndarray  # (3,) its reference at t
    tensions: np.ndarray  # (n,)
    thrust_n: np.ndarray  # (n,)
    thrust_normalized: np.ndarray  # (n,)
    body_rates: np.ndarray  # (n, 3)
    x_quad: np.ndarray  # (n, 3) vehicle positions
    x_quad_ref: np.ndarray  # (n, 3) their references
    tilt_deg: np.ndarray  # (n,)
    lyapunov: tuple[float, float, float, float]  # load, cable, inner, total

    def row(self) -> list[float]:
        """Values in ``columns(n)`` order (one concatenation: this runs every cycle)."""
        e = self.x_l - self.x_ld
        return np.concatenate([
            [self.t], self.x_l, self.x_ld, e, [math.sqrt(float(e @ e))], self.tensions,
            np.column_stack([self.thrust_n, self.thrust_normalized]).ravel(),
            np.ravel(self.body_rates),
            np.hstack([self.x_quad, self.x_quad_ref]).ravel(),
            self.tilt_deg, self.lyapunov,
        ]).tolist()


class Recorder:
    """Writes ``timeseries.csv`` (if a path is given) and keeps the rows."""

    def __init__(self, n: int, csv_path: Path | None = None) -> None:
        self.n = n
        self.header = columns(n)
        self.rows: list[list[float]] = []
        self._file: IO[str] | None = None
        self._writer = None
        if csv_path is not None:
            csv_path.parent.mkdir(parents=True, exist_ok=True)
            self._file = csv_path.open("w", newline="", encoding="utf-8")
            self._writer = csv.writer(self._file)
            self._writer.writerow(self.header)
            self._file.flush()

    def write(self, record: CycleRecord) -> None:
        row = record.row()
        self.rows.append(row)
        if self._writer is not None:
            self._writer.writerow([f"{v:.9g}" for v in row])
            self._file.flush()

    def array(self) -> np.ndarray:
        """(rows, columns) of everything written so far."""
        return np.array(self.rows, dtype=float).reshape(-1, len(self.header))

    def column(self, name: str) -> np.ndarray:
        return self.array()[:, self.header.index(name)]

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
