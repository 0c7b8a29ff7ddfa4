"""MAVLink 2 signing, the load tracker and the carrying formation's initial state."""

from __future__ import annotations

import os
from dataclasses import replace

import numpy as np
import pytest
from bridge_gcs_client import M, acks, last

from sim_bridge.runtime.config import BridgeConfig, MocapConfig
from sim_bridge.runtime.presets import carrying_formation, ground_vehicles

KEY = bytes(range(32))


def signed_ground(base, remote):
    return ground_vehicles(1, port_base=base, remote_base=remote, signing_key=KEY)


def formation(base, remote, **kw):
    return carrying_formation(3, port_base=base, remote_base=remote, mocap_port=base + 10, **kw)


def test_signed_link_accepts_only_correctly_signed_commands(start_bridge):
    bridge, gcs, _ = start_bridge(signed_ground, gcs_key=KEY)
    gcs.keep_raw = True
    got = []
    gcs.run_steps(3, [1], sink=got)
    unsigned = M.MAVLink(None, srcSystem=255, srcComponent=190)
    wrong = M.MAVLink(None, srcSystem=255, srcComponent=190)
    wrong.signing.secret_key = os.urandom(32)
    wrong.signing.sign_outgoing = True
    wrong.signing.timestamp = gcs.tx[0].signing.timestamp + 10
    request = M.MAVLink_command_long_message(1, 1, 512, 0, 148, 0, 0, 0, 0, 0, 0)
    gcs.send(0, request, tx=unsigned)
    gcs.send(0, request, tx=wrong)
    gcs.run_steps(20, [1], sink=got)
    assert acks(got) == []
    gcs.send(0, request)  # signed with the right key
    gcs.run_steps(3, [1], sink=got)
    assert [a.result for a in acks(got)] == [0]
    # everything the vehicle sends is signed (MAVLink 2 incompat flag 0x01)
    assert gcs.raw and all(data[0] == 0xFD and data[2] & 0x01 for _, data in gcs.raw)
    assert bridge.runtime.endpoints.vehicles[0][0].codec._rx.signing.reject_count >= 1


def test_a_forged_future_timestamp_does_not_lock_the_link_out(start_bridge):
    bridge, gcs, _ = start_bridge(signed_ground, gcs_key=KEY)
    got = []
    gcs.run_steps(2, [1], sink=got)
    forger = M.MAVLink(None, srcSystem=255, srcComponent=190)  # the GCS's own stream id
    forger.signing.secret_key = os.urandom(32)
    forger.signing.sign_outgoing = True
    forger.signing.link_id = gcs.tx[0].signing.link_id
    forger.signing.timestamp = gcs.tx[0].signing.timestamp + 3600 * 100_000  # an hour ahead
    gcs.send(0, M.MAVLink_command_long_message(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0), tx=forger)
    gcs.run_steps(2, [1], sink=got)  # genuine frames after the forged one still pass
    gcs.command(0, 1, M.MAV_CMD_REQUEST_MESSAGE, 148)
    gcs.run_steps(3, [1], sink=got)
    assert [(a.command, a.result) for a in acks(got)] == [(512, 0)]
    assert not bridge.engine.autopilots[0].armed


def test_unsigned_step_commands_do_not_drive_a_signed_link(start_bridge):
    bridge, gcs, _ = start_bridge(signed_ground)  # this client does not sign
    with pytest.raises(TimeoutError):
        gcs.step([1], timeout=0.5)
    assert bridge.engine.k == 0


def test_initial_state_armed_loiter_holding_with_taut_cables(start_bridge):
    bridge, gcs, setup = start_bridge(formation)
    got = []
    x0 = setup.state.x_l.copy()
    gcs.run_steps(300, [1, 2, 3], sink=got)
    for i in range(3):
        hb = last([(j, m) for j, m in got if m.get_srcSystem() == i + 1], "HEARTBEAT", i)
        assert (hb.custom_mode, hb.base_mode, hb.system_status) == (50593792, 0x9D, 4)
        assert last(got, "EXTENDED_SYS_STATE", i).landed_state == M.MAV_LANDED_STATE_IN_AIR
    st = bridge.engine.plant.state
    assert np.linalg.norm(st.x_l - x0) < 0.05
    assert np.all(bridge.engine.plant.tensions > 0.5)
    assert bridge.engine.fault is None


