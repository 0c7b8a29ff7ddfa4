"""The command line: exit codes and one-line errors, through the real program
(``python -m gcs`` in a subprocess) for a few cases and in-process for many."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from gcs.app.cli import main
from gcs.runner.metrics import METRIC_KEYS

ROOT = Path(__file__).resolve().parents[2]
CIRCLE = ROOT / "mission_configs" / "paper-circle.yaml"
IDEAL = ROOT / "mission_configs" / "paper-circle-ideal-thrust.yaml"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "gcs", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)


def _mission(tmp_path: Path, old: str, new: str, name: str = "m.yaml") -> Path:
    text = CIRCLE.read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new))
    return path


def test_bad_mission_through_the_real_cli(tmp_path: Path) -> None:
    path = _mission(tmp_path, "load: point-mass-500g", "load: {mass: -0.5}")
    for command in ("check", "sim"):
        proc = cli(command, str(path))
        assert proc.returncode == 2
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and "load.mass" in lines[0] and str(path) in lines[0]
        assert "Traceback" not in proc.stderr


def test_yaml_error_and_bad_flag_through_the_real_cli(tmp_path: Path) -> None:
    path = tmp_path / "broken.yaml"
    path.write_text("vehicles: [\n")
    proc = cli("check", str(path))
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    proc = cli("sim", str(CIRCLE), "--frobnicate")
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [proc.stderr.strip()]
    assert "--frobnicate" in proc.stderr


def test_check_feasible_and_infeasible_through_the_real_cli(tmp_path: Path) -> None:
    proc = cli("check", str(CIRCLE))
    assert proc.returncode == 0, proc.stderr
    assert "feasible" in proc.stdout
    weak = _mission(tmp_path, "max_thrust_n: 32.0", "max_thrust_n: 15.0")
    proc = cli("check", str(weak))
    assert proc.returncode == 1
    line = proc.stderr.strip()
    assert "\n" not in line and "thrust" in line and "t = 0.00 s" in line


def test_help_documents_exit_codes() -> None:
    proc = cli("sim", "--help")
    assert proc.returncode == 0
    assert "exit codes" in proc.stdout and "2 invalid" in proc.stdout


def test_sim_writes_its_outputs(tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = cli("sim", str(IDEAL), "--duration", "3", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(METRIC_KEYS) <= set(metrics)
    assert metrics["mission"] == "paper-circle-ideal-thrust"
    assert metrics["controller"] == "cooperative-ideal-thrust"
    assert metrics["sim_seconds"] == pytest.approx(3.0)
    rows = (out / "timeseries.csv").read_text().splitlines()
    assert rows[0].startswith("t,x_l_x") and len(rows) == 1 + 300
    for png in ("load_error.png", "lyapunov.png", "vehicle_errors.png", "trajectory_3d.png"):
        assert (out / png).stat().st_size > 1000


# --- in-process: many invalid inputs, all exit 2 with one line ----------------------
BAD_EDITS = [
    ("duration_s: 30.0", "duration_s: -1.0"),
    ("duration_s: 30.0", "duration_s: .inf"),
    ("radius: 2.0 ", "radius: oops "),
    ("beta: [0.7853981633974483, 0.7853981633974483]", "beta: [0.0, 0.7]"),
    ("beta: [0.7853981633974483, 0.7853981633974483]", "beta: [1.5707963267948966, 0.7]"),
    ("  kind: cooperative\n", "  kind: cooperative\n  gainz: {}\n"),
    ("seed: 0", "seed: -3"),
    ("airframe: x500, cable", "airframe: missing-profile, cable"),
    ("load: point-mass-500g", "load: &a {mass: 0.5}\nx: *a"),
    ("control_rate_hz: 100.0", "control_rate_hz: 0.0"),
]


@pytest.mark.parametrize("edit", BAD_EDITS, ids=[e[1][:24] for e in BAD_EDITS])
def test_invalid_missions_exit_2_in_process(edit, tmp_path: Path, capsys) -> None:
    path = _mission(tmp_path, *edit)
    for command in ("check", "sim"):
        assert main([command, str(path), "--out", str(tmp_path / "o")] if command == "sim"
                    else [command, str(path)]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and str(path) in err
    assert not (tmp_path / "o").exists()  # nothing ran


@pytest.mark.parametrize("argv", [[], ["fly"], ["check"], ["sim", str(CIRCLE), "--duration", "x"],
                                  ["sim", str(CIRCLE), "--controller", "nope"],
                                  ["check", str(CIRCLE), "--duration", "0"]])
def test_bad_arguments_exit_2_with_one_line(argv, capsys) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error" in err


def test_an_aborted_run_exits_1_and_keeps_its_log(tmp_path: Path, capsys) -> None:
    """A tension floor just under the nominal minimum (3.88 N, so preflight passes) that
    the start-up transient breaks: abort, exit 1, the rows so far on disk."""
    path = _mission(tmp_path, "min_tension_n: 0.5", "min_tension_n: 3.8")
    out = tmp_path / "run"
    assert main(["sim", str(path), "--out", str(out), "--no-plots", "--quiet"]) == 1
    err = capsys.readouterr().err.strip()
    assert "aborted" in err and "tension" in err and len(err.splitlines()) == 1
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["completed"] is False and metrics["sim_seconds"] < 30.0
    rows = (out / "timeseries.csv").read_text().splitlines()
    assert len(rows) >= 2


def test_unwritable_output_directory_is_invalid(tmp_path: Path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert main(["sim", str(IDEAL), "--duration", "1", "--out", str(blocker / "run")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "output directory" in err


def test_ctrl_c_keeps_the_partial_run(tmp_path: Path) -> None:
    import signal
    import time

    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "gcs", "sim", str(CIRCLE), "--duration", "120",
                             "--out", str(out), "--no-plots"], cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    csv_path = out / "timeseries.csv"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:  # wait until it is flying (rows on disk)
        if csv_path.exists() and len(csv_path.read_text().splitlines()) > 20:
            break
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1
    assert "interrupted" in err and len(err.strip().splitlines()) == 1
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["completed"] is False and 0.0 < metrics["sim_seconds"] < 120.0
