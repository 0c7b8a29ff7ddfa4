"""After SIGINT and after SIGKILL mid-flight, ``flight.tlog`` and ``timeseries.csv``
read back to the last record written (pymavlink on the tlog, ``csv`` on the series),
and the embedded bridge child does not outlive its ground station.

SIGINT is Ctrl-C: the ground station aborts to every vehicle and exits 1 with its
metrics. SIGKILL gives it no chance: whatever was written must still be whole, since
every log is flushed as it is written.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from bound_sockets import children
from flight_support import PAPER_CIRCLE, ROOT, flight_started, free_port_bases
from pymavlink import mavutil

TLOG_STAMP_BYTES = 8  # each tlog record: a big-endian microsecond stamp, then the frame
FLY_S = 2.0  # how long the flight runs before the signal
CHILD_EXIT_S = 5.0  # the bridge child polls its parent every 0.5 s


def _tlog(path: Path) -> tuple[int, int, float]:
    """(messages, bytes they account for, last stamp in s) of a tlog."""
    log = mavutil.mavlink_connection(str(path), robust_parsing=True)
    n, used, last = 0, 0, 0.0
    while (m := log.recv_match(blocking=False)) is not None:
        assert m.get_type() != "BAD_DATA", f"a damaged record after {n} good ones"
        n += 1
        used += TLOG_STAMP_BYTES + len(m.get_msgbuf())
        last = m._timestamp
    return n, used, last


def _series(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    assert rows, "no rows"
    for k, row in enumerate(rows):
        assert len(row) == len(header), f"row {k} has {len(row)} of {len(header)} fields"
        float(row[0])  # every field of every row is a number or empty
        assert all(v == "" or float(v) == float(v) or v.lower() == "nan" for v in row)
    return [dict(zip(header, row, strict=True)) for row in rows]


def _fly_flags() -> str:
    return subprocess.run([sys.executable, "-m", "gcs", "fly", "--help"], cwd=ROOT,
                          capture_output=True, text=True).stdout


@pytest.mark.timeout(180)
@pytest.mark.parametrize("sig,bridge_process", [(signal.SIGINT, False), (signal.SIGKILL, False),
                                                (signal.SIGKILL, True)],
                         ids=["SIGINT", "SIGKILL", "SIGKILL-bridge-process"])
def test_logs_readable_to_the_last_record(tmp_path: Path, sig: int,
                                          bridge_process: bool) -> None:
    vb, gb, mp = free_port_bases(3, span=2)
    out = tmp_path / "run"
    # long enough that the signal finds it flying however fast the machine (lockstep
    # runs the 30 s circle in 2 s here)
    cmd = [sys.executable, "-m", "gcs", "fly", str(PAPER_CIRCLE), "--quiet", "--no-plots",
           "--out", str(out), "--port-base", str(vb), "--gcs-port-base", str(gb),
           "--mocap-port", str(mp), "--duration", "300"]
    if bridge_process:
        if "--bridge-process" not in _fly_flags():
            pytest.skip("this fly has no --bridge-process")
        cmd.append("--bridge-process")
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)
    bridge_pids: list[int] = []
    try:
        deadline = time.monotonic() + 90
        while not flight_started(out):
            assert proc.poll() is None, proc.stderr.read()
            assert time.monotonic() < deadline, "the flight never started"
            time.sleep(0.05)
        time.sleep(FLY_S)
        bridge_pids = children(proc.pid)
        os.kill(proc.pid, sig)
        code = proc.wait(timeout=60)
        end = time.monotonic() + CHILD_EXIT_S
        while any(Path(f"/proc/{p}").exists() for p in bridge_pids) and time.monotonic() < end:
            time.sleep(0.1)
        orphans = [p for p in bridge_pids if Path(f"/proc/{p}").exists()]
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for p in bridge_pids:  # ours: the bridge child of the fly we started
            if Path(f"/proc/{p}").exists():
                os.kill(p, signal.SIGKILL)
    assert orphans == [], "the bridge child outlived its ground station"
    n, used, last = _tlog(out / "flight.tlog")
    size = (out / "flight.tlog").stat().st_size
    assert n > 100
    assert used == size, f"{size - used} bytes after the last readable record"
    rows = _series(out / "timeseries.csv")
    assert float(rows[-1]["t"]) >= 0.5 * FLY_S  # the series reached the kill
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    if sig == signal.SIGINT:
        assert code == 1
        phases = [e["phase"] for e in events if e["event"] == "phase"]
        assert "ABORT" in phases and phases[-1] == "DONE"
        metrics = json.loads((out / "metrics.json").read_text())
        assert metrics["completed"] is False and "interrupt" in str(
            metrics["abort_reason"]).lower() or "ctrl" in str(metrics["abort_reason"]).lower()
    else:
        assert code == -signal.SIGKILL
        assert bool(bridge_pids) == bridge_process
        assert any(e["event"] == "phase" and e["phase"] == "FLY" for e in events)
    assert last > 0
