"""The simulator side of PX4's HIL link, held to the recorded PX4 v1.16 session
(``../shared/reference/px4-sitl-1.16-hil/``, session B: RotorPy with every sensor,
which PX4 armed and flew): a client opens with PX4's own first bytes from that
capture and answers every HIL_SENSOR as PX4 does (one HIL_ACTUATOR_CONTROLS with
the same ``time_usec``). Real TCP on loopback; no PX4 needed."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavutil
from pymavlink.dialects.v20 import common as mavlink
from support.px4_peer import Px4Peer, free_tcp_port

from sim_bridge.autopilot.rate_loop import RateLoopParams
from sim_bridge.physics import PhysicsParams, QuadrotorParams, ground_state
from sim_bridge.px4.loop import HilConfig, Px4InTheLoop
from sim_bridge.px4.sensors import FIELDS_IMU_MAG_BARO, isa_pressure_hpa
from sim_bridge.px4.sitl import airframe_params

SESSION_B = (Path(__file__).resolve().parents[3] / "shared/reference/px4-sitl-1.16-hil"
             / "sessionB_rotorpy_full_sensors_flight")
PX4_TO_SIM = SESSION_B / "sim_px4_to_sim.tlog"
SIM_TO_PX4 = SESSION_B / "sim_sim_to_px4.tlog"
needs_capture = pytest.mark.skipif(not PX4_TO_SIM.exists(), reason="HIL capture not present")


def _frames(path: Path, limit: int) -> list:
    log = mavutil.mavlink_connection(str(path), dialect="common")
    out = []
    while len(out) < limit:
        m = log.recv_match()
        if m is None:
            break
        out.append(m)
    return out


def _plant():
    quad = QuadrotorParams(mass=1.5, inertia=np.array([0.017, 0.017, 0.03]), arm_length=0.25,
                           cable_length=None, motor_thrust_max=8.0)
    physics = PhysicsParams(quads=(quad,), load_mass=None)
    return physics, [RateLoopParams()], ground_state(physics, np.zeros((1, 3)), np.zeros(1))


def _fake_px4(port: int, opening: bytes, controls: float, steps: int) -> Px4Peer:
    """PX4's recorded opening bytes, then ``steps`` answers of ``controls`` (armed)."""
    answered = []

    def answer(m) -> bytes:
        answered.append(m.time_usec)
        return mavlink.MAVLink_hil_actuator_controls_message(
            m.time_usec, [controls] * 4 + [0.0] * 12, 129, 1).pack(peer.mav)

    peer = Px4Peer(port, opening, answer, lambda _m: len(answered) >= steps)
    return peer


def _fly_against(controls: float, answers: int, steps: int, opening: bytes = b""):
    """The loop stepped ``steps`` times against a fake PX4 answering ``answers`` sensor
    messages with ``controls``; (loop, peer) once both are done."""
    physics, loops, state = _plant()
    port = free_tcp_port()
    loop = Px4InTheLoop(physics, loops, state, HilConfig(port_base=port, speed=None))
    peer = _fake_px4(port, opening, controls, answers)
    peer.start()
    try:
        assert loop.connect(5.0) == []
        for _ in range(steps):
            loop.step()
    finally:
        peer.join(5)
        loop.close()
    return loop, peer


@needs_capture
def test_sensor_stream_matches_what_px4_accepted_in_the_recorded_flight() -> None:
    recorded = [m for m in _frames(SIM_TO_PX4, 400) if m.get_type() == "HIL_SENSOR"]
    assert recorded and all(m.fields_updated == 0x1BFF for m in recorded)  # what PX4 armed on
    opening = b"".join(bytes(m.get_msgbuf()) for m in _frames(PX4_TO_SIM, 2))
    assert len(opening) > 20  # PX4's COMMAND_LONG (SET_MESSAGE_INTERVAL) and HEARTBEAT
    loop, peer = _fly_against(0.0, 60, 50, opening)
    sensors = [m for m in peer.received if m.get_type() == "HIL_SENSOR"]
    gps = [m for m in peer.received if m.get_type() == "HIL_GPS"]
    assert [m.time_usec for m in sensors[:3]] == [4000, 8000, 12000]  # starts at dt, not 0
    assert all(m.fields_updated == FIELDS_IMU_MAG_BARO == 0x1BFF and m.id == 0 for m in sensors)
    at_rest = sensors[-1]
    assert abs(at_rest.zacc + 9.81) < 0.3 and abs(at_rest.xacc) < 0.3  # the ground holds it
    mag = math.sqrt(at_rest.xmag ** 2 + at_rest.ymag ** 2 + at_rest.zmag ** 2)
    assert abs(mag - 0.506) < 0.01 and at_rest.zmag > 0.4  # the field PX4's model expects
    assert abs(at_rest.abs_pressure - isa_pressure_hpa(0.0)) < 0.1 and at_rest.temperature == 15
    # 10 Hz fixes on the 100 ms grid (the first with the first sensors), as recorded
    assert [m.time_usec for m in gps[:3]] == [4000, 100000, 200000]
    assert all(m.fix_type == 3 and m.eph == 30 and m.epv == 40 and m.satellites_visible == 10
               for m in gps)
    assert loop.stats.missed == [0]  # every step answered


