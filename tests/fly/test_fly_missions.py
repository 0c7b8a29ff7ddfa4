"""Missions flown end to end over real UDP against the bridge in lockstep, and what
`cooplift fly` leaves behind (tlog readable by pymavlink, events, time series)."""

from __future__ import annotations

import csv
import json

from conftest import MISSIONS, fly_mission, mission_variant
from pymavlink import mavutil


def _phases(out) -> list[str]:
    return [e["phase"] for e in out.events.events if e["event"] == "phase"]


def test_free_flying_baseline_completes_and_logs_are_readable(tmp_path) -> None:
    out = fly_mission(MISSIONS / "paper-circle-free-flying.yaml", tmp_path, duration_s=4.0)
    assert out.result.exit_code == 0, out.result.abort_reason
    assert _phases(out) == ["CONNECT", "PREFLIGHT", "STREAM", "OFFBOARD", "ARM", "FLY", "END",
                            "DONE"]
    # airborne and armed already: OFFBOARD engages, the ARM phase has nothing to do
    arm = [e for e in out.events.events if e["event"] == "phase" and e["phase"] == "FLY"][0]
    assert arm["reason"] == "all armed already"
    # the tlog has both directions: our setpoints and the vehicles' telemetry
    log = mavutil.mavlink_connection(str(tmp_path / "flight.tlog"))
    kinds: dict[tuple[int, str], int] = {}
    while (m := log.recv_match()) is not None:
        key = (m.get_srcSystem(), m.get_type())
        kinds[key] = kinds.get(key, 0) + 1
    assert kinds[(255, "SET_ATTITUDE_TARGET")] == out.result.setpoints_sent
    assert kinds[(1, "ATTITUDE_QUATERNION")] > 300 and kinds[(2, "LOCAL_POSITION_NED")] > 300
    assert kinds[(100, "ODOMETRY")] > 300  # the load tracker
    # events: one JSON object per line; the time series has one row per cycle flown
    lines = (tmp_path / "events.jsonl").read_text().splitlines()
    assert [json.loads(x)["event"] for x in lines][-1] == "phase"
    rows = list(csv.DictReader((tmp_path / "timeseries.csv").open()))
    assert len(rows) == 400 and float(rows[-1]["t"]) == 3.99
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["completed"] and metrics["abort_reason"] is None
    assert metrics["mean_load_error_m"] < 2.0


def test_single_quad_slung_load_completes(tmp_path) -> None:
    out = fly_mission(MISSIONS / "single-quad-slung-load.yaml", tmp_path, duration_s=6.0)
    assert out.result.exit_code == 0, out.result.abort_reason
    m = out.metrics
    assert m["completed"] and m["sim_seconds"] > 5.9
    # the offset start (0.87 m away) is being corrected
    rows = list(csv.DictReader((tmp_path / "timeseries.csv").open()))
    assert float(rows[-1]["e_l_norm"]) < 0.5 * float(rows[0]["e_l_norm"])


def test_free_flying_quad_takes_off_from_the_ground_lands_and_disarms(tmp_path) -> None:
    path = mission_variant(tmp_path, "free-flying-quad", duration_s=4.0,
                           initial={"ground_start": True}, end={"action": "land"})
    out = fly_mission(path, tmp_path / "out")
    assert out.result.exit_code == 0, out.result.abort_reason
    assert _phases(out) == ["CONNECT", "PREFLIGHT", "STREAM", "OFFBOARD", "ARM", "TAKEOFF",
                            "FLY", "END", "DISARM", "DONE"]
    anchored = out.events.of_kind("anchored")[0]
    assert abs(anchored["standing"][2]) < 0.05  # it stood on the ground
    assert out.result.takeoff_s > 1.0
    arming = out.events.of_kind("arming")
    assert arming and arming[0]["vehicles"] == [0]
    rows = list(csv.DictReader((tmp_path / "out" / "timeseries.csv").open()))
    z = [float(r["x_Q_0_z"]) for r in rows]
    assert z[0] > -0.05 and min(z) < -2.5  # from the ground up to the circle at 3 m
    # after the take-off segment the vehicle is on the mission's circle
    assert out.metrics["final_load_error_m"] < 0.1
    ap = out.bridge.engine.autopilots[0]
    assert not ap.armed  # landed and disarmed
