"""The link fed the frames a real PX4 v1.16.0 SITL sent (reference capture), over UDP:
modes, armed state, reassembled refusal texts, and ODOMETRY agreeing with
LOCAL_POSITION_NED."""

from __future__ import annotations

import socket
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavutil

from gcs.link import GroundLink, LinkConfig, ManualClock, VehicleEndpoint
from gcs.link.telemetry import decode_local_position, decode_odometry

CAPTURE = Path(__file__).resolve().parents[3] / "shared/reference/px4-sitl-1.16-offboard.tlog"
TYPES = {"HEARTBEAT", "STATUSTEXT", "COMMAND_ACK", "ATTITUDE_QUATERNION", "LOCAL_POSITION_NED",
         "ODOMETRY", "AUTOPILOT_VERSION", "EXTENDED_SYS_STATE"}

pytestmark = pytest.mark.skipif(not CAPTURE.exists(), reason="reference capture not present")


@pytest.fixture(scope="module")
def px4_frames() -> list[tuple[float, object]]:
    log = mavutil.mavlink_connection(str(CAPTURE))
    out, t0 = [], None
    while (m := log.recv_match()) is not None:
        t0 = m._timestamp if t0 is None else t0
        if m.get_srcSystem() == 1 and m.get_type() in TYPES:
            out.append((m._timestamp - t0, m))
    return out


def test_replayed_px4_session_decodes_as_the_behaviour_doc_says(px4_frames) -> None:
    port = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    port.bind(("127.0.0.1", 0))
    g = port.getsockname()[1]
    port.close()
    clock = ManualClock()
    link = GroundLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g}"),),
                                 telemetry_rates_hz={}), clock=clock)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    modes, armed_seen = [], False
    try:
        link.open()
        v = link.vehicles[0]
        for k in range(0, len(px4_frames), 16):  # 16 frames per datagram, in order
            batch = px4_frames[k:k + 16]
            tx.sendto(b"".join(bytes(m.get_msgbuf()) for _, m in batch), ("127.0.0.1", g))
            clock.set(max(clock.now(), batch[-1][0]))
            link.poll()
            if v.mode is not None and (not modes or modes[-1] != v.mode):
                modes.append(v.mode)
            armed_seen = armed_seen or bool(v.armed)
        link.poll()
        assert v.found and v.sysid == 1
        assert v.autopilot is not None and v.autopilot.flight_sw == "1.16.0"
        for seq in (["AUTO.LOITER", "OFFBOARD"], ["OFFBOARD", "POSCTL", "OFFBOARD"],
                    ["OFFBOARD", "AUTO.LAND"]):
            assert any(modes[i:i + len(seq)] == seq for i in range(len(modes))), modes
        assert armed_seen
        texts = [s.text for s in v.texts]
        for expected in ("Arming denied: Resolve system health failures first",
                         "Armed by external command", "Failsafe activated",
                         "Disarming denied: not landed", "Disarmed by landing"):
            assert expected in texts, texts
        assert not any(t.endswith("\t") for t in texts)
        failsafe = next(s for s in v.texts if s.text == "Failsafe activated")
        assert abs(failsafe.t - 70.169) < 0.05  # behaviour doc, scenario 6
        assert v.telemetry.counts["ODOMETRY"] > 6000
    finally:
        tx.close()
        link.close()


def test_px4_odometry_velocity_matches_local_position(px4_frames) -> None:
    lpn = [(m.time_boot_ms, decode_local_position(m, 0.0)) for _, m in px4_frames
           if m.get_type() == "LOCAL_POSITION_NED"]
    stamps = np.array([ms for ms, _ in lpn])
    worst, n = 0.0, 0
    for _, m in px4_frames:
        if m.get_type() != "ODOMETRY":
            continue
        d = decode_odometry(m, 0.0)
        assert d.problem == "" and d.position is not None
        ms = m.time_usec // 1000
        j = int(np.argmin(np.abs(stamps - ms)))
        if abs(stamps[j] - ms) <= 2:  # same estimator sample
            worst = max(worst, float(np.max(np.abs(d.position.v - lpn[j][1].v))))
            n += 1
    assert n > 1000 and worst < 0.05, (n, worst)
