"""Vehicle status from MAVLink messages and the run model's folding of rows/events."""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import common as mavlink

from gcs.link.px4_modes import custom_mode
from gcs.tui.followers import TlogRecord
from gcs.tui.model import RunModel, event_text
from gcs.tui.vehicles import VehicleTracker
from gcs.tui.widgets import delay_text

GCS = 255


def _msg(sysid: int, msg: object) -> object:
    """A message as decoded from the wire (so its source system is set)."""
    mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=1)
    return mav.decode(bytearray(msg.pack(mav)))


def _heartbeat(armed: bool, mode: str) -> object:
    flags = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    flags |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED if armed else 0
    return mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_QUADROTOR,
                                             mavlink.MAV_AUTOPILOT_PX4, flags,
                                             custom_mode(mode), 4, 3)


def test_tracker_folds_telemetry_and_sent_setpoints() -> None:
    tr = VehicleTracker(GCS)
    assert tr.feed(100.0, _msg(1, _heartbeat(False, "POSCTL"))) is None
    line = tr.feed(100.5, _msg(1, _heartbeat(True, "OFFBOARD")))
    assert line == "vehicle 1: ARMED (OFFBOARD)"
    v = tr.vehicles[1]
    assert v.mode == "OFFBOARD" and v.armed is True
    assert math.isclose(v.link_age(101.0), 0.5)
    roll, pitch = 0.3, -0.4
    tr.feed(100.6, _msg(1, mavlink.MAVLink_attitude_message(0, roll, pitch, 1.0, 0, 0, 0)))
    assert math.isclose(v.link_age(101.0), 0.4)  # any frame counts, not only heartbeats
    assert math.isclose(v.tilt_deg, math.degrees(math.acos(math.cos(roll) * math.cos(pitch))),
                        rel_tol=1e-5)
    sys_status = mavlink.MAVLink_sys_status_message(0, 0, 0, 0, 15800, -1, 73, 0, 0, 0, 0, 0, 0)
    tr.feed(100.7, _msg(1, sys_status))
    assert v.battery_pct == 73 and math.isclose(v.battery_v, 15.8)
    sp = mavlink.MAVLink_set_attitude_target_message(0, 1, 1, 0, [1, 0, 0, 0], 0, 0, 0, 0.62)
    tr.feed(100.8, _msg(GCS, sp))
    assert math.isclose(v.thrust_pct, 62.0, rel_tol=1e-5)
    cmd = mavlink.MAVLink_command_long_message(1, 1, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0,
                                               0, 0, 0, 0, 0, 0, 0)
    assert tr.feed(100.9, _msg(GCS, cmd)) == "-> vehicle 1: COMPONENT_ARM_DISARM (0, 0)"
    set_mode = mavlink.MAVLink_command_long_message(1, 1, mavlink.MAV_CMD_DO_SET_MODE, 0,
                                                    1, 4, 3, 0, 0, 0, 0)
    assert tr.feed(100.9, _msg(GCS, set_mode)) == "-> vehicle 1: DO_SET_MODE AUTO.LOITER"
    step = mavlink.MAVLink_command_long_message(1, 1, mavlink.MAV_CMD_USER_2, 0,
                                                0, 0, 0, 0, 0, 0, 0)
    assert tr.feed(100.9, _msg(GCS, step)) is None  # the bridge's lockstep: not an event
    ack = mavlink.MAVLink_command_ack_message(mavlink.MAV_CMD_COMPONENT_ARM_DISARM,
                                              mavlink.MAV_RESULT_ACCEPTED)
    assert tr.feed(101.0, _msg(1, ack)) == "vehicle 1: COMPONENT_ARM_DISARM ACCEPTED"
    # the ground station's own heartbeat is not a vehicle
    gcs_hb = mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_GCS,
                                               mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0, 3)
    tr.feed(101.0, _msg(GCS, gcs_hb))
    assert sorted(tr.vehicles) == [1]


