"""controller.setpoint_mode: attitude: the ground sends R*_i and thrust; the emulated
PX4 closes the attitude with its own P loop (MC_ROLL_P 6.5). Flown in lockstep, and
refused by ``sim`` in one line (its plant takes body rates)."""

from __future__ import annotations

import json

from conftest import fly_mission, mission_variant
from pymavlink import mavutil

from gcs.app.cli import main


def test_attitude_mode_flies_the_circle_through_px4s_attitude_loop(tmp_path, capsys) -> None:
    path = mission_variant(tmp_path, "paper-circle", controller={"setpoint_mode": "attitude"})
    out = fly_mission(path, tmp_path / "fly", duration_s=10.0)
    assert out.result.exit_code == 0, out.result.abort_reason
    m = json.loads((tmp_path / "fly" / "metrics.json").read_text())
    # PX4's attitude loop has no r*' feed-forward: it tracks far worse than the rate law
    # (docs/reliability.md); bounded, not converged
    assert m["final_load_error_m"] < 0.8
    log = mavutil.mavlink_connection(str(tmp_path / "fly" / "flight.tlog"), dialect="common")
    masks = set()
    while (msg := log.recv_match(type="SET_ATTITUDE_TARGET")) is not None:
        masks.add(msg.type_mask)
    assert 7 in masks  # the flight's setpoints carry the attitude
    assert main(["sim", str(path), "--out", str(tmp_path / "sim")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "setpoint_mode: 'attitude'" in err
