"""Vehicle faults mid-flight: the ground station detects each within its monitor time
and brings every vehicle it can still reach to the abort action (the mission's
``abort: land``: AUTO.LOITER, then AUTO.LAND).

The paper circle is flown by ``cooplift fly`` (real time, ``--connect``) against a
``FaultedBridge``; the faults come about two seconds into the flight phase:

- link cut: vehicle 1's link blacked out both ways by its proxy (it then runs its own
  offboard-loss failsafe; the abort cannot reach it);
- autopilot restart: vehicle 1's autopilot goes silent with motors off, and comes
  back disarmed;
- motor failure: vehicle 0's rotor 1 gives no thrust;
- battery failsafe: vehicle 1's battery at 4 %, PX4's emergency landing.

Detection delays are measured from the fault to the ABORT phase in the events log
(both on CLOCK_MONOTONIC; the events watcher adds up to 10 ms).
"""

from __future__ import annotations

import pytest
from flight_support import PAPER_CIRCLE, TriggerClock, fly_faulted
from pymavlink.dialects.v20 import common as mav2

from gcs.mission import load_mission
from sim_bridge.faults import LinkFaults
from sim_bridge.faults.vehicle import VehicleFault

SPEC = load_mission(PAPER_CIRCLE)
MON = SPEC.monitor
HEARTBEAT_PERIOD_S = 1.0  # PX4's, and the only message that carries the mode
MARGIN_S = 0.3  # control periods, the watcher's polling, a loaded machine
SATURATION_ONSET_S = 1.0  # a dead rotor to saturated thrust: 0.7 s measured
CUT_AT_S = 2.0  # flight seconds (proxy clock, from the FLY phase)
FAULT_AT_S = 2.5  # seconds from the first setpoint (STREAM lasts 0.5 s before FLY)
DURATION_S = 10.0

CASES = {
    # name: (faulty vehicle, what the abort reason must name, detection bound)
    "link-cut": (1, "quad2", MON.telemetry_timeout_s + MARGIN_S),
    "restart": (1, "quad2", MON.telemetry_timeout_s + MARGIN_S),
    # no monitor sees a motor itself (the emulated PX4 has no failure detector and the
    # ground station reads no actuator outputs): it is caught by its consequence, the
    # other rotors saturating, after the controller has wound up to it
    "motor": (0, "vehicle 0", MON.saturation_time_s + SATURATION_ONSET_S + MARGIN_S),
    "battery": (1, "quad2", HEARTBEAT_PERIOD_S + MARGIN_S),
}
ABORT_MODES = {"AUTO_LOITER", "AUTO_LAND"}


def _faults(case: str) -> tuple[list | None, tuple[VehicleFault, ...]]:
    links = [(LinkFaults(seed=2 * i + 1), LinkFaults(seed=2 * i + 2)) for i in range(SPEC.n)]
    if case == "link-cut":
        cut = [(CUT_AT_S, 1e6)]
        links[1] = (LinkFaults(blackouts=cut, seed=3), LinkFaults(blackouts=cut, seed=4))
        return links, ()
    fault = {"restart": VehicleFault("restart", 1, FAULT_AT_S, boot_s=3.0),
             "motor": VehicleFault("motor", 0, FAULT_AT_S, rotor=1, thrust_scale=0.0),
             "battery": VehicleFault("battery", 1, FAULT_AT_S)}[case]
    return links, (fault,)


@pytest.mark.timeout(180)
@pytest.mark.parametrize("case", sorted(CASES))
def test_vehicle_fault_is_detected_and_everyone_aborts(case: str, tmp_path) -> None:
    vehicle, named, bound_s = CASES[case]
    links, faults = _faults(case)
    clock = TriggerClock()
    flight = fly_faulted(tmp_path / "run", duration_s=DURATION_S, link_faults=links,
                         vehicle_faults=faults, proxy_clock=clock)
    assert not flight.hung
    assert flight.exit_code == 1, (flight.stderr, flight.metrics.get("abort_reason"))
    reason = str(flight.metrics["abort_reason"])
    assert named in reason, reason
    # when did the fault happen, on the monotonic clock
    if case == "link-cut":
        assert clock.t0 is not None
        t_fault = clock.t0 + CUT_AT_S
    else:
        applied = flight.bridge["applied"]
        assert [(k, v) for k, v, _, _ in applied] == [(case, vehicle)], applied
        t_fault = applied[0][3]
    assert "ABORT" in flight.phase_walls, flight.phase_walls
    delay = flight.phase_walls["ABORT"] - t_fault
    print(f"{case}: detected after {delay:.3f} s ({reason})")
    assert 0.0 <= delay <= bound_s, (delay, reason)
    # the abort went to every vehicle, and every one that could hear it obeyed
    commands = [e for e in flight.events() if e["event"] == "abort_command"]
    assert commands and commands[0]["command"] == "AUTO.LOITER"
    assert sorted(commands[0]["vehicles"]) == list(range(SPEC.n))
    modes = flight.bridge["modes"]
    for i, (mode, armed) in enumerate(modes):
        if i != vehicle:
            assert mode in ABORT_MODES, modes
        elif case == "link-cut":
            assert mode != "OFFBOARD", modes  # on its own failsafe: the abort cannot reach it
        elif case == "restart":
            assert not armed, modes
        else:
            assert mode in ABORT_MODES, modes
    # and the ground station stopped streaming setpoints
    after, span = flight.setpoints_after("DONE")
    assert after == 0, (after, span)


def test_fault_settings_are_validated() -> None:
    with pytest.raises(ValueError, match="kind"):
        VehicleFault("explode", 0, 1.0)
    with pytest.raises(ValueError, match="rotor"):
        VehicleFault("motor", 0, 1.0, rotor=4)
    with pytest.raises(ValueError, match="thrust_scale"):
        VehicleFault("motor", 0, 1.0, thrust_scale=1.5)
    with pytest.raises(ValueError, match="at_s"):
        VehicleFault("battery", 0, float("nan"))
    assert mav2.MAV_MODE_FLAG_SAFETY_ARMED == 128  # the armed bit the modes above come from
