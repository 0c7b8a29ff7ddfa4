"""Drives the bridge with MAVSDK (native 4.x binding); run as a subprocess by
test_interop.py. Prints one JSON line with what it saw."""

from __future__ import annotations

import json
import sys
import time

from mavsdk import ComponentType, Configuration, Mavsdk
from mavsdk.plugins.action import Action
from mavsdk.plugins.offboard import AttitudeRate, Offboard
from mavsdk.plugins.telemetry import Telemetry


def wait(pred, timeout=10.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = pred()
        if value:
            return value
        time.sleep(0.05)
    raise TimeoutError(pred)


def main(ports: list[int]) -> None:
    mav = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    for p in ports:
        mav.add_any_connection(f"udpin://127.0.0.1:{p}")
    wait(lambda: mav.system_count() >= len(ports))
    systems = {s.get_system_id(): s for s in mav.get_systems()}
    out = {"sysids": sorted(systems)}
    before = {}
    for sysid, s in systems.items():
        tel = Telemetry(s)
        wait(lambda tel=tel: tel.flight_mode() != 0)
        wait(lambda tel=tel: tel.position_velocity_ned().position.down_m
             == tel.position_velocity_ned().position.down_m)  # not NaN any more
        pos = tel.position_velocity_ned().position
        before[sysid] = {"mode": tel.flight_mode().name, "armed": tel.armed(),
                         "ned": [pos.north_m, pos.east_m, pos.down_m]}
    out["before"] = before
    s = systems[1]
    tel, action, offboard = Telemetry(s), Action(s), Offboard(s)
    offboard.set_attitude_rate(AttitudeRate(0.0, 0.0, 0.0, 0.65))
    offboard.start()
    action.arm()
    wait(lambda: tel.armed())
    wait(lambda: tel.position_velocity_ned().position.down_m < -1.0, timeout=10.0)
    out["after"] = {"mode": tel.flight_mode().name, "armed": tel.armed(),
                    "down": tel.position_velocity_ned().position.down_m,
                    "vdown": tel.position_velocity_ned().velocity.down_m_s}
    offboard.set_attitude_rate(AttitudeRate(0.0, 0.0, 0.0, 0.3))
    time.sleep(1.0)
    out["sinking_vdown"] = tel.position_velocity_ned().velocity.down_m_s
    print(json.dumps(out), flush=True)
    mav.destroy()


if __name__ == "__main__":
    main([int(p) for p in sys.argv[1:]])
