"""The sweep's plots on the shapes rows take: grid cells, continuous parameters (dots),
one parameter, and a metric with one value everywhere (numpy refuses fine bins)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gcs.sweep.plots import write_plots


def _rows(xs: list[float], ys: list[float], constant: bool) -> list[dict]:
    rng = np.random.default_rng(0)
    return [{"run_id": k, "x": x, "y": y, "success": bool(k % 3),
             "final_load_error_m": 0.0069 if constant else float(rng.uniform(0.01, 1.0)),
             "max_load_error_m": 3.0, "convergence_time_s": None if k % 3 == 0 else 4.5}
            for k, (x, y) in enumerate(zip(xs, ys, strict=True))]


@pytest.mark.parametrize("shape", ["grid", "continuous", "one-parameter", "constant"])
def test_plots_are_written(tmp_path: Path, shape: str) -> None:
    if shape == "continuous":
        rng = np.random.default_rng(1)
        rows = _rows(list(rng.uniform(-4, 4, 60)), list(rng.uniform(-4, 4, 60)), False)
    else:
        grid = [(x, y) for x in (0.5, 1.0, 1.5) for y in (0.0, 1.0)]
        rows = _rows([g[0] for g in grid], [g[1] for g in grid], shape == "constant")
    axes = ("x", None) if shape == "one-parameter" else ("x", "y")
    written = write_plots(rows, axes, tmp_path, "t")
    assert {p.name for p in written} == {"success_map.png", "final_error_map.png",
                                         "histograms.png"}
    assert all(p.stat().st_size > 1000 for p in written)
