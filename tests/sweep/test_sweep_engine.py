"""The sweep engine: an embedded LocalCluster of 2 workers gives the rows of the same
sweep run serially; failing runs are rows with their reason and the rest finish;
``--resume`` runs only what is missing; a separately started ``dask scheduler`` +
``dask worker`` gives the same rows too."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from sweep_support import CIRCLE, FAILING, SMALL, write

from gcs.app.cli import main
from gcs.mission import load_mission
from gcs.sweep import run_one
from gcs.sweep.results import deterministic, read_table

pytestmark = pytest.mark.timeout(240)


def sweep(path: Path, out: Path, *flags: str) -> int:
    return main(["sweep", str(path), "--out", str(out), "--no-plots", "--quiet", *flags])


def summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def serial_small(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The small sweep run serially in this process: the reference rows."""
    tmp = tmp_path_factory.mktemp("serial")
    out = tmp / "out"
    assert sweep(write(tmp, SMALL), out, "--workers", "0") == 0
    return out


def test_local_cluster_of_two_workers_gives_the_serial_rows(serial_small: Path,
                                                           tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert sweep(write(tmp_path, SMALL), out, "--workers", "2") == 0
    rows = read_table(out)
    assert len(rows) == 8 and [r["run_id"] for r in rows] == list(range(8))
    assert deterministic(rows) == deterministic(read_table(serial_small))
    assert summary(out)["workers"] == 2 and summary(out)["success_rate"] == 1.0
    assert all(r["status"] == "ok" and r["error"] == "" for r in rows)
    # kernels compiled (or loaded) once per worker by its warm-up, never inside a run
    assert all(r["kernels_compiled"] == 0 for r in rows)
    # parameters, every metrics.json key, status: one row per run, CSV beside
    header = (out / "runs.csv").read_text().splitlines()[0]
    for column in ("load.mass", "initial.offset[0]", "final_load_error_m",
                   "convergence_time_s", "status", "error"):
        assert f'"{column}"' in header


def test_failing_runs_are_rows_and_the_rest_finish(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert sweep(write(tmp_path, FAILING), out, "--workers", "2") == 1
    assert "runs did not succeed" in capsys.readouterr().err
    rows = read_table(out)
    assert [r["run_id"] for r in rows] == list(range(8))
    status = {r["run_id"]: r["status"] for r in rows}
    assert {"ok", "aborted", "infeasible", "invalid"} <= set(status.values()), status
    for r in rows:
        if r["status"] == "infeasible":
            assert r["load.mass"] == 6.0 and "thrust" in r["error"]
        if r["status"] == "invalid":
            assert r["controller.gains.k_x"] <= 0.0 and "k_x" in r["error"]
        if r["status"] == "aborted":
            assert r["initial.offset[2]"] == 5.0 and r["error"]
    s = summary(out)
    assert s["runs"] == 8 and s["succeeded"] == sum(v == "ok" for v in status.values())
    assert sum(s["status_counts"].values()) == 8


def test_a_run_that_raises_is_a_row(failing_sweep: Path, tmp_path: Path,
                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """The simulator (not the sweep) is replaced for one run by one that raises."""
    real = run_one.RUNNERS["sim"]

    def flaky(spec):  # noqa: ANN001, ANN202
        if spec.initial.offset[2] == 0.0 and spec.load.mass == 0.5:
            raise RuntimeError("kernel exploded")
        return real(spec)

    monkeypatch.setitem(run_one.RUNNERS, "sim", flaky)
    out = tmp_path / "out"
    assert sweep(failing_sweep, out, "--workers", "0") == 1
    rows = read_table(out)
    assert len(rows) == 8
    raised = [r for r in rows if r["status"] == "error"]
    assert raised and all("RuntimeError: kernel exploded" in r["error"] for r in raised)
    assert any(r["status"] == "aborted" for r in rows)  # the others still ran


def test_worst_runs_rerun_alone_as_missions(serial_small: Path, tmp_path: Path) -> None:
    worst = summary(serial_small)["worst_runs"]
    assert worst and worst[0]["final_load_error_m"] >= worst[-1]["final_load_error_m"]
    first = worst[0]
    spec = load_mission(first["mission_file"])
    assert spec.load.mass == first["params"]["load.mass"]
    assert main(["sim", first["mission_file"], "--out", str(tmp_path / "alone"),
                 "--no-plots", "--quiet"]) == 0
    alone = json.loads((tmp_path / "alone" / "metrics.json").read_text())
    assert alone["final_load_error_m"] == first["final_load_error_m"]


def test_resume_runs_only_what_is_missing(serial_small: Path, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    path = write(tmp_path, SMALL)
    out = tmp_path / "out"
    out.mkdir()
    # an interrupted sweep: three rows written, the fourth cut by the kill
    lines = (serial_small / "runs.jsonl").read_text().splitlines()
    (out / "runs.jsonl").write_text("\n".join(lines[:3]) + "\n" + lines[3][:40])
    (out / "sweep.json").write_text((serial_small / "sweep.json").read_text())
    assert sweep(path, out, "--workers", "0") == 2  # results there: refused without --resume
    assert "--resume" in capsys.readouterr().err
    assert sweep(path, out, "--workers", "0", "--resume") == 0
    s = summary(out)
    assert s["resumed"] == 3 and s["runs_this_time"] == 5 and s["runs"] == 8
    assert deterministic(read_table(out)) == deterministic(read_table(serial_small))
    kept = {json.loads(x)["run_id"]: json.loads(x)["worker"] for x in lines[:3]}
    assert {r["run_id"]: r["worker"] for r in read_table(out) if r["run_id"] in kept} == kept
    # a changed sweep does not resume into these results
    write(tmp_path, SMALL.replace("seed: 11", "seed: 12"))
    assert sweep(path, out, "--workers", "0", "--resume") == 2
    assert "another sweep" in capsys.readouterr().err


def _free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(10)


def test_a_separately_started_dask_cluster_gives_the_same_rows(serial_small: Path,
                                                               tmp_path: Path) -> None:
    dask = Path(sys.executable).parent / "dask"
    port = _free_tcp_port()
    address = f"tcp://127.0.0.1:{port}"
    log = (tmp_path / "cluster.log").open("w")
    procs = [subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port",
                               str(port), "--no-dashboard"], stdout=log, stderr=log)]
    try:
        time.sleep(1.0)
        procs.append(subprocess.Popen([str(dask), "worker", address, "--nworkers", "1",
                                       "--nthreads", "1", "--no-dashboard"],
                                      stdout=log, stderr=log))
        from distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(1, timeout=90)
        out = tmp_path / "out"
        assert sweep(write(tmp_path, SMALL), out, "--scheduler", address) == 0
        assert deterministic(read_table(out)) == deterministic(read_table(serial_small))
        assert summary(out)["workers"] == 1 and summary(out)["scheduler"] == address
    finally:
        for proc in reversed(procs):
            _stop(proc)
        log.close()


def test_no_scheduler_is_exit_3(small_sweep: Path, tmp_path: Path,
                                capsys: pytest.CaptureFixture[str]) -> None:
    address = f"tcp://127.0.0.1:{_free_tcp_port()}"
    assert sweep(small_sweep, tmp_path / "out", "--scheduler", address,
                 "--connect-timeout", "2") == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and address in err[0]


FLY = f"""\
name: fly-small
mission: {CIRCLE}
mode: fly
overrides: {{duration_s: 2.0}}
parameters:
  faults.vehicles.loss: {{grid: [0.0, 0.1]}}
"""


def test_fly_mode_flies_through_the_faulted_links(tmp_path: Path) -> None:
    """mode fly: cooplift fly in lockstep over the embedded bridge, link faults from the
    swept faults section (the outcome of a flight is not asserted: see docs/sweeps.md)."""
    out = tmp_path / "out"
    assert sweep(write(tmp_path, FLY), out, "--workers", "0") in (0, 1)
    rows = read_table(out)
    assert [r["faults.vehicles.loss"] for r in rows] == [0.0, 0.1]
    assert all(r["status"] in ("ok", "missed", "aborted") for r in rows), rows
    assert rows[0]["link_faults.vehicle_uplink_dropped"] is None  # a clean link: no proxy
    assert rows[1]["link_faults.vehicle_uplink_dropped"] > 0
    assert all(r["setpoints_sent"] > 0 for r in rows)
