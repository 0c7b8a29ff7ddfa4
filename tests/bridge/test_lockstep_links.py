"""Lockstep protocol corners and the second (GCS) link."""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from bridge_gcs_client import LOCKSTEP_CMD, Gcs, M, acks
from support.ports import free_port_bases

from sim_bridge.runtime.config import LockstepConfig
from sim_bridge.runtime.presets import ground_vehicles

ROOT = Path(__file__).resolve().parents[2]


def test_time_is_frozen_until_ticked_and_heartbeats_still_come(start_bridge):
    bridge, gcs, _ = start_bridge(lambda b, r: ground_vehicles(2, port_base=b, remote_base=r))
    got = gcs.collect(1.2)
    assert bridge.engine.k == 0
    assert {m.get_srcSystem() for _, m in got if m.get_type() == "HEARTBEAT"} == {1, 2}
    gcs.command(0, 1, LOCKSTEP_CMD, 2)  # only one of two gated vehicles ticked: no step
    gcs.collect(0.3)
    assert bridge.engine.k == 0
    t = gcs.step([1, 2])
    assert t == 10 and bridge.engine.k == 10


def test_ungating_every_vehicle_free_runs_and_a_tick_resumes(start_bridge):
    bridge, gcs, _ = start_bridge(lambda b, r: ground_vehicles(1, port_base=b, remote_base=r))
    got = []
    gcs.run_steps(2, [1], sink=got)
    gcs.command(0, 1, LOCKSTEP_CMD, 0)
    got += gcs.collect(0.5)
    assert [a.result for a in acks(got, LOCKSTEP_CMD)] == [0]
    assert 0.3 < bridge.engine.now < 0.8  # real time
    gcs.command(0, 1, LOCKSTEP_CMD, 1)
    got += gcs.collect(0.2)
    k = bridge.engine.k
    gcs.collect(0.3)
    assert bridge.engine.k == k  # gated again: frozen
    assert gcs.step([1]) == k + 10


def test_silent_client_falls_back_to_real_time(start_bridge):
    def quick_timeout(b, r):
        s = ground_vehicles(1, port_base=b, remote_base=r)
        s.config = replace(s.config, lockstep=LockstepConfig(client_timeout_s=0.3))
        return s

    bridge, gcs, _ = start_bridge(quick_timeout)
    gcs.run_steps(3, [1])
    gcs.collect(1.0)
    assert bridge.engine.now > 0.4  # went on without the client
    k = bridge.engine.k
    gcs.step([1], {0: 0.0})  # a setpoint tick resumes lockstep
    time.sleep(0.2)
    assert bridge.engine.k - k < 50


def test_gcs_link_on_its_own_port(start_bridge):
    def with_gcs_link(b, r):
        s = ground_vehicles(1, port_base=b, remote_base=r)
        ap = replace(s.config.autopilots[0], gcs_port=b + 5, gcs_remote_port=r + 5)
        s.config = replace(s.config, autopilots=(ap,))
        return s

    bridge, gcs, setup = start_bridge(with_gcs_link, mode="realtime")
    ap = setup.config.autopilots[0]
    qgc = Gcs([ap.gcs_remote_port], [ap.gcs_port], sysid=254)
    try:
        got = qgc.collect(1.2)
        assert any(m.get_type() == "HEARTBEAT" for _, m in got)
        assert any(m.get_type() == "ATTITUDE" for _, m in got)
        qgc.command(0, 1, M.MAV_CMD_DO_SET_MODE, 1, 4, 6)
        got = qgc.collect(0.3)
        assert [a.result for a in acks(got)] == [0, 0]
        assert all(a.target_system == 254 for a in acks(got))
        assert bridge.engine.autopilots[0].mode.name == "AUTO_LAND"
        assert acks(gcs.collect(0.2)) == []  # the offboard link did not get that ACK
    finally:
        qgc.close()


def test_the_bridge_child_process_serves_lockstep_and_stops(tmp_path) -> None:
    """``cooplift bridge`` in a child process (what ``fly --bridge-process`` starts)."""
    from gcs.app.fly import BridgeProcess

    mission = ROOT / "mission_configs" / "free-flying-quad.yaml"
    base, remote, mocap = free_port_bases(3)
    args = ["--lockstep", "--port-base", str(base), "--gcs-port-base", str(remote),
            "--mocap-port", str(mocap)]
    gcs = Gcs([remote], [base])
    bp = BridgeProcess(mission, args, tmp_path / "bridge.log", 180.0)
    try:
        assert gcs.run_steps(5, [1]) == 50  # five 10 ms steps of simulated time
    finally:
        bp.stop()
        gcs.close()
    BridgeProcess(mission, args, tmp_path / "again.log", 180.0).stop()  # the ports are free
