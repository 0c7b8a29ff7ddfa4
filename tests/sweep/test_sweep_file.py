"""The sweep file: its schema, key paths checked against the mission schema, one-line
errors with exit code 2, and the runs drawn up front (same seed, same runs)."""

from __future__ import annotations

from pathlib import Path

import pytest
from sweep_support import CIRCLE, ROOT, SMALL, write

from gcs.app.cli import main
from gcs.sweep.sampling import apply_overrides, load_sweep, parse_key_path, plan_runs, set_key_path
from gcs.sweep.schema import SweepError


def _error(tmp_path: Path, text: str, capsys: pytest.CaptureFixture[str]) -> str:
    path = write(tmp_path, text, "bad.yaml")
    code = main(["sweep", str(path), "--workers", "0", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert str(path) in lines[0]
    assert not (tmp_path / "out").exists()
    return lines[0]


@pytest.mark.parametrize(("old", "new", "expected"), [
    ("load.mass: {grid: [0.4, 0.6]}", "load.mass: {grid: [0.4, -0.6]}",
     "parameters.load.mass: grid value -0.6 does not fit the mission: load.mass: expected"),
    ("load.mass: {grid: [0.4, 0.6]}", "load.mas: {grid: [0.4]}",
     "parameters.load.mas: grid value 0.4 does not fit the mission: load.mas: unknown key"),
    ("vehicles[1].cable_length", "vehicles[5].cable_length",
     "parameters.vehicles[5].cable_length: choice value 0.9 does not fit the mission: "
     "vehicles: index [5] out of range (2 items)"),
    ("initial.offset[0]: {uniform: [-1.0, 1.0]}", "initial.offset[0]: {uniform: [1.0, -1.0]}",
     "uniform: expected [low, high] with low < high"),
    ("initial.offset[0]: {uniform: [-1.0, 1.0]}",
     "initial.offset[0]: {uniform: [-1.0, 1.0], grid: [1.0]}",
     "expected exactly one of grid, uniform, normal, choice (got grid, uniform)"),
    ("initial.offset[0]: {uniform: [-1.0, 1.0]}", "initial.offset..x: {uniform: [-1.0, 1.0]}",
     "parameters.initial.offset..x: not a key path"),
    ("samples: 2", "samples: 0", "samples: expected greater than or equal to 1"),
    ("load.mass: {grid: [0.4, 0.6]}", "load.mass: {grid: []}",
     "parameters.load.mass: grid: expected 1 to 10000 values, got 0"),
    (f"mission: {CIRCLE}", "mission: nowhere.yaml", "mission:"),
    ("overrides: {duration_s: 2.0}", "overrides: {duration_s: -2.0}",
     "overrides: duration_s: expected greater than 0"),
])
def test_bad_sweep_files_are_one_line_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                             old: str, new: str, expected: str) -> None:
    assert old in SMALL
    line = _error(tmp_path, SMALL.replace(old, new), capsys)
    assert expected in line, line


def test_bad_flags_are_one_line_exit_2(small_sweep: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    for flags in (["--workers", "-1"], ["--scheduler", "localhost"], ["--samples", "0"],
                  ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"]):
        code = main(["sweep", str(small_sweep), *flags])
        err = capsys.readouterr().err
        assert code == 2 and len(err.strip().splitlines()) == 1, (flags, err)


def test_key_paths() -> None:
    assert parse_key_path("vehicles[1].airframe.mass") == ["vehicles", 1, "airframe", "mass"]
    assert parse_key_path("initial.offset[0]") == ["initial", "offset", 0]
    data = {"a": {"v": (1.0, 2.0)}, "f": None}
    set_key_path(data, "a.v[1]", 5.0)
    set_key_path(data, "f.loss", 0.1)  # an absent optional section is created
    assert data == {"a": {"v": [1.0, 5.0]}, "f": {"loss": 0.1}}
    with pytest.raises(ValueError, match="a.v: index"):
        set_key_path(data, "a.v[2]", 1.0)


def test_overrides_are_validated_by_the_mission_schema(small_sweep: Path) -> None:
    sweep = load_sweep(small_sweep)
    spec = apply_overrides(sweep.base_data, {"faults.vehicles.loss": 0.1,
                                             "vehicles[0].airframe.mass": 2.5}, "x")
    assert spec.faults.vehicles.loss == 0.1 and spec.vehicles[0].airframe.mass == 2.5
    assert spec.vehicles[1].airframe.mass != 2.5
    assert sweep.base.duration_s == 2.0  # the sweep's overrides


def test_runs_are_drawn_up_front_and_reproducible(small_sweep: Path) -> None:
    sweep = load_sweep(small_sweep)
    assert len(sweep.runs) == 8 and [r.run_id for r in sweep.runs] == list(range(8))
    # grid points in file order, the last varying fastest, each repeated `samples` times
    assert [(r.params["load.mass"], r.params["simulation.wind_velocity[0]"])
            for r in sweep.runs[::2]] == [(0.4, 0.0), (0.4, 1.5), (0.6, 0.0), (0.6, 1.5)]
    offsets = [r.params["initial.offset[0]"] for r in sweep.runs]
    assert len(set(offsets)) == 8 and all(-1.0 <= x <= 1.0 for x in offsets)
    assert {r.params["vehicles[1].cable_length"] for r in sweep.runs} <= {0.9, 1.1}
    assert plan_runs(sweep.spec) == sweep.runs
    other = sweep.spec.model_copy(update={"seed": 12})
    assert plan_runs(other) != sweep.runs


def test_shipped_sweeps_load() -> None:
    shipped = sorted((ROOT / "mission_configs" / "sweeps").glob("*.yaml"))
    assert len(shipped) >= 4
    for path in shipped:
        sweep = load_sweep(path)
        assert sweep.runs, path


def test_sweep_error_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(SweepError) as info:
        load_sweep(write(tmp_path, "name: x\nmission: m.yaml\nparameters: {}\n"))
    assert "\n" not in str(info.value) and "parameters" in str(info.value)


def test_preflight_memo_is_keyed_on_what_the_preflight_reads(small_sweep: Path) -> None:
    from gcs.mission.preflight import preflight
    from gcs.sweep.run_one import cached_preflight

    base = load_sweep(small_sweep).base_data
    a = apply_overrides(base, {"initial.offset[0]": 2.0, "controller.gains.k_x": 3.0,
                               "simulation.seed": 4}, "x")
    b = apply_overrides(base, {"initial.offset[0]": -2.0}, "x")
    assert cached_preflight(a) is cached_preflight(b)  # shared: offsets, gains, seeds
    for change in ({"load.mass": 3.5}, {"safety.max_thrust_n": 15.0},
                   {"vehicles[0].cable_length": 0.5}, {"duration_s": 2.5}):
        spec = apply_overrides(base, change, "x")
        assert cached_preflight(spec) == preflight(spec), change
    assert not cached_preflight(apply_overrides(base, {"load.mass": 3.5}, "x")).feasible


def test_bad_sweep_through_the_real_cli(tmp_path: Path) -> None:
    import subprocess
    import sys

    path = write(tmp_path, SMALL.replace("{grid: [0.4, 0.6]}", "{grid: [0.4, -0.6]}"))
    proc = subprocess.run([sys.executable, "-m", "gcs", "sweep", str(path)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [proc.stderr.strip()]
    assert str(path) in proc.stderr and "parameters.load.mass" in proc.stderr
    assert not (tmp_path / "runs").exists()


def test_the_example_of_the_docs_loads(tmp_path: Path) -> None:
    """docs/sweeps.md's example sweep file (with a linspace grid) as written there."""
    doc = (ROOT / "docs" / "sweeps.md").read_text()
    example = doc.split("```yaml\n", 1)[1].split("```", 1)[0]
    example = example.replace("mission: ../paper-circle.yaml", f"mission: {CIRCLE}")
    sweep = load_sweep(write(tmp_path, example))
    assert len(sweep.runs) == 4 * 6
    assert sorted({r.params["simulation.wind_velocity[0]"] for r in sweep.runs}) == [
        0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
