"""``cooplift bridge --view``: the simulator's ground truth, sampled on its loop thread."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from rerun.chunk import RrdReader

from gcs.app.bridge_view import PERIOD_S, attach_view, truth_record
from gcs.app.fly_setup import bridge_setup, fly_views
from gcs.mission import load_mission
from sim_bridge.runtime.engine import Engine

MISSION = Path(__file__).resolve().parents[2] / "mission_configs" / "paper-circle.yaml"


def _engine() -> tuple[Engine, object]:
    spec = load_mission(MISSION)
    return Engine(*bridge_setup(spec, fly_views(spec))), spec


def test_the_bridge_view_samples_the_truth_at_its_period(tmp_path) -> None:
    engine, spec = _engine()
    path = tmp_path / "bridge.rrd"
    view = attach_view(SimpleNamespace(engine=engine), spec, str(path))
    seconds = 2.0
    engine.advance_to(int(round(seconds / engine.dt)))
    view.close()
    assert engine.observer_error is None
    rows = Counter()
    for chunk in RrdReader(path).stream():
        if not chunk.is_static:
            rows[chunk.entity_path.lstrip("/")] += chunk.num_rows
    samples = rows["world/vehicle/0"]
    assert abs(samples - seconds / PERIOD_S) <= 1
    for entity in ("world/vehicle/1", "world/cables", "world/load", "plots/tension",
                   "plots/thrust", "plots/tilt"):
        assert rows[entity] == samples, entity
    # no reference on the bridge: no target, no load error
    assert rows["world/load/target"] == 0 and rows["plots/load_error"] == 0


def test_a_truth_record_is_the_plant(tmp_path) -> None:
    engine, _ = _engine()
    engine.advance_to(50)
    rec = truth_record(engine)
    st = engine.plant
    np.testing.assert_allclose(rec.x_quad, st.quad_positions())
    np.testing.assert_allclose(rec.tensions, st.tensions)
    np.testing.assert_allclose(rec.thrust_n, np.sum(st.state.motor_thrust, axis=1))
    # hovering with the scheduled cable angles: near level, holding weight plus the load
    assert np.all(rec.tilt_deg < 10.0)
    weight = sum(q.mass for q in st.physics.quads) + st.physics.load_mass
    assert rec.thrust_n.sum() > 0.9 * weight * st.physics.gravity


def test_a_failing_observer_is_dropped_and_said(tmp_path) -> None:
    engine, _ = _engine()

    def broken(_engine):
        raise RuntimeError("viewer went away")

    engine.observe(broken, 0.01)
    engine.advance_to(100)
    assert "viewer went away" in engine.observer_error


def test_cooplift_bridge_view_writes_the_truth_until_stopped(tmp_path) -> None:
    """The command line: ``cooplift bridge M --view FILE.rrd`` in real time, stopped by
    SIGTERM after about 2 s, leaves a recording of what it simulated."""
    import signal
    import subprocess
    import sys
    import time

    from support.ports import free_port_bases

    base, remote, mocap = free_port_bases(3, 4)
    path = tmp_path / "bridge.rrd"
    proc = subprocess.Popen(
        [sys.executable, "-m", "gcs", "bridge", str(MISSION), "--realtime", "--view", str(path),
         "--port-base", str(base), "--gcs-port-base", str(remote), "--mocap-port", str(mocap)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        end = time.monotonic() + 120
        while time.monotonic() < end:  # the endpoints line: the loop runs
            line = proc.stdout.readline()
            if "load tracker" in line or not line:
                break
        time.sleep(2.0)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    rows = Counter()
    for chunk in RrdReader(path).stream():
        if not chunk.is_static:
            rows[chunk.entity_path.lstrip("/")] += chunk.num_rows
    assert 1.0 / PERIOD_S <= rows["world/vehicle/0"] <= 4.0 / PERIOD_S  # 1-4 s at 50 Hz
    assert rows["world/cables"] == rows["world/vehicle/0"]
