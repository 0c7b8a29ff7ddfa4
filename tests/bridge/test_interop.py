"""Interop with clients nobody here wrote: MAVSDK (native 4.x) and MAVProxy."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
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


def two_ground_with_gcs_links(base, remote):
    """Both vehicles also on a GCS link to one shared port, as PX4 SITL's 18570+i -> 14550."""
    s = two_ground(base, remote)
    aps = tuple(replace(a, gcs_port=base + 10 + i, gcs_remote_port=remote + 10)
                for i, a in enumerate(s.config.autopilots))
    s.config = replace(s.config, autopilots=aps)
    return s


def test_mavproxy_sees_both_vehicles_switches_mode_and_arms(start_bridge):
    bridge, gcs, setup = start_bridge(two_ground_with_gcs_links, mode="realtime")
    port = setup.config.autopilots[0].gcs_remote_port
    cmd = (f"{VENV_BIN / 'mavproxy.py'} --master=udpin:127.0.0.1:{port} --source-system=250 "
           "--nowait --default-modules=cmdlong,arm")
    env = {"PATH": f"{VENV_BIN}:/usr/bin:/bin", "HOME": "/tmp", "TERM": "dumb"}
    child = pexpect.spawn(cmd, encoding="utf-8", timeout=15, env=env)
    try:
        child.expect("Detected vehicle 1:1")
        child.expect("Detected vehicle 2:1")
        child.sendline("vehicle 2")
        child.expect("Set vehicle 2")
        # `mode NAME` fails inside pymavlink 2.4.50 for PX4; this works against real PX4
        child.sendline("long DO_SET_MODE 1 3 0")
        child.expect("Mode POSCTL")
        child.sendline("arm throttle")
        child.expect("ARMED")
        ap1, ap2 = bridge.engine.autopilots
        assert ap2.armed and ap2.mode.name == "POSCTL"
        assert not ap1.armed and ap1.mode.name == "AUTO_LOITER"
        child.sendline("vehicle 1")
        child.expect("Set vehicle 1")
        child.sendline("long DO_SET_MODE 1 4 6")
        child.expect("LAND")
        assert ap1.mode.name == "AUTO_LAND"
    finally:
        child.sendline("exit")
        child.close(force=True)
