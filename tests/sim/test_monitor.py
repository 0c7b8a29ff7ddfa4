"""The safety monitor names the broken limit, the body, the value and the time."""

from __future__ import annotations

import numpy as np

from gcs.link import Measurements
from gcs.runner.monitor import SafetyLimits, SafetyMonitor
from gcs.runner.recorder import CycleRecord

LIMITS = SafetyLimits(max_tilt_deg=45.0, min_tension_n=0.5, max_thrust_n=(30.0, 30.0),
                      saturation_time_s=0.5, max_load_error_m=2.0,
                      geofence_min=(-5.0, -5.0, -10.0), geofence_max=(5.0, 5.0, 0.0))


def _case(t=1.0, tensions=(3.0, 3.0), tilt=(10.0, 10.0), thrust=(18.0, 18.0),
          x_l=(0.0, 0.0, -3.0), x_ld=(0.0, 0.0, -3.0), x_quads=((0, -0.7, -3.7), (0, 0.7, -3.7))):
    xq = np.array(x_quads, dtype=float)
    m = Measurements(t=t, x_Q=xq, v_Q=np.zeros((2, 3)), quat=np.tile([1.0, 0, 0, 0], (2, 1)),
                     omega=np.zeros((2, 3)), x_l=np.array(x_l), v_l=np.zeros(3),
                     tensions=np.array(tensions))
    rec = CycleRecord(t=t, x_l=np.array(x_l), x_ld=np.array(x_ld), tensions=np.array(tensions),
                      thrust_n=np.array(thrust), thrust_normalized=np.array(thrust) / 32,
                      body_rates=np.zeros((2, 3)), x_quad=xq, x_quad_ref=xq,
                      tilt_deg=np.array(tilt), lyapunov=(0.0, 0.0, 0.0, 0.0))
    return m, rec


def test_nominal_passes() -> None:
    assert SafetyMonitor(LIMITS).check(*_case()) is None


def test_each_limit_is_named() -> None:
    cases = {
        "cable 1: tension 0.200 N": _case(tensions=(3.0, 0.2)),
        "vehicle 0: tilt 50.0 deg": _case(tilt=(50.0, 10.0)),
        "load error 2.500 m": _case(x_ld=(2.5, 0.0, -3.0)),
        "load: position [6.00": _case(x_l=(6.0, 0.0, -3.0), x_ld=(6.0, 0.0, -3.0)),
        "vehicle 1: position": _case(x_quads=((0, -0.7, -3.7), (0, 0.7, 0.5))),
    }
    for expected, case in cases.items():
        message = SafetyMonitor(LIMITS).check(*case)
        assert message is not None and message.startswith(expected), (expected, message)
        assert "t = 1.000 s" in message


def test_thrust_saturation_needs_to_last() -> None:
    mon = SafetyMonitor(LIMITS)
    assert mon.check(*_case(t=1.0, thrust=(30.0, 18.0))) is None
    assert mon.check(*_case(t=1.2, thrust=(18.0, 18.0))) is None  # released: timer resets
    assert mon.check(*_case(t=1.3, thrust=(30.0, 18.0))) is None
    assert mon.check(*_case(t=1.7, thrust=(30.0, 18.0))) is None
    message = mon.check(*_case(t=1.8, thrust=(30.0, 18.0)))
    assert message is not None and message.startswith("vehicle 0: thrust saturated")


def test_cycle_rotations_match_the_controllers_conversion() -> None:
    from gcs.control import quat_to_rotation
    from gcs.runner.cycle import rotations, tilt_deg

    rng = np.random.default_rng(3)
    q = rng.normal(size=(5, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    R = rotations(q)
    assert np.allclose(R, quat_to_rotation(q), atol=1e-14)
    assert np.allclose(np.einsum("nij,nkj->nik", R, R), np.eye(3), atol=1e-12)
    level = rotations(np.array([[1.0, 0.0, 0.0, 0.0]]))
    assert tilt_deg(level)[0] == 0.0


def test_two_vehicles_closer_than_their_rotors_and_the_margin_abort() -> None:
    from dataclasses import replace

    limits = replace(LIMITS, footprints=(0.377, 0.377), separation_margin_m=0.1)
    mon = SafetyMonitor(limits)
    assert mon.check(*_case()) is None  # 1.40 m apart
    message = mon.check(*_case(x_quads=((0, -0.4, -3.7), (0, 0.4, -3.7))))
    assert message == ("vehicles 0 and 1: 0.80 m apart, below the 0.85 m their rotors and "
                       "the margin need, at t = 1.000 s")
    assert SafetyMonitor(LIMITS).check(*_case(x_quads=((0, -0.1, -3.7), (0, 0.1, -3.7)))) is None