def test_controls_drive_the_rotors_through_the_thrust_curve() -> None:
    loop, _ = _fly_against(0.7, 400, 375)  # 1.5 s at 0.7 x 4 x 8 N = 22.4 N > 14.7 N weight
    st = loop.plant.state
    assert loop.armed == [True]
    assert np.allclose(st.motor_thrust[0], 0.7 * 8.0, atol=1e-3)  # through the rotor lag
    # F = m a: (22.4 - 14.715) / 1.5 = 5.12 m/s^2 up, about 5.8 m after 1.5 s (rotor lag)
    assert -6.0 < st.x_quads[0][2] < -4.5


def test_a_closed_link_is_a_dead_vehicle_whose_rotors_stop() -> None:
    loop, _ = _fly_against(0.7, 100, 110)  # the peer leaves after 100 answers
    assert loop.dead == [True] and "closed its simulator link" in loop.stats.dead[0]
    assert np.all(loop.plant._modes == 0)  # motors off


def test_airframe_params_state_the_plants_geometry_and_hover() -> None:
    physics, loops, _ = _plant()
    p = airframe_params(physics.quads[0], physics.gravity, loops[0])
    d = 0.25 / math.sqrt(2.0)
    assert (p["CA_ROTOR0_PX"], p["CA_ROTOR0_PY"]) == pytest.approx((d, d))  # front right
    assert (p["CA_ROTOR1_PX"], p["CA_ROTOR1_PY"]) == pytest.approx((-d, -d))  # rear left
    assert p["CA_ROTOR0_KM"] > 0 > p["CA_ROTOR2_KM"]  # CCW +, as PX4 signs it
    assert p["MPC_THR_HOVER"] == pytest.approx(1.5 * physics.gravity / 32.0, rel=1e-3)
    assert p["MC_ROLLRATE_P"] == loops[0].mc_rollrate_p and p["IMU_DGYRO_CUTOFF"] == 30.0
    q = airframe_params(physics.quads[0], physics.gravity, RateLoopParams(thr_mdl_fac=0.5))
    u = q["MPC_THR_HOVER"]
    assert 0.5 * u * u + 0.5 * u == pytest.approx(1.5 * physics.gravity / 32.0, rel=1e-6)


def test_sih_imu_noise_is_vibration_like_only_while_the_rotors_thrust() -> None:
    from sim_bridge.autopilot.vehicle import VehicleSample
    from sim_bridge.px4.sensors import SensorConfig, Sensors

    def spread(motors: float) -> tuple[np.ndarray, np.ndarray]:
        sensors = Sensors(SensorConfig.sih(), np.random.default_rng(1))
        s = VehicleSample(np.zeros(3), np.zeros(3), np.array([1.0, 0, 0, 0]), np.zeros(3),
                          np.array([0.0, 0.0, -9.81]), np.full(4, motors))
        msgs = [sensors.hil_sensor(4000 * (k + 1), s) for k in range(4000)]
        acc = np.array([(m.xacc, m.yacc, m.zacc) for m in msgs])
        gyro = np.array([(m.xgyro, m.ygyro, m.zgyro) for m in msgs])
        return acc.std(axis=0), gyro.std(axis=0)

    acc, gyro = spread(0.0)  # at rest PX4's preflight checks must pass
    assert np.allclose(acc, 0.1, rtol=0.1) and np.allclose(gyro, 0.01, rtol=0.1)
    acc, gyro = spread(3.0)
    assert np.allclose(acc, (0.5, 1.7, 1.4), rtol=0.1)
    assert np.allclose(gyro, (0.14, 0.07, 0.03), rtol=0.1)
