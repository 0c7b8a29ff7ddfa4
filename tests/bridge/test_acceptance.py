"""PX4's acceptance rules on real UDP sockets against the embedded bridge."""

from __future__ import annotations

import numpy as np
import pytest
from bridge_gcs_client import M, acks, last, texts

from sim_bridge.autopilot.params import float_to_wire
from sim_bridge.runtime.presets import ground_vehicles

OFFBOARD = 393216
POSCTL = 196608
LOITER = 50593792
LAND = 100925440
RTL = 84148224


def ground(base, remote, **kw):
    return ground_vehicles(1, port_base=base, remote_base=remote, **kw)


def arm_in_offboard(gcs, sink, thrust=0.6, steps=50):
    gcs.command(0, 1, M.MAV_CMD_DO_SET_MODE, 1, 6)
    gcs.run_steps(5, [1], {0: thrust}, sink)
    gcs.command(0, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    gcs.run_steps(steps, [1], {0: thrust}, sink)


def test_offboard_arming_refused_without_stream_accepted_with_one(start_bridge):
    bridge, gcs, _ = start_bridge(ground)
    got = []
    gcs.command(0, 1, M.MAV_CMD_DO_SET_MODE, 1, 6)
    gcs.run_steps(3, [1], sink=got)
    assert [a.result for a in acks(got, M.MAV_CMD_DO_SET_MODE)] == [0, 0]  # twice, as PX4
    gcs.command(0, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    gcs.run_steps(3, [1], sink=got)
    assert [a.result for a in acks(got, M.MAV_CMD_COMPONENT_ARM_DISARM)] == [1]
    assert any("Arming denied" in t for t in texts(got))
    got.clear()
    gcs.run_steps(30, [1], {0: 0.3}, got)  # a fresh setpoint stream
    gcs.command(0, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    gcs.run_steps(120, [1], {0: 0.3}, got)
    assert [a.result for a in acks(got, M.MAV_CMD_COMPONENT_ARM_DISARM)] == [0]
    hb = last(got, "HEARTBEAT")
    assert (hb.custom_mode, hb.base_mode, hb.system_status) == (OFFBOARD, 0x81, 4)
    assert "Armed by external command\t" in texts(got)


@pytest.mark.parametrize("loss_t", [0.3, 1.0])
def test_stream_loss_triggers_posctl_failsafe_within_com_of_loss_t(start_bridge, loss_t):
    bridge, gcs, _ = start_bridge(ground)
    got = []
    gcs.send(0, M.MAVLink_param_set_message(1, 1, b"COM_OF_LOSS_T", loss_t, 9))
    arm_in_offboard(gcs, got, thrust=0.65, steps=200)
    last_sp = gcs.time_ms
    got.clear()
    while not any("Failsafe activated" in t for t in texts(got)):
        t_ms = gcs.step([1], sink=got)  # time goes on, no setpoints
        assert t_ms - last_sp < 1000 * loss_t + 100
    assert t_ms - last_sp >= 1000 * loss_t - 10
    gcs.run_steps(150, [1], sink=got)
    hb = last(got, "HEARTBEAT")
    assert (hb.custom_mode, hb.base_mode, hb.system_status) == (POSCTL, 0xD1, 5)
    lp = [m for _, m in got if m.get_type() == "LOCAL_POSITION_NED"]
    assert lp[-1].z < -1.0 and 0.3 < lp[-1].vz < 1.2  # sinking slowly, not falling
    got.clear()
    gcs.run_steps(120, [1], {0: 0.5}, got)  # setpoints resume: back to OFFBOARD by itself
    hb = last(got, "HEARTBEAT")
    assert (hb.custom_mode, hb.base_mode, hb.system_status) == (OFFBOARD, 0x81, 4)


@pytest.mark.parametrize("action,mode", [(5, LOITER), (4, LAND), (3, RTL)])
def test_offboard_loss_action_hold_land_return_fly(start_bridge, action, mode):
    bridge, gcs, _ = start_bridge(ground)
    got = []
    gcs.send(0, M.MAVLink_param_set_message(1, 1, b"COM_OBL_RC_ACT",
                                            float_to_wire(action, 6), 6))
    gcs.send(0, M.MAVLink_param_set_message(1, 1, b"RTL_RETURN_ALT", 6.0, 9))
    arm_in_offboard(gcs, got, thrust=0.62, steps=250)  # climbs to a few metres
    got.clear()
    while "Failsafe activated\t" not in texts(got):
        gcs.step([1], sink=got)  # no setpoints: the last one holds until the failsafe
    z_loss = last(got, "LOCAL_POSITION_NED").z
    got.clear()
    gcs.run_steps(600, [1], sink=got)  # 6 s in the failsafe
    hb = last(got, "HEARTBEAT")
    assert (hb.custom_mode, hb.system_status) == (mode, 5)
    z_now = last(got, "LOCAL_POSITION_NED").z
    if mode == LOITER:
        assert abs(z_now - z_loss) < 1.5  # holds (after braking the climb)
    elif mode == LAND:
        assert z_now > z_loss + 2.0  # descends
    else:  # climbs to RTL_RETURN_ALT above home, returns (already above it), descends
        zs = [m.z for _, m in got if m.get_type() == "LOCAL_POSITION_NED"]
        assert min(zs) < -5.7 and z_now > min(zs) + 1.0


def test_commands_for_other_targets_are_ignored(start_bridge):
    bridge, gcs, _ = start_bridge(ground)
    got = []
    for sysid, compid in ((5, 1), (1, 50), (0, 0)):
        gcs.command(0, sysid, M.MAV_CMD_REQUEST_MESSAGE, 148, compid=compid)
        gcs.command(0, sysid, M.MAV_CMD_COMPONENT_ARM_DISARM, 1, compid=compid)
    gcs.run_steps(50, [1], sink=got)
    assert acks(got) == [] and last(got, "AUTOPILOT_VERSION") is None
    gcs.command(0, 1, M.MAV_CMD_REQUEST_MESSAGE, 148, compid=0)
    gcs.run_steps(3, [1], sink=got)
    assert [a.result for a in acks(got)] == [0]
    assert last(got, "AUTOPILOT_VERSION").flight_sw_version == 0x011000FF


def test_messages_intervals_and_requests(start_bridge):
    bridge, gcs, _ = start_bridge(ground)
    got = []
    gcs.command(0, 1, M.MAV_CMD_SET_MESSAGE_INTERVAL, 32, 10000)
    gcs.command(0, 1, M.MAV_CMD_SET_MESSAGE_INTERVAL, 0, 500000)
    gcs.command(0, 1, M.MAV_CMD_SET_MESSAGE_INTERVAL, 12345, 100000)
    gcs.command(0, 1, M.MAV_CMD_REQUEST_MESSAGE, 12345)
    gcs.command(0, 1, M.MAV_CMD_USER_1, 1)
    gcs.command(0, 1, M.MAV_CMD_GET_MESSAGE_INTERVAL, 32)
    gcs.run_steps(300, [1], sink=got)
    assert [(a.command, a.result) for a in acks(got)] == [
        (511, 0), (511, 4), (511, 4), (512, 2), (31010, 3), (510, 0)]
    assert last(got, "MESSAGE_INTERVAL").interval_us == 10000
    n_lpos = sum(1 for _, m in got if m.get_type() == "LOCAL_POSITION_NED")
    assert 295 <= n_lpos <= 302  # 100 Hz over 3 s of simulated time
    hbs = sum(1 for _, m in got if m.get_type() == "HEARTBEAT")
    assert hbs <= 5  # 1 Hz (t = 0, 1, 2, 3 s, and one sent while waiting for the first step)


def test_parameters_round_trip_and_take_effect(start_bridge):
    bridge, gcs, _ = start_bridge(ground)
    got = []
    gcs.send(0, M.MAVLink_param_set_message(1, 1, b"MC_ROLLRATE_P", 0.21, 9))
    gcs.send(0, M.MAVLink_param_set_message(1, 1, b"COM_OBL_RC_ACT", float_to_wire(4, 6), 6))
    gcs.send(0, M.MAVLink_param_set_message(1, 1, b"THR_MDL_FAC", 0.3, 9))
    gcs.send(0, M.MAVLink_param_request_read_message(1, 1, b"MC_ROLLRATE_P", -1))
    gcs.send(0, M.MAVLink_param_request_read_message(1, 1, b"NO_SUCH_PARAM", -1))
    gcs.run_steps(3, [1], sink=got)
    values = [(m.param_id, m.param_value, m.param_type) for _, m in got
              if m.get_type() == "PARAM_VALUE"]
    assert values[:2] == [("MC_ROLLRATE_P", pytest.approx(0.21), 9)] * 2  # echoed twice
    assert ("COM_OBL_RC_ACT", pytest.approx(float_to_wire(4, 6)), 6) in values
    assert values[-1] == ("MC_ROLLRATE_P", pytest.approx(0.21), 9)
    assert not any(v[0] == "NO_SUCH_PARAM" for v in values)
    plant_loop = bridge.engine.plant.rate_loops[0]
    assert plant_loop.mc_rollrate_p == pytest.approx(0.21)
    assert plant_loop.thr_mdl_fac == pytest.approx(0.3)
    got.clear()
    gcs.send(0, M.MAVLink_param_request_list_message(1, 1))
    gcs.run_steps(3, [1], sink=got)
    listed = [m for _, m in got if m.get_type() == "PARAM_VALUE"]
    ap = bridge.engine.autopilots[0]
    assert len(listed) == ap.params.count + 1 and listed[-1].param_id == "_HASH_CHECK"


def test_disarm_in_air_needs_force(start_bridge):
    bridge, gcs, _ = start_bridge(ground)
    got = []
    arm_in_offboard(gcs, got, thrust=0.62, steps=200)
    got.clear()
    gcs.command(0, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0)
    gcs.run_steps(3, [1], {0: 0.5}, got)
    gcs.command(0, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 21196)
    gcs.run_steps(110, [1], {0: 0.5}, got)
    assert [a.result for a in acks(got)] == [1, 0]
    assert texts(got)[:2] == ["Disarming denied: not landed\t", "Disarmed by external command\t"]
    assert last(got, "HEARTBEAT").base_mode == 0x01
    assert last(got, "LOCAL_POSITION_NED").vz > 0.5  # motors off: falling


def test_attitude_target_masks(start_bridge):
    bridge, gcs, _ = start_bridge(ground)
    got = []
    arm_in_offboard(gcs, got, thrust=0.7, steps=200)
    got.clear()
    for _ in range(110):  # THROTTLE_IGNORE: zero thrust, yet a keep-alive
        gcs.setpoint(0, 1, 0.64, type_mask=192)
        gcs.step([1], sink=got)
    assert "Failsafe activated\t" not in texts(got)
    assert last(got, "HEARTBEAT").custom_mode == OFFBOARD
    assert last(got, "ATTITUDE_TARGET").thrust == 0.0
    assert last(got, "LOCAL_POSITION_NED").vz > 2.0  # falling
    for _ in range(60):  # THRUST_BODY_SET: the thrust field is used, thrust_body ignored
        gcs.setpoint(0, 1, 0.95, type_mask=160)
        gcs.step([1], sink=got)
    assert last(got, "ATTITUDE_TARGET").thrust == pytest.approx(0.95)


def test_second_peer_is_ignored(start_bridge):
    import socket

    bridge, gcs, _ = start_bridge(ground)
    got = []
    gcs.run_steps(2, [1], sink=got)  # the GCS is the locked peer
    other = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    other.bind(("127.0.0.1", 0))
    mav = M.MAVLink(None, srcSystem=250, srcComponent=1)
    other.sendto(M.MAVLink_command_long_message(1, 1, 512, 0, 148, 0, 0, 0, 0, 0, 0).pack(mav),
                 gcs.bridge[0])
    gcs.run_steps(10, [1], sink=got)
    other.close()
    assert acks(got) == []
    assert bridge.runtime.endpoints.vehicles[0][0].ignored >= 1


def test_lockstep_is_deterministic(start_bridge):
    finals = []
    for _ in range(2):
        bridge, gcs, _ = start_bridge(ground)
        got = []
        arm_in_offboard(gcs, got, thrust=0.66, steps=150)
        finals.append(np.array([last(got, "LOCAL_POSITION_NED").z,
                                last(got, "LOCAL_POSITION_NED").vz]))
        assert bridge.engine.now == pytest.approx(1.55)
    assert finals[0][0] < -0.5
    np.testing.assert_array_equal(finals[0], finals[1])


def test_takeoff_from_the_ground_then_hold(start_bridge):
    bridge, gcs, _ = start_bridge(ground)
    got = []
    gcs.command(0, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 1)  # in AUTO.LOITER: idles on the ground
    gcs.run_steps(100, [1], sink=got)
    assert abs(last(got, "LOCAL_POSITION_NED").z) < 0.05
    assert last(got, "EXTENDED_SYS_STATE").landed_state == M.MAV_LANDED_STATE_ON_GROUND
    gcs.command(0, 1, M.MAV_CMD_NAV_TAKEOFF)
    gcs.run_steps(800, [1], sink=got)
    assert "Takeoff detected\t" in texts(got)
    assert last(got, "HEARTBEAT").custom_mode == LOITER
    assert last(got, "LOCAL_POSITION_NED").z == pytest.approx(-2.5, abs=0.3)


def test_mav_sys_id_takes_effect(start_bridge):
    bridge, gcs, _ = start_bridge(ground)
    got = []
    gcs.send(0, M.MAVLink_param_set_message(1, 1, b"MAV_SYS_ID", float_to_wire(7, 6), 6))
    gcs.run_steps(2, [7], sink=got)  # at once: the step commands go to the new id
    got.clear()
    gcs.command(0, 1, M.MAV_CMD_REQUEST_MESSAGE, 148)  # the old id: silence
    gcs.command(0, 7, M.MAV_CMD_REQUEST_MESSAGE, 148)
    gcs.run_steps(110, [7], sink=got)
    assert [(a.get_srcSystem(), a.result) for a in acks(got)] == [(7, 0)]
    assert {m.get_srcSystem() for _, m in got if m.get_type() == "HEARTBEAT"} == {7}
