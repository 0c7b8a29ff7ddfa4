"""`cooplift fly` and `cooplift bridge` as processes: real time against a bridge in
another process, and the documented exit codes."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

from conftest import MISSIONS, mission_variant, port_block

PY = [sys.executable, "-m", "gcs"]


def test_realtime_fly_against_a_bridge_process(tmp_path) -> None:
    ports = port_block()
    mission = MISSIONS / "free-flying-quad.yaml"
    bridge = subprocess.Popen(PY + ["bridge", str(mission), "--realtime",
                                    "--port-base", str(ports.vehicle_base),
                                    "--gcs-port-base", str(ports.gcs_base),
                                    "--mocap-port", str(ports.mocap)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        fly = subprocess.run(PY + ["fly", str(mission), "--connect",
                                   f"udpin://127.0.0.1:{ports.gcs_base}", "--duration", "3",
                                   "--out", str(tmp_path), "--no-plots"],
                             capture_output=True, text=True, timeout=120)
    finally:
        bridge.send_signal(signal.SIGINT)  # Ctrl-C stops the bridge cleanly
        try:
            b_out, b_err = bridge.communicate(timeout=20)
        except subprocess.TimeoutExpired:  # never leave it running (a CI run found one)
            bridge.kill()
            b_out, b_err = bridge.communicate()
            b_err += "\n(the bridge did not stop on Ctrl-C within 20 s: killed)"
    assert fly.returncode == 0, fly.stderr + fly.stdout
    assert "completed" in fly.stdout
    assert bridge.returncode == 0, b_err
    assert f"sends to 127.0.0.1:{ports.gcs_base}" in b_out  # the endpoints were printed
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["completed"] and m["abort_reason"] is None
    assert m["sim_seconds"] > 2.9
    # real time: the mission took about its duration on the wall clock
    assert m["wall_seconds"] > 3.0
    assert m["setpoints_sent"] > 250  # about 100 Hz for 3 s, on a loaded machine
    assert (tmp_path / "flight.tlog").stat().st_size > 10_000


def test_exit_codes_invalid_mission_and_no_vehicle(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nvehicles: []\n")
    r = subprocess.run(PY + ["fly", str(bad), "--out", str(tmp_path / "a")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    r = subprocess.run(PY + ["fly", str(MISSIONS / "paper-circle.yaml"), "--connect",
                             "udpin://127.0.0.1:1"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "2 vehicles" in r.stderr  # one URL for two vehicles
    port = port_block().gcs_base
    r = subprocess.run(PY + ["fly", str(MISSIONS / "free-flying-quad.yaml"), "--connect",
                             f"udpin://127.0.0.1:{port}", "--connect-timeout", "1",
                             "--out", str(tmp_path / "b"), "--quiet"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 3, r.stderr
    assert "sent no HEARTBEAT within 1 s" in r.stderr
    events = [json.loads(x) for x in (tmp_path / "b" / "events.jsonl").read_text().splitlines()]
    assert events[-1]["phase"] == "DONE" and events[-1]["exit_code"] == 3
    # the mission's own connection strings are used when the command line gives none
    port = port_block().gcs_base
    path = mission_variant(tmp_path, "free-flying-quad",
                           connections={"vehicles": [f"udpin://127.0.0.1:{port}"]})
    r = subprocess.run(PY + ["fly", str(path), "--connect-timeout", "1", "--quiet",
                             "--out", str(tmp_path / "c")], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 3 and f"udpin://127.0.0.1:{port}" in r.stderr, r.stderr


def _ports_args(ports) -> list[str]:
    return ["--port-base", str(ports.vehicle_base), "--gcs-port-base", str(ports.gcs_base),
            "--mocap-port", str(ports.mocap)]


def test_embedded_bridge_child_process_then_ctrl_c_aborts(tmp_path) -> None:
    mission = str(MISSIONS / "single-quad-slung-load.yaml")
    r = subprocess.run(PY + ["fly", mission, "--bridge-process", "--duration", "2", "--out",
                             str(tmp_path / "a"), "--no-plots", *_ports_args(port_block())],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert m["completed"] and m["sim_seconds"] > 1.9 and m["pacing"]["stalls"] == 0
    # Ctrl-C while flying: the operator abort, sent to the vehicle, exit code 1
    out = tmp_path / "b"
    proc = subprocess.Popen(PY + ["fly", mission, "--realtime", "--out", str(out), "--no-plots",
                                  *_ports_args(port_block())],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        events = out / "events.jsonl"
        for _ in range(600):
            if events.exists() and '"phase": "FLY"' in events.read_text():
                break
            try:
                proc.wait(0.05)
                break
            except subprocess.TimeoutExpired:
                pass
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1, err
    assert "operator abort (Ctrl-C)" in err
    kinds = [json.loads(x) for x in events.read_text().splitlines()]
    assert [e["command"] for e in kinds if e["event"] == "abort_command"] == ["AUTO.LOITER",
                                                                               "AUTO.LAND"]
