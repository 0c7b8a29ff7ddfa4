"""Socket-free checks of the autopilot's pieces (the engine drives them in the
other tests through real UDP)."""

from __future__ import annotations

import numpy as np
import pytest

from sim_bridge.autopilot.mavlink_io import LinkCodec, mavlink
from sim_bridge.autopilot.modes import Mode, mode_from_custom, mode_from_request
from sim_bridge.autopilot.params import (
    PARAM_TYPE_INT32,
    PARAM_TYPE_REAL32,
    ParamStore,
    default_definitions,
    float_to_wire,
    wire_to_value,
)
from sim_bridge.autopilot.statustext import StatusTexts
from sim_bridge.autopilot.telemetry import StreamSchedule
from sim_bridge.autopilot.vehicle import VehicleModel
from sim_bridge.runtime.engine import Engine
from sim_bridge.runtime.presets import ground_vehicles

M = mavlink


def test_custom_and_base_modes_are_px4s():
    assert Mode.OFFBOARD.custom_mode == 393216
    assert Mode.POSCTL.custom_mode == 196608
    assert Mode.AUTO_LOITER.custom_mode == 50593792
    assert Mode.AUTO_RTL.custom_mode == 84148224
    assert Mode.AUTO_LAND.custom_mode == 100925440
    assert (Mode.AUTO_LOITER.base_mode(False), Mode.AUTO_LOITER.base_mode(True)) == (0x1D, 0x9D)
    assert (Mode.OFFBOARD.base_mode(False), Mode.OFFBOARD.base_mode(True)) == (0x01, 0x81)
    assert Mode.POSCTL.base_mode(True) == 0xD1
    assert mode_from_request(4, 6) is Mode.AUTO_LAND and mode_from_request(6, 3) is Mode.OFFBOARD
    assert mode_from_request(9, 0) is None and mode_from_request(float("nan"), 0) is None
    assert all(mode_from_custom(m.custom_mode) is m for m in Mode)


def test_int_params_travel_bytewise():
    assert float_to_wire(1, PARAM_TYPE_INT32) == pytest.approx(1.4e-45, rel=0.01)
    for v in (0, 1, 7, 250, -1):
        assert wire_to_value(float_to_wire(v, PARAM_TYPE_INT32), PARAM_TYPE_INT32) == v
    assert wire_to_value(float_to_wire(0.5, PARAM_TYPE_REAL32), PARAM_TYPE_REAL32) == 0.5


def test_param_store_ranges_and_refusals():
    seen = []
    store = ParamStore(default_definitions(), {"COM_OF_LOSS_T": 0.5},
                       on_change=lambda n, v: seen.append((n, v)))
    assert store["COM_OF_LOSS_T"] == 0.5
    assert store.set("COM_OBL_RC_ACT", 4) and store["COM_OBL_RC_ACT"] == 4
    assert not store.set("COM_OBL_RC_ACT", 9) and store["COM_OBL_RC_ACT"] == 4
    assert not store.set("COM_OF_LOSS_T", float("nan"))
    assert seen == [("COM_OBL_RC_ACT", 4)]
    h = store.hash_check()
    store.set("MPC_THR_HOVER", 0.45)
    assert store.hash_check() != h
    with pytest.raises(ValueError, match="params.NOPE"):
        ParamStore(default_definitions(), {"NOPE": 1})


def test_stream_schedule_intervals_and_no_burst_after_a_stall():
    s = StreamSchedule({"ATTITUDE": 100.0, "HEARTBEAT": 1.0})
    assert sorted(s.pop_due(0)) == ["ATTITUDE", "HEARTBEAT"]
    assert s.pop_due(5_000) == [] and s.pop_due(10_000) == ["ATTITUDE"]
    assert s.pop_due(500_000) == ["ATTITUDE"]  # stalled 0.5 s: one message, not fifty
    assert s.earliest() == 510_000
    s.set_interval("ATTITUDE", -1, 600_000)
    assert s.interval_of("ATTITUDE") == -1 and s.pop_due(700_000) == []
    s.set_interval("ATTITUDE", 0, 700_000)
    assert s.interval_of("ATTITUDE") == 10_000 and s.pop_due(700_000) == ["ATTITUDE"]


def test_statustext_chunks_like_px4():
    texts = StatusTexts()
    chunks = texts.make("Arming denied: Resolve system health failures first", 2)
    assert [bytes(c.text, "ascii") if isinstance(c.text, str) else c.text for c in chunks] == [
        b"Arming denied: Resolve system health failures firs", b"t\t"]
    assert {c.id for c in chunks} == {1} and [c.chunk_seq for c in chunks] == [0, 1]
    assert texts.make("Takeoff detected", 6)[0].id == 2


@pytest.mark.parametrize("f", [0.0, 0.3, 1.0])
def test_normalized_collective_inverts_the_thrust_model(f):
    model = VehicleModel(mass=1.0, motor_thrust_max=5.0, gravity=9.81)
    for u in (0.1, 0.49, 0.9):
        thrust = 5.0 * (f * u * u + (1 - f) * u)
        assert model.normalized_collective(np.full(4, thrust), f) == pytest.approx(u)


def _engine_and_link():
    s = ground_vehicles(1)
    eng = Engine(*s.args())
    gcs, rx = LinkCodec(255, 190), LinkCodec(1, 1)

    def send(msg):
        for m in rx.decode(gcs.encode(msg)):
            eng.handle(0, 0, m)
        return eng.autopilots[0].take_outbox(0)
    return eng, send


def test_timesync_ping_and_requests_are_answered():
    eng, send = _engine_and_link()
    eng.advance_to(1234)
    eng.autopilots[0].take_outbox(0)
    (ts,) = send(M.MAVLink_timesync_message(0, 42))
    assert (ts.tc1, ts.ts1) == (1_234_000_000, 42)
    assert send(M.MAVLink_timesync_message(5, 42)) == []  # a reply is not answered
    (ping,) = send(M.MAVLink_ping_message(99, 7, 0, 0))
    assert (ping.time_usec, ping.seq, ping.target_system, ping.target_component) == (99, 7, 255,
                                                                                      190)
    for msg_id, mtype in ((242, "HOME_POSITION"), (147, "BATTERY_STATUS"),
                          (32, "LOCAL_POSITION_NED")):
        out = send(M.MAVLink_command_long_message(1, 1, 512, 0, msg_id, 0, 0, 0, 0, 0, 0))
        assert [m.get_type() for m in out] == [mtype, "COMMAND_ACK"]
    (count,) = send(M.MAVLink_mission_request_list_message(1, 1, 0))
    assert count.count == 0


def test_outgoing_frames_are_numbered():
    codec = LinkCodec(1, 1)
    msg = M.MAVLink_heartbeat_message(2, 12, 0, 0, 3, 3)
    assert [codec.encode(msg)[4] for _ in range(258)][-4:] == [254, 255, 0, 1]


def test_decode_never_raises_on_garbage():
    codec = LinkCodec(1, 1)
    rng = np.random.default_rng(1)
    for _ in range(2000):
        data = bytes(rng.integers(0, 256, int(rng.integers(1, 120)), dtype=np.uint8))
        assert isinstance(codec.decode(b"\xfd" + data), list)
