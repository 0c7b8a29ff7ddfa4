"""Several vehicles without a load: a formation, each vehicle on the reference plus its
``formation_offset``. What ``check`` accepts, ``sim`` and ``fly`` fly, and the reverse."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
from conftest import MISSIONS, fly_mission, mission_variant

from gcs.app.cli import main
from gcs.view.export import read_timeseries

FORMATION = MISSIONS / "three-quad-formation.yaml"


def _vehicle_errors(run_dir) -> np.ndarray:
    """(n,) final distance of each vehicle from its own reference, and its offset."""
    header, data = read_timeseries(run_dir / "timeseries.csv")
    out = []
    for i in range(3):
        x = data[-1, [header.index(f"x_Q_{i}_{a}") for a in "xyz"]]
        ref = data[-1, [header.index(f"x_Qd_{i}_{a}") for a in "xyz"]]
        out.append(np.linalg.norm(x - ref))
    return np.array(out)


def test_a_formation_is_checked_simulated_and_flown(tmp_path, capsys) -> None:
    assert main(["check", str(FORMATION)]) == 0
    assert "feasible" in capsys.readouterr().out
    subprocess.run([sys.executable, "-m", "gcs", "sim", str(FORMATION), "--out",
                    str(tmp_path / "sim"), "--no-plots", "--quiet", "--duration", "10"],
                   check=True, timeout=120)
    out = fly_mission(FORMATION, tmp_path / "fly", duration_s=10.0)
    assert out.result.exit_code == 0, out.result.abort_reason
    sim = json.loads((tmp_path / "sim" / "metrics.json").read_text())
    fly = json.loads((tmp_path / "fly" / "metrics.json").read_text())
    for run in ("sim", "fly"):
        assert np.all(_vehicle_errors(tmp_path / run) < 0.01), run
    assert abs(fly["final_load_error_m"] - sim["final_load_error_m"]) < 0.002
    header, data = read_timeseries(tmp_path / "fly" / "timeseries.csv")
    ys = [data[-1, header.index(f"x_Qd_{i}_y")] - data[-1, header.index("x_ld_y")]
          for i in range(3)]
    np.testing.assert_allclose(ys, [0.0, 1.5, 3.0], atol=1e-9)  # x_ld: vehicle 0's own


def test_what_check_refuses_is_refused_by_sim_and_fly_in_one_line(tmp_path, capsys) -> None:
    """Offsets too close for the rotors; a ground start of a formation; an offset with a
    load: each refused the same way by check, sim and fly (exit 2 or 1, one line)."""
    (tmp_path / "close").mkdir()
    (tmp_path / "ground").mkdir()
    close = mission_variant(tmp_path / "close", "three-quad-formation", vehicles=[
        {"name": f"quad{i + 1}", "airframe": "x500", "cable_length": 1.0,
         "formation_offset": [0.0, 0.6 * i, 0.0]} for i in range(3)])
    ground = mission_variant(tmp_path / "ground", "three-quad-formation",
                             initial={"offset": [0.0, 0.0, 0.0], "ground_start": True})
    # free-flying-quad with a second vehicle and no offsets (fly once failed late on it
    # with "beta: need one angle per vehicle"): both on the same spot
    (tmp_path / "stacked").mkdir()
    raw = (MISSIONS / "free-flying-quad.yaml").read_text().replace(
        "vehicles:\n", "vehicles:\n  - {name: quad2, airframe: x500, cable_length: 1.0}\n")
    stacked = tmp_path / "stacked" / "free-flying-pair.yaml"
    stacked.write_text(raw)
    cases = [(close, 1, "vehicles 0 and 1: 0.60 m apart in formation"),
             (stacked, 1, "vehicles 0 and 1: 0.00 m apart in formation"),
             (ground, 2, "initial.ground_start: one vehicle only")]
    for path, code, words in cases:
        for command in ("check", "sim", "fly"):
            rc = main([command, str(path), "--out", str(tmp_path / command)]
                      if command != "check" else [command, str(path)])
            err = capsys.readouterr().err
            assert (rc, err.count("\n")) == (code, 1) and words in err, (command, rc, err)
