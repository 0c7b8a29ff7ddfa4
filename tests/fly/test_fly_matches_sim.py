"""`cooplift fly` in lockstep reaches the result of `cooplift sim` on the paper circle.

Both run the same ControlCycle, the same emulated rate loop and the same physics;
fly gathers its measurements from MAVLink telemetry (float32 on the wire) and
applies its setpoints through the emulated PX4 over real UDP, after holding in
AUTO.LOITER while streaming and switching to OFFBOARD.
"""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import MISSIONS, fly_mission


def test_paper_circle_fly_matches_sim(tmp_path) -> None:
    mission = MISSIONS / "paper-circle.yaml"
    sim_dir = tmp_path / "sim"
    subprocess.run([sys.executable, "-m", "gcs", "sim", str(mission), "--out", str(sim_dir),
                    "--no-plots", "--quiet"], check=True, timeout=120)
    sim = json.loads((sim_dir / "metrics.json").read_text())
    out = fly_mission(mission, tmp_path / "fly")
    fly = json.loads((tmp_path / "fly" / "metrics.json").read_text())
    assert out.result.exit_code == 0, out.result.abort_reason
    assert fly["completed"] and fly["abort_reason"] is None
    assert fly["sim_seconds"] >= 29.9
    assert abs(fly["final_load_error_m"] - sim["final_load_error_m"]) < 0.002, (fly, sim)
    assert fly["final_load_error_m"] < 0.01
    # every cycle of the reference sent a setpoint to each vehicle, none was late
    assert fly["setpoints_sent"] >= 2 * 3000
    assert fly["pacing"]["stalls"] == 0
    # metrics carry sim's keys plus fly's own
    assert set(sim) - {"completed"} <= set(fly)
    for key in ("abort_reason", "setpoints_sent", "telemetry_gaps"):
        assert key in fly