def test_model_rows_events_and_vehicle_rows() -> None:

    m = RunModel(2, 10.0, ["quad1", "quad2"], GCS)
    m.add_row({"t": 2.5, "e_l_norm": 0.3, "T_0": 3.0, "T_1": 3.1, "thrust_norm_0": 0.5,
               "thrust_norm_1": 0.55, "tilt_0_deg": 10.0, "age_0": 0.052, "uplink_0": 0.05})
    assert m.elapsed == 2.5 and m.remaining == 7.5 and m.tensions() == [3.0, 3.1]
    rows = m.vehicle_rows(None)
    # no MAVLink yet: the commanded thrust and tilt of the time series
    assert rows[0]["thrust"] == 50.0 and rows[0]["tilt"] == 10.0
    assert math.isnan(rows[1]["tilt"])  # column missing: unknown, not an error
    # what the link measured (fly): shown as sample age + uplink delay
    assert delay_text(rows[0]) == "52+50 ms" and delay_text(rows[1]) == "-"
    m.add_event({"t": 1.0, "from": "ARMING", "to": "TRACKING"})
    assert m.phase == "TRACKING"
    assert m.take_new_events() == ["   1.00  ARMING -> TRACKING"]
    assert m.take_new_events() == []
    m.add_tlog(50.0, _msg(2, _heartbeat(True, "OFFBOARD")))
    rows = m.vehicle_rows(50.2)
    assert rows[0]["name"] == "quad1 (2)" and rows[0]["mode"] == "OFFBOARD"
    assert math.isclose(rows[0]["link"], 0.2)


def test_event_text_without_known_keys() -> None:
    assert event_text({"t": 1, "kind": "abort", "vehicles": 2}) == "kind=abort, vehicles=2"
    assert event_text({"state": "LANDING", "reason": "operator"}) == "phase LANDING: operator"
    # the shapes gcs.runner.events writes
    assert event_text({"t": 2.0, "event": "phase", "phase": "FLY", "previous": "ARM",
                       "reason": "armed"}) == "ARM -> FLY: armed"
    assert event_text({"t": 3.0, "event": "abort_command", "command": "AUTO.LAND",
                       "vehicles": [0, 1]}) == "abort_command: command=AUTO.LAND, vehicles=[0, 1]"


def _record(sysid: int, msg: object, t: float) -> TlogRecord:
    mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=1)
    return TlogRecord(t, bytes(msg.pack(mav)))


def test_tracker_records_fast_paths() -> None:
    """The frequent frames read from the bytes give what decoding would."""
    tr = VehicleTracker(GCS)
    tr.feed_record(_record(1, _heartbeat(True, "OFFBOARD"), 10.0))
    roll, pitch, yaw = 0.2, -0.3, 1.2
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp_ = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    q = (cr * cp * cy + sr * sp_ * sy, sr * cp * cy - cr * sp_ * sy,
         cr * sp_ * cy + sr * cp * sy, cr * cp * sy - sr * sp_ * cy)
    aq = mavlink.MAVLink_attitude_quaternion_message(0, *q, 0, 0, 0)
    assert tr.feed_record(_record(1, aq, 10.5)) is None
    v = tr.vehicles[1]
    assert math.isclose(v.tilt_deg, math.degrees(math.acos(math.cos(roll) * math.cos(pitch))),
                        rel_tol=1e-5)
    assert math.isclose(v.link_age(11.0), 0.5)
    bad = mavlink.MAVLink_attitude_quaternion_message(0, 3.0, 0, 0, 0, 0, 0, 0)
    tr.feed_record(_record(1, bad, 10.6))
    assert math.isclose(v.tilt_deg, math.degrees(math.acos(math.cos(roll) * math.cos(pitch))),
                        rel_tol=1e-5)  # a non-unit quaternion is ignored
    sp = mavlink.MAVLink_set_attitude_target_message(0, 1, 1, 0, [1, 0, 0, 0], 0, 0, 0, 0.4)
    tr.feed_record(_record(GCS, sp, 10.7))
    assert math.isclose(v.thrust_pct, 40.0, rel_tol=1e-6)
    step_ack = mavlink.MAVLink_command_ack_message(mavlink.MAV_CMD_USER_2,
                                                   mavlink.MAV_RESULT_ACCEPTED)
    assert tr.feed_record(_record(1, step_ack, 10.8)) is None
    mode_ack = mavlink.MAVLink_command_ack_message(mavlink.MAV_CMD_DO_SET_MODE,
                                                   mavlink.MAV_RESULT_ACCEPTED)
    assert tr.feed_record(_record(1, mode_ack, 10.9)) == "vehicle 1: DO_SET_MODE ACCEPTED"
