"""metrics.json from recorded cycles: the definitions of the contract keys."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from gcs.runner.metrics import METRIC_KEYS, compute_metrics, convergence_time, write_metrics
from gcs.runner.recorder import CycleRecord, Recorder


def _record(t: float, err: float, tension: float, thrust: float, V: float) -> CycleRecord:
    xq = np.zeros((2, 3))
    return CycleRecord(t=t, x_l=np.array([err, 0.0, 0.0]), x_ld=np.zeros(3),
                       tensions=np.array([tension, tension + 1]),
                       thrust_n=np.array([thrust, thrust - 1]),
                       thrust_normalized=np.array([0.5, 0.5]), body_rates=np.zeros((2, 3)),
                       x_quad=xq, x_quad_ref=xq, tilt_deg=np.array([10.0, 20.0 + t]),
                       lyapunov=(V, 0.0, 0.0, V))


def test_metric_definitions(tmp_path: Path) -> None:
    rec = Recorder(2, tmp_path / "ts.csv")
    times = np.arange(0, 20.0 + 1e-9, 0.01)
    for t in times:  # error e^-t: crosses 5 cm at t = ln 20
        rec.write(_record(t, math.exp(-t), 3.0 - 0.01 * t, 20 + math.sin(t), math.exp(-2 * t)))
    rec.close()
    m = compute_metrics(rec, controller="cooperative", mission="x", sim_seconds=20.0,
                        wall_seconds=0.5)
    assert list(m)[: len(METRIC_KEYS)] == list(METRIC_KEYS)
    err = np.exp(-times)
    half = times >= 10.0
    assert m["mean_load_error_m"] == pytest.approx(err[half].mean())
    assert m["rms_load_error_m"] == pytest.approx(np.sqrt((err[half] ** 2).mean()))
    assert m["max_load_error_m"] == pytest.approx(1.0)
    assert m["final_load_error_m"] == pytest.approx(err[times >= 15.0].mean())
    assert m["convergence_time_s"] == pytest.approx(math.log(20.0), abs=0.011)
    assert m["min_tension_n"] == pytest.approx(3.0 - 0.2)
    assert m["max_thrust_n"] == pytest.approx(21.0, abs=1e-3)
    assert m["max_tilt_deg"] == pytest.approx(40.0)
    assert m["lyapunov_final"] == pytest.approx(math.exp(-40.0))
    # the CSV holds every row, already on disk
    assert len((tmp_path / "ts.csv").read_text().splitlines()) == 1 + len(times)
    write_metrics(tmp_path / "metrics.json", m)
    assert json.loads((tmp_path / "metrics.json").read_text())["mission"] == "x"


def test_convergence_time_edge_cases() -> None:
    t = np.arange(5.0)
    assert convergence_time(t, np.array([1, 1, 1, 1, 1.0]), 0.05) is None  # never
    assert convergence_time(t, np.zeros(5), 0.05) == 0.0  # from the start
    assert convergence_time(t, np.array([1, 0, 1, 0, 0.0]), 0.05) == 3.0  # last excursion


def test_no_tension_measured_gives_null() -> None:
    rec = Recorder(2)
    r = _record(0.0, 0.1, float("nan"), 10.0, 1.0)
    rec.write(r)
    m = compute_metrics(rec, controller="c", mission="m", sim_seconds=0.0, wall_seconds=0.0)
    assert m["min_tension_n"] is None
