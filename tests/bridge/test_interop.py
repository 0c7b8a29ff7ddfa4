"""Interop with clients nobody here wrote: MAVSDK (native 4.x) and MAVProxy."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pexpect
import pytest

from sim_bridge.runtime.presets import ground_vehicles

HERE = Path(__file__).parent
VENV_BIN = Path(sys.executable).parent


def two_ground(base, remote):
    return ground_vehicles(2, port_base=base, remote_base=remote)


def test_mavsdk_discovers_arms_and_flies_offboard_rates(start_bridge):
    bridge, gcs, setup = start_bridge(two_ground, mode="realtime")
    ports = [a.remote_port for a in setup.config.autopilots]
    gcs.close()  # MAVSDK listens on the GCS ports instead
    proc = subprocess.run([sys.executable, str(HERE / "mavsdk_client.py"), *map(str, ports)],
                          capture_output=True, text=True, timeout=50)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["sysids"] == [1, 2]
    for sysid in ("1", "2"):
        assert out["before"][sysid]["mode"] == "HOLD"  # AUTO.LOITER
        assert out["before"][sysid]["armed"] is False
        assert abs(out["before"][sysid]["ned"][2]) < 0.05  # on the ground
    assert out["before"]["2"]["ned"][1] == pytest.approx(2.0, abs=0.01)
    assert out["after"]["mode"] == "OFFBOARD" and out["after"]["armed"] is True
    assert out["after"]["down"] < -1.0 and out["after"]["vdown"] < -0.5  # climbing at 0.65
    assert out["sinking_vdown"] > out["after"]["vdown"]  # thrust 0.3: the climb stops


def _mavproxy(port: int, sysid: int) -> pexpect.spawn:
    cmd = (f"{VENV_BIN / 'mavproxy.py'} --master=udpin:127.0.0.1:{port} --source-system=250 "
           f"--target-system={sysid} --nowait --default-modules=cmdlong,arm")
    env = {"PATH": f"{VENV_BIN}:/usr/bin:/bin", "HOME": "/tmp", "TERM": "dumb"}
    return pexpect.spawn(cmd, encoding="utf-8", timeout=15, env=env)


def test_mavproxy_sees_both_vehicles_switches_mode_and_arms(start_bridge):
    bridge, gcs, setup = start_bridge(two_ground, mode="realtime")
    gcs.close()
    children = []
    try:
        for cfg in setup.config.autopilots:
            child = _mavproxy(cfg.remote_port, cfg.sysid)
            children.append(child)
            child.expect(r"Detected vehicle \d+:1 on link 0")
            child.expect("AUTO.LOITER|LOITER")
        child = children[0]
        # `mode NAME` fails inside pymavlink 2.4.50 for PX4; this works against real PX4
        child.sendline("long DO_SET_MODE 1 3 0")
        child.expect("POSCTL")
        child.sendline("arm throttle")
        child.expect("ARMED")
        ap = bridge.engine.autopilots[0]
        assert ap.armed and ap.mode.name == "POSCTL"
        assert not bridge.engine.autopilots[1].armed
        children[1].sendline("long DO_SET_MODE 1 4 6")
        children[1].expect("LAND")
    finally:
        for child in children:
            child.sendline("exit")
            child.close(force=True)