def test_load_tracker_sends_mocap_odometry_to_the_gcs(start_bridge):
    bridge, gcs, setup = start_bridge(formation)
    mocap = bridge.runtime.config.mocap
    assert mocap.remote_port == gcs.socks[0].getsockname()[1]
    got = []
    gcs.run_steps(100, [1, 2, 3], sink=got)
    odo = [m for i, m in got if m.get_type() == "ODOMETRY" and m.get_srcSystem() == 100]
    assert 98 <= len(odo) <= 102  # 100 Hz over 1 s of simulated time
    assert {(m.estimator_type, m.frame_id) for m in odo} == {(M.MAV_ESTIMATOR_TYPE_MOCAP, 1)}
    x_l = bridge.engine.plant.state.x_l
    assert np.allclose([odo[-1].x, odo[-1].y, odo[-1].z], x_l, atol=0.01)
    hb = [m for i, m in got if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 100]
    assert hb and hb[0].autopilot == M.MAV_AUTOPILOT_INVALID
    # only vehicle 0's listening socket gets it: never an autopilot port
    assert all(i == 0 for i, m in got if m.get_srcSystem() == 100)


def test_load_tracker_noise_and_latency(start_bridge):
    def noisy(base, remote):
        s = formation(base, remote)
        cfg = s.config
        s.config = BridgeConfig(cfg.autopilots, MocapConfig(
            port=base + 10, remote_port=remote, noise_std_m=0.01, latency_s=0.05))
        return s

    bridge, gcs, _ = start_bridge(noisy)
    got = []
    t_ms = gcs.run_steps(200, [1, 2, 3], sink=got)
    odo = [m for i, m in got if m.get_type() == "ODOMETRY" and m.get_srcSystem() == 100]
    assert abs((t_ms * 1000 - odo[-1].time_usec) - 50_000) <= 10_000
    xs = np.array([m.x for m in odo[-100:]])
    assert 0.005 < np.std(xs) < 0.02


def test_load_tracker_signs_with_its_key(start_bridge):
    def signed_formation(base, remote):
        s = formation(base, remote)
        aps = tuple(replace(a, signing_key=KEY) for a in s.config.autopilots)
        s.config = BridgeConfig(aps, replace(s.config.mocap, signing_key=KEY))
        return s

    bridge, gcs, _ = start_bridge(signed_formation, gcs_key=KEY)
    gcs.keep_raw = True
    got = []
    gcs.run_steps(20, [1, 2, 3], sink=got)
    odo = [m for _, m in got if m.get_type() == "ODOMETRY" and m.get_srcSystem() == 100]
    assert len(odo) >= 18
    assert all(data[2] & 0x01 for _, data in gcs.raw)  # every frame signed, tracker's too


def test_mocap_may_not_send_to_an_autopilot_port():
    s = carrying_formation(3)
    with pytest.raises(ValueError, match="mocap.remote_port"):
        BridgeConfig(s.config.autopilots, MocapConfig(remote_port=s.config.autopilots[1].bind_port))


def test_gcs_takes_over_the_formation_in_offboard_and_hands_back(start_bridge):
    bridge, gcs, setup = start_bridge(formation)
    sysids = [1, 2, 3]
    thrust = {i: bridge.engine.autopilots[i].actuation.thrust for i in range(3)}
    got = []
    gcs.run_steps(20, sysids, thrust, got)  # a stream first, as PX4 requires
    for i, s in enumerate(sysids):
        gcs.command(i, s, M.MAV_CMD_DO_SET_MODE, 1, 6)
    gcs.run_steps(110, sysids, thrust, got)
    assert [a.result for a in acks(got, M.MAV_CMD_DO_SET_MODE)] == [0] * 6
    for i in range(3):
        hb = last([(j, m) for j, m in got if m.get_srcSystem() == i + 1], "HEARTBEAT", i)
        assert (hb.custom_mode, hb.base_mode) == (393216, 0x81)
    for i, s in enumerate(sysids):
        gcs.command(i, s, M.MAV_CMD_DO_SET_MODE, 1, 4, 3)
    gcs.run_steps(200, sysids, sink=got)
    assert all(ap.mode.name == "AUTO_LOITER" for ap in bridge.engine.autopilots)
    assert bridge.engine.fault is None and np.all(bridge.engine.plant.tensions > 0.1)
