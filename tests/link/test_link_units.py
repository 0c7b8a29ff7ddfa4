"""Pure pieces of the link: connection strings, modes, config checks, STATUSTEXT
reassembly, cable kinematics, setpoint validation, ODOMETRY frames."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink

from gcs.link import LinkConfig, LoadTrackerEndpoint, VehicleEndpoint, parse_url
from gcs.link.px4_modes import custom_mode, mode_name, set_mode_params
from gcs.link.setpoints import make_rates_thrust
from gcs.link.statustext import StatusTextAssembler
from gcs.link.telemetry import VehicleTelemetry, decode_odometry, quat_rotate


@pytest.mark.parametrize(("url", "kind", "host", "port"), [
    ("udpin://0.0.0.0:14540", "udpin", "0.0.0.0", 14540),
    ("udpin://:14541", "udpin", "127.0.0.1", 14541),  # loopback unless asked
    ("udpin:127.0.0.1:14542", "udpin", "127.0.0.1", 14542),
    ("udpout://10.0.0.2:14580", "udpout", "10.0.0.2", 14580),
    ("tcp://127.0.0.1:5760", "tcp", "127.0.0.1", 5760),
])
def test_parse_network_urls(url: str, kind: str, host: str, port: int) -> None:
    ep = parse_url(url)
    assert (ep.kind, ep.host, ep.port) == (kind, host, port)


def test_sitl_default_urls_are_loopback() -> None:
    from gcs.link.config import DEFAULT_TRACKER_URL, sitl_vehicle_url

    assert sitl_vehicle_url(0) == "udpin://127.0.0.1:14540"
    assert parse_url(sitl_vehicle_url(3)).port == 14543
    assert parse_url(DEFAULT_TRACKER_URL).host == "127.0.0.1"
    with pytest.raises(ValueError, match="^instance"):
        sitl_vehicle_url(-1)


def test_parse_serial_urls() -> None:
    for url in ("/dev/ttyUSB0:921600", "serial:///dev/ttyUSB0:921600"):
        ep = parse_url(url)
        assert (ep.kind, ep.device, ep.baud) == ("serial", "/dev/ttyUSB0", 921600)


@pytest.mark.parametrize("url", ["", "udp://:14540", "udpin://:99999", "udpout://:14580",
                                 "/dev/ttyUSB0", "tcp://host"])
def test_bad_urls_name_the_field(url: str) -> None:
    with pytest.raises(ValueError, match=r"^vehicles\[0\]\.url: "):
        LinkConfig(vehicles=(VehicleEndpoint(url),))


def test_px4_mode_encoding_matches_the_observed_values() -> None:
    assert custom_mode("OFFBOARD") == 393216
    assert custom_mode("POSCTL") == 196608
    assert custom_mode("AUTO.LOITER") == 50593792
    assert custom_mode("AUTO.LAND") == 100925440
    assert custom_mode("AUTO.RTL") == 84148224
    for name in ("OFFBOARD", "POSCTL", "AUTO.LOITER", "AUTO.LAND", "AUTO.RTL", "MANUAL"):
        assert mode_name(custom_mode(name)) == name
    assert set_mode_params("AUTO.LAND") == (1.0, 4.0, 6.0)
    assert mode_name(0x7F0000).startswith("UNKNOWN")
    with pytest.raises(ValueError, match="^mode: "):
        custom_mode("AUTO")
    with pytest.raises(ValueError, match="^mode: "):
        custom_mode("HOVER")


def test_config_rejects_ambiguous_sharing_and_bad_values() -> None:
    with pytest.raises(ValueError, match=r"vehicles\[0\]\.sysid: required"):
        LinkConfig(vehicles=(VehicleEndpoint("udpin://:14540"), VehicleEndpoint("udpin://:14540",
                                                                               sysid=2)))
    with pytest.raises(ValueError, match=r"vehicles\[1\]\.sysid: two vehicles"):
        LinkConfig(vehicles=(VehicleEndpoint("udpin://:14540", sysid=2),
                             VehicleEndpoint("udpin://:14540", sysid=2)))
    with pytest.raises(ValueError, match="^load_tracker.sysid"):
        LinkConfig(vehicles=(VehicleEndpoint("udpin://:14540", sysid=100),),
                   load_tracker=LoadTrackerEndpoint("udpin://:14540"))
    with pytest.raises(ValueError, match="^command_timeout_s"):
        LinkConfig(vehicles=(VehicleEndpoint("udpin://:14540"),), command_timeout_s=0.0)
    with pytest.raises(ValueError, match="^signing_key"):
        LinkConfig(vehicles=(VehicleEndpoint("udpin://:14540"),), signing_key=b"short")
    with pytest.raises(ValueError, match="^telemetry_rates_hz: unknown"):
        LinkConfig(vehicles=(VehicleEndpoint("udpin://:14540"),),
                   telemetry_rates_hz={"NOT_A_MESSAGE": 10.0})
    with pytest.raises(ValueError, match="^vehicles: "):
        LinkConfig(vehicles=())


def test_statustext_chunks_reassemble_and_lose_the_tab() -> None:
    text = "Arming denied: Resolve system health failures first\t"
    asm = StatusTextAssembler(chunk_timeout_s=0.5)
    assert asm.feed(1.0, 2, text[:50], 1, 0) is None
    st = asm.feed(1.01, 2, text[50:], 1, 1)
    assert st is not None and st.text == text.rstrip() and st.severity == 2 and st.t == 1.0
    assert asm.feed(2.0, 6, "Armed by external command\t", 0, 0).text == (
        "Armed by external command")
    assert asm.feed(3.0, 4, "x" * 50, 9, 0) is None  # last chunk never comes
    assert asm.expire(3.2) == []
    [late] = asm.expire(3.6)
    assert late.text == "x" * 50


def _cables(x_l, v_l, x_Q, v_Q):
    """(q, dq) as a control cycle gets them from a link's measurements: the one place
    they are computed, ``ControllerState.from_positions``."""
    from gcs.link import Measurements

    n = x_Q.shape[0]
    m = Measurements(0.0, np.tile([1.0, 0, 0, 0], (n, 1)), np.zeros((n, 3)), x_Q, v_Q, x_l, v_l)
    state = m.controller_state()
    return state.q, state.dq


def test_cable_directions_match_the_time_derivative_of_q() -> None:
    rng = np.random.default_rng(3)
    x_l, v_l = rng.normal(size=3), rng.normal(size=3)
    x_Q, v_Q = rng.normal(size=(3, 3)) + np.array([0, 0, -2.0]), rng.normal(size=(3, 3))
    q, dq = _cables(x_l, v_l, x_Q, v_Q)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
    h = 1e-6
    q_p, _ = _cables(x_l + h * v_l, v_l, x_Q + h * v_Q, v_Q)
    q_m, _ = _cables(x_l - h * v_l, v_l, x_Q - h * v_Q, v_Q)
    assert np.allclose(dq, (q_p - q_m) / (2 * h), atol=1e-6)
    assert np.allclose(np.sum(q * dq, axis=1), 0.0, atol=1e-12)  # tangent to S2
    with pytest.raises(ValueError, match="^x_Q"):
        _cables(x_l, v_l, np.tile(x_l, (2, 1)), v_Q[:2])


def test_setpoint_validation() -> None:
    sp = make_rates_thrust((0.1, -0.2, 0.3), 1.0)
    assert sp.thrust == 1.0 and sp.rates == (0.1, -0.2, 0.3)
    with pytest.raises(ValueError, match="^thrust"):  # clipping is the thrust model's
        make_rates_thrust((0.0, 0.0, 0.0), 1.4)
    with pytest.raises(ValueError, match="^thrust"):
        make_rates_thrust((0.0, 0.0, 0.0), -0.01)
    with pytest.raises(ValueError, match="^thrust"):
        make_rates_thrust((0.0, 0.0, 0.0), math.nan)
    with pytest.raises(ValueError, match="^rates"):
        make_rates_thrust((0.0, math.nan, 0.0), 0.5)
    with pytest.raises(ValueError, match="^rates"):
        make_rates_thrust((0.0, 0.0), 0.5)
    with pytest.raises(ValueError, match="^thrust"):
        make_rates_thrust((0.0, 0.0, 0.0), math.inf)


def _odometry(child: int, q: list[float], v: tuple[float, float, float], est: int = 6):
    nan = math.nan
    return mavlink.MAVLink_odometry_message(
        1_000_000, mavlink.MAV_FRAME_LOCAL_NED, child, 1.0, 2.0, -3.0, q, *v, 0.1, 0.2, 0.3,
        [nan] * 21, [nan] * 21, 0, est, 100)


def test_odometry_body_velocity_is_rotated_to_ned() -> None:
    yaw = math.pi / 2  # body x points east
    q = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    d = decode_odometry(_odometry(mavlink.MAV_FRAME_BODY_FRD, q, (1.0, 0.0, 0.0)), t=5.0)
    assert d.problem == ""
    assert np.allclose(d.position.v, [0.0, 1.0, 0.0])
    assert np.allclose(d.position.x, [1.0, 2.0, -3.0])
    assert np.allclose(d.attitude.omega, [0.1, 0.2, 0.3]) and d.position.t == 5.0
    d = decode_odometry(_odometry(mavlink.MAV_FRAME_LOCAL_NED, q, (1.0, 0.0, 0.0)), t=5.0)
    assert np.allclose(d.position.v, [1.0, 0.0, 0.0])
    d = decode_odometry(_odometry(mavlink.MAV_FRAME_BODY_FRD, [math.nan, 0, 0, 0],
                                  (1.0, 0.0, 0.0)), t=5.0)
    assert d.position is None and "attitude" in d.problem
    v = np.array([0.3, -0.4, 0.5])
    assert np.allclose(quat_rotate(np.array([1.0, 0, 0, 0]), v), v)


def test_telemetry_keeps_the_newest_sample_by_its_own_stamp() -> None:
    """Jitter reorders datagrams: the attitude stamped 200 ms, received first, stays
    when the one stamped 180 ms arrives after it; a stamp far behind (the autopilot
    rebooted) is taken."""
    def att(ms: int, roll_rate: float):
        return mavlink.MAVLink_attitude_quaternion_message(ms, 1.0, 0.0, 0.0, 0.0,
                                                           roll_rate, 0.0, 0.0, [0.0] * 4)

    tel = VehicleTelemetry()
    tel.update(att(200, 0.2), t=1.00)
    tel.update(att(180, 0.18), t=1.01)  # older, arrived later
    assert tel.attitude.t_source == 0.2 and tel.attitude.omega[0] == 0.2
    tel.update(att(220, 0.22), t=1.02)
    assert tel.attitude.t_source == pytest.approx(0.22)
    tel.update(att(5, 0.0), t=1.03)  # 215 ms behind is not a reboot ...
    assert tel.attitude.t_source == pytest.approx(0.22)
    tel2 = VehicleTelemetry()
    tel2.update(att(90_000, 1.0), t=100.0)
    tel2.update(att(40, 0.0), t=100.01)  # ... 90 s behind is
    assert tel2.attitude.t_source == pytest.approx(0.04)
    # one frame stamped 0.5 s ahead does not freeze the stream beyond 0.1 s
    tel2.update(att(540, 5.0), t=100.02)
    tel2.update(att(60, 0.06), t=100.03)
    assert tel2.attitude.t_source == pytest.approx(0.54)
    tel2.update(att(200, 0.2), t=100.15)
    assert tel2.attitude.t_source == pytest.approx(0.2)
