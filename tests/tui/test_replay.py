"""Replay of a past run: the time series, events and MAVLink frames come back on
one run-time axis, at the replay clock's pace."""

from __future__ import annotations

import json
import struct
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from gcs.clock import ManualClock
from gcs.link.px4_modes import custom_mode
from gcs.tui.model import RunModel
from gcs.tui.sources import ReplaySettings, ReplaySource, past_runs, run_shape

T0_UNIX = 1_800_000_000.0


def _run_dir(root: Path) -> Path:
    """A fly-like run: engaged at run time 1 s, done at 4 s; mission-time rows 0..2 s;
    tlog spanning 2 s of wall time (a lockstep run at twice real time)."""
    d = root / "paper-circle-bridge-1"
    d.mkdir(parents=True)
    rows = ["t,e_l_norm,T_0,T_1"] + [f"{t},{1.0 - 0.4 * t},3,3" for t in (0.0, 1.0, 2.0)]
    (d / "timeseries.csv").write_text("\n".join(rows) + "\n")
    events = [{"t": 0.0, "event": "phase", "phase": "CONNECT", "previous": None},
              {"t": 1.0, "event": "engaged", "tau": 0.0},
              {"t": 1.0, "event": "phase", "phase": "FLY", "previous": "ARM"},
              {"t": 4.0, "event": "phase", "phase": "DONE", "previous": "FLY"}]
    (d / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in events))
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    blob = b""
    for k, mode in enumerate(["POSCTL", "OFFBOARD", "OFFBOARD", "AUTO.LOITER", "AUTO.LAND"]):
        hb = mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_QUADROTOR,
                                               mavlink.MAV_AUTOPILOT_PX4, 0, custom_mode(mode),
                                               4, 3)
        blob += struct.pack(">Q", int((T0_UNIX + 0.5 * k) * 1e6)) + bytes(hb.pack(mav))
    (d / "flight.tlog").write_bytes(blob)
    (d / "metrics.json").write_text(json.dumps({"mission": "paper-circle",
                                                "final_load_error_m": 0.2}))
    return d


def test_replay_puts_the_three_clocks_on_run_time(tmp_path: Path) -> None:
    d = _run_dir(tmp_path / "runs")
    assert past_runs(tmp_path / "runs") == [d]
    assert run_shape(d) == (2, 2.0)
    clock = ManualClock()
    model = RunModel(2, 2.0, ["quad1", "quad2"], 255)
    src = ReplaySource(model, d, clock, ReplaySettings(speed=1.0))
    assert src.end == 4.0
    src.poll()
    assert model.rows == 0 and model.phase == "CONNECT"
    assert model.tracker.vehicles[1].mode == "POSCTL"
    clock.advance(1.0)  # run time 1 s: engaged, mission time 0
    src.poll()
    assert model.rows == 1 and model.phase == "FLY"
    assert model.tracker.vehicles[1].mode == "OFFBOARD"  # wall 0.5 s = run time 1 s
    src.toggle_pause()
    clock.advance(5.0)
    src.poll()
    assert model.rows == 1 and not src.finished  # paused: nothing moves
    src.toggle_pause()
    src.change_speed(+1)
    assert src.speed == 2.0
    clock.advance(1.0)  # run time 3 s
    src.poll()
    assert model.rows == 3 and model.elapsed == 2.0
    assert model.tracker.vehicles[1].mode == "AUTO.LOITER"
    assert not src.finished and model.metrics is None
    clock.advance(1.0)
    src.poll()
    assert src.finished and model.phase == "DONE" and model.metrics["mission"] == "paper-circle"
    assert model.tracker.vehicles[1].mode == "AUTO.LAND"
