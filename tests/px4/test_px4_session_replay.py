"""The PX4 bridge's simulator side held to a recorded session with real PX4 v1.16 (no PX4
needed; CI runs it). ``tests/data/px4-session/``: ``cooplift fly free-flying-quad.yaml
--px4 --duration 3`` on 2026-12-24, both directions of the simulator link as tlogs
stamped with the simulator's time (``--sim-tlog``), and the ground station's link
(``flight.tlog``). A client plays PX4: it opens with PX4's recorded first frames, and at
each HIL_SENSOR answers with what PX4 sent at that instant; the bridge must then send
again, field for field, the sensors it sent to the real firmware: the same physics from
the same rotor commands, the same noise, the same HIL timing. A change to any of them
shows here; re-record with a PX4 build (docs/px4.md) when it is meant."""

from __future__ import annotations

import gzip
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavutil
from support.px4_peer import Px4Peer, free_tcp_port

from gcs.app.fly_setup import fly_views, ground_start
from gcs.mission import load_mission
from sim_bridge.px4.loop import HilConfig, Px4InTheLoop
from sim_bridge.px4.sensors import SensorConfig

DATA = Path(__file__).resolve().parents[1] / "data" / "px4-session"
SENSOR_FIELDS = ("xacc", "yacc", "zacc", "xgyro", "ygyro", "zgyro", "xmag", "ymag", "zmag",
                 "abs_pressure", "pressure_alt", "temperature", "fields_updated")
GPS_FIELDS = ("lat", "lon", "alt", "eph", "epv", "vel", "vn", "ve", "vd", "fix_type")


def _frames(path: Path, tmp: Path) -> list:
    raw = tmp / path.name.removesuffix(".gz")
    raw.write_bytes(gzip.decompress(path.read_bytes()))
    log = mavutil.mavlink_connection(str(raw), dialect="common")
    out = []
    while (m := log.recv_match()) is not None:
        out.append((round(m._timestamp * 1e6), m))
    return out


def _recorded_px4(port: int, frames: list) -> Px4Peer:
    """PX4's side, replayed: each recorded frame goes out at the step it was received in."""
    by_step: dict[int, list[bytes]] = defaultdict(list)
    for stamp, m in frames:
        by_step[stamp].append(m.get_msgbuf())
    opening = b"".join(by_step.pop(min(by_step)))
    last = max(by_step)
    return Px4Peer(port, opening, lambda m: b"".join(by_step.pop(m.time_usec, [])),
                   lambda m: m.time_usec >= last)


@pytest.mark.timeout(120)
def test_the_simulator_side_sends_again_what_real_px4_received(tmp_path) -> None:
    spec = load_mission(DATA / "mission.yaml")
    fv = fly_views(spec)
    physics = fv.physics
    port = free_tcp_port()
    loop = Px4InTheLoop(physics, fv.rate_loops, ground_start(spec, physics),
                        HilConfig(speed=None, seed=spec.simulation.seed, sensors=SensorConfig(),
                                  port_base=port))
    sent_then = _frames(DATA / "sim-0-to-px4.tlog.gz", tmp_path)
    px4 = _recorded_px4(port, _frames(DATA / "sim-0-from-px4.tlog.gz", tmp_path))
    px4.start()
    try:
        assert loop.connect(10.0) == []
        last = max(stamp for stamp, _ in sent_then)
        while loop.t_us < last and px4.is_alive():
            loop.step()
    finally:
        px4.join(10)
        loop.close()
    assert px4.error is None, px4.error
    then = {(m.get_type(), m.time_usec): m for _, m in sent_then}
    now = [m for m in px4.received if m.get_type() in ("HIL_SENSOR", "HIL_GPS")]
    assert len(now) >= 0.99 * len(then)
    armed = [m for _, m in _frames(DATA / "sim-0-from-px4.tlog.gz", tmp_path)
             if m.get_type() == "HIL_ACTUATOR_CONTROLS" and m.mode & 128]
    assert len(armed) > 1000  # the recorded flight: armed, took off and flew the circle
    worst = 0.0
    for m in now:
        ref = then[(m.get_type(), m.time_usec)]
        names = SENSOR_FIELDS if m.get_type() == "HIL_SENSOR" else GPS_FIELDS
        a = np.array([float(getattr(m, f)) for f in names])
        b = np.array([float(getattr(ref, f)) for f in names])
        worst = max(worst, float(np.max(np.abs(a - b) / (1.0 + np.abs(b)))))
    assert worst < 1e-6, f"the sensors differ from the recorded session by {worst:g}"
