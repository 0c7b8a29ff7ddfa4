"""Per-cycle log rows: a CSV written and flushed row by row (nothing is lost on abort).

The columns are fixed by the number of vehicles; ``columns(n)`` names them. The
rows are also kept in memory (a few thousand per run) for the metrics and plots.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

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
    for i in range(n):
        # age of vehicle i's position sample, and its uplink delay, s (nan without a link)
        cols += [f"age_{i}", f"uplink_{i}"]
    for i in range(n):
        cols += [f"q_{i}_{a}" for a in "wxyz"]  # attitude, body FRD -> NED (1 0 0 0 unknown)
    return cols


@dataclass(frozen=True)
class CycleRecord:
    """One control cycle, everything in SI / NED (arrays per vehicle)."""

    t: float
    x_l: np.ndarray  # (3,) load position (or vehicle 0 without a load)
    x_ld: np.ndarray  # (3,) its reference at t (vehicle 0's, formation offset included)
    tensions: np.ndarray  # (n,)
    thrust_n: np.ndarray  # (n,)
    thrust_normalized: np.ndarray  # (n,)
    body_rates: np.ndarray  # (n, 3)
    x_quad: np.ndarray  # (n, 3) vehicle positions
    x_quad_ref: np.ndarray  # (n, 3) their references
    tilt_deg: np.ndarray  # (n,)
    lyapunov: tuple[float, float, float, float]  # load, cable, inner, total
    sample_age: np.ndarray | None = None  # (n,) s, each vehicle's position sample
    uplink: np.ndarray | None = None  # (n,) s, each vehicle's estimated uplink delay
    quat: np.ndarray | None = None  # (n, 4) (w, x, y, z) attitudes, body FRD -> NED

    def row(self) -> list[float]:
        """Values in ``columns(n)`` order (plain list building: this runs every cycle and
        the arrays are tiny, where each numpy call costs more than the data)."""
        e = self.x_l - self.x_ld
        out = [float(self.t), *self.x_l.tolist(), *self.x_ld.tolist(), *e.tolist(),
               math.sqrt(float(e @ e)), *self.tensions.tolist()]
        for thrust, norm in zip(self.thrust_n.tolist(), self.thrust_normalized.tolist(),
                                strict=True):
            out += (thrust, norm)
        out += np.ravel(self.body_rates).tolist()
        for x, ref in zip(self.x_quad.tolist(), self.x_quad_ref.tolist(), strict=True):
            out += x
            out += ref
        out += self.tilt_deg.tolist()
        out += map(float, self.lyapunov)
        n = len(self.tilt_deg)
        ages = [math.nan] * n if self.sample_age is None else self.sample_age.tolist()
        ups = [math.nan] * n if self.uplink is None else self.uplink.tolist()
        for age, up in zip(ages, ups, strict=True):
            out += (age, up)
        out += ([1.0, 0.0, 0.0, 0.0] * n if self.quat is None else np.ravel(self.quat).tolist())
        return out


class Recorder:
    """Writes ``timeseries.csv`` (if a path is given) and keeps the rows."""

    def __init__(self, n: int, csv_path: Path | None = None, views: Any = None) -> None:
        """``views``: an object whose ``record(CycleRecord)`` sees every row too
        (``gcs.view.views.RunViews``)."""
        self.n = n
        self.views = views if views else None
        self.header = columns(n)
        self.rows: list[list[float]] = []
        self._file: IO[str] | None = None
        self._row_format = ""
        if csv_path is not None:
            csv_path.parent.mkdir(parents=True, exist_ok=True)
            self._file = csv_path.open("w", newline="", encoding="utf-8")
            writer = csv.writer(self._file)
            writer.writerow(self.header)
            self._file.flush()
            # what csv.writer makes of ``f"{v:.9g}"`` fields (nothing to quote), in one
            # preformatted string per row
            self._row_format = ",".join(["%.9g"] * len(self.header)) + writer.dialect.lineterminator

    def write(self, record: CycleRecord) -> None:
        row = record.row()
        self.rows.append(row)
        if self.views is not None:
            self.views.record(record)
        if self._file is not None:
            self._file.write(self._row_format % tuple(row))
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
