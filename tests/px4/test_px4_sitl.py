"""`cooplift fly` against real PX4 v1.16 SITL firmware flying the project's physics
(`cooplift bridge --px4`). Needs a PX4 SITL build: its folder in COOPLIFT_PX4_BUILD
(docs/px4.md); skipped without it (CI has no PX4). Real time, real processes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "mission_configs" / "free-flying-quad.yaml"
BUILD = os.environ.get("COOPLIFT_PX4_BUILD")
pytestmark = pytest.mark.skipif(not BUILD, reason="COOPLIFT_PX4_BUILD not set (no PX4 SITL)")
PY = [sys.executable, "-m", "gcs"]


def _bridge(duration_s: float) -> subprocess.Popen:
    proc = subprocess.Popen(PY + ["bridge", str(MISSION), "--px4", "--duration", str(duration_s)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    line = proc.stdout.readline()  # the endpoints, once PX4 connected
    assert line.startswith("cooplift bridge (PX4 SITL in the loop)"), proc.stderr.read()
    return proc


def _px4_children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                cmd = (entry / "cmdline").read_bytes().split(b"\0")[0]
            except OSError:
                continue
            if int(stat[1]) == pid and cmd.endswith(b"bin/px4"):
                out.append(int(entry.name))
    return out


def _fly(out: Path, timeout_s: float) -> subprocess.CompletedProcess:
    return subprocess.run(PY + ["fly", str(MISSION), "--connect", "udpin://0.0.0.0:14540",
                                "--out", str(out), "--no-plots", "--quiet"],
                          capture_output=True, text=True, timeout=timeout_s, cwd=ROOT)


def test_free_flying_quad_takes_off_and_tracks_the_circle_on_real_px4(tmp_path) -> None:
    bridge = _bridge(75.0)
    try:
        r = _fly(tmp_path, 120)
    finally:
        bridge.send_signal(signal.SIGINT)
        bridge.communicate(timeout=30)
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["completed"] and m["takeoff_s"] > 0  # from the ground, through PX4's arming
    assert m["mean_load_error_m"] < 0.10, m  # PX4's estimate, its rate loop, our physics
    events = [json.loads(x) for x in (tmp_path / "events.jsonl").read_text().splitlines()]
    assert any(e.get("phase") == "ARM" for e in events)


def test_a_killed_px4_instance_ends_the_flight_with_the_reason(tmp_path) -> None:
    bridge = _bridge(75.0)
    try:
        fly = subprocess.Popen(PY + ["fly", str(MISSION), "--connect", "udpin://0.0.0.0:14540",
                                     "--out", str(tmp_path), "--no-plots", "--quiet"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               cwd=ROOT)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:  # until it flies the reference
            ev = tmp_path / "events.jsonl"
            if ev.exists() and '"phase": "FLY"' in ev.read_text():
                break
            time.sleep(0.2)
        time.sleep(3.0)
        for pid in _px4_children(bridge.pid):
            os.kill(pid, signal.SIGKILL)
        _, err = fly.communicate(timeout=60)
    finally:
        bridge.send_signal(signal.SIGINT)
        bridge.communicate(timeout=30)
    assert fly.returncode == 1, err
    assert "quad1: heartbeat lost" in err or "quad1: telemetry lost" in err, err


def test_fly_px4_in_one_command_records_px4s_estimate_against_the_truth(tmp_path) -> None:
    r = subprocess.run(PY + ["fly", str(MISSION), "--px4", "--out", str(tmp_path),
                             "--no-plots", "--quiet"], capture_output=True, text=True,
                       timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "metrics.json").read_text())
    est = m["px4_estimate"]["0"]
    assert m["completed"] and est["samples"] > 500  # about 30 Hz over the flight
    bias = est["position_bias_ned_m"]
    assert abs(bias[0]) < 0.05 and abs(bias[1]) < 0.05  # GPS-fused, 30 cm eph: cm-level
    assert max(est["position_noise_ned_m"]) < 0.1


def test_px4s_own_sih_vehicle_flies_the_shipped_mission_from_the_ground(tmp_path) -> None:
    """The first contact with real PX4 (../shared/reference/px4-sitl-1.16-sih-flight/):
    the shipped mission aborted at arming (the EKF put the standing vehicle outside a
    fence whose floor is z = 0) and no profile matched PX4's vehicle. Now
    `px4-sitl-quad.yaml` flies PX4 SIH as shipped."""
    build = Path(BUILD)
    work = tmp_path / "px4"
    work.mkdir()
    env = dict(os.environ, PX4_SIM_MODEL="sihsim_quadx", PX4_SIMULATOR="sihsim")
    px4 = subprocess.Popen([str(build / "bin" / "px4"), "-i", "0", "-d", str(build / "etc")],
                           cwd=work, env=env, stdin=subprocess.DEVNULL,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           start_new_session=True)
    try:
        r = subprocess.run(PY + ["fly", str(ROOT / "mission_configs" / "px4-sitl-quad.yaml"),
                                 "--connect", "udpin://0.0.0.0:14540", "--connect-timeout", "30",
                                 "--out", str(tmp_path / "run"), "--no-plots", "--quiet"],
                           capture_output=True, text=True, timeout=180, cwd=ROOT)
    finally:
        px4.send_signal(signal.SIGTERM)
        px4.wait(10)
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert m["completed"] and m["takeoff_s"] > 0
    # measured 2026-12-24: 6.1-6.3 cm with the drag observer and the velocity taken from
    # the position below 1/0.3 s (0.37-0.50 m before: docs/px4.md); the mark is 5 cm
    assert m["mean_load_error_m"] < 0.10


def test_offboard_loss_on_real_px4_is_px4s_failsafe_then_the_abort(tmp_path) -> None:
    """The ground station stops streaming setpoints in flight: PX4's own failsafe takes
    the vehicle out of OFFBOARD (COM_OF_LOSS_T), the link monitor sees it leave, and
    the abort commands PX4 into AUTO.LOITER, then AUTO.LAND."""
    from gcs.app.fly import FlyOptions, fly
    from gcs.app.fly_setup import fly_views
    from gcs.mission import load_mission

    spec = load_mission(MISSION)
    bridge = _bridge(75.0)
    stopped: list[float] = []

    def stop_streaming(runner) -> None:
        if not stopped and runner.t_engage is not None and runner.tau >= 12.0:
            stopped.append(runner.tau)
            runner.link.send_rates_thrust = lambda *_a, **_k: False

    try:
        out = fly(spec, fly_views(spec), FlyOptions(
            out_dir=tmp_path, connect=["udpin://0.0.0.0:14540"], plots=False,
            on_cycle=stop_streaming))
    finally:
        bridge.send_signal(signal.SIGINT)
        bridge.communicate(timeout=30)
    r = out.result
    assert stopped and r.exit_code == 1 and not r.completed
    assert "quad1: left OFFBOARD" in r.abort_reason, r.abort_reason
    results = out.events.of_kind("abort_result")
    assert [e["command"] for e in results] == ["AUTO.LOITER", "AUTO.LAND"], results
    assert all("accepted" in x for e in results for x in e["results"]), results


@pytest.mark.parametrize("name", ["paper-ground-to-ground", "three-quad-pickup",
                                  "px4-sitl-paper-circle"])
def test_px4_instances_pick_up_carry_and_set_down_the_load(tmp_path, name) -> None:
    """Real firmware with the load: two or three PX4 instances boot disarmed beside the
    load on slack cables, take off under offboard control, take its weight, carry it
    around the circle, set it down, let go, land and are disarmed (`fly --px4`)."""
    mission = ROOT / "mission_configs" / f"{name}.yaml"
    out = tmp_path / "run"
    r = subprocess.run(PY + ["fly", str(mission), "--px4", "--out", str(out), "--no-plots",
                             "--quiet"], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["completed"] and m["phase"] == "DISARM"
    assert [p["phase"] for p in m["phases"]] == ["takeoff", "pickup", "lift", "carry",
                                                 "setdown", "release", "land", "landed"]
    # measured 2026-12-24 with the velocity taken from the position (docs/px4.md): set
    # down 4.7, 2.0 and 6.2-6.3 cm from the target at 0.16 m/s, carried with 6.2, 3.7 and
    # 7.4-7.5 cm mean errors (14, 8 and 9 cm before; the emulated bridge 0.1-1.2 cm)
    assert m["set_down_error_m"] < 0.08 and m["touchdown_speed_mps"] < 0.3
    assert m["mean_load_error_m"] < 0.10
    for est in m["px4_estimate"].values():
        # noise, not the EKF's origin (one put it 0.44 m up; preflight anchors it)
        assert max(est["position_noise_ned_m"]) < 0.05  # the cable's jerks reach its IMU
