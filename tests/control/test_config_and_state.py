"""Bad input names the field; states build from the measurements the GCS has."""

import numpy as np
import pytest
from coop_closed_loop import config

from gcs.control import (
    ControllerConfig,
    ControllerState,
    CooperativeGains,
    FlatOutputSchedule,
    FreeFlyingGains,
    LoadModel,
    VehicleModel,
    make_controller,
    quat_to_rotation,
)
from gcs.trajectory import Circle

GAINS = CooperativeGains(k_x=4, k_v=4, k_q=25, k_w=10, k_Q=20, k_yaw=2)
VEH = VehicleModel(1.5, 1.0, 32.0)


@pytest.mark.parametrize("build,field", [
    (lambda: VehicleModel(-1.0, 1.0, 32.0), "mass"),
    (lambda: VehicleModel(1.5, 0.0, 32.0), "cable_length"),
    (lambda: VehicleModel(1.5, 1.0, float("nan")), "max_thrust_n"),
    (lambda: VehicleModel(1.5, 1.0, 32.0, inertia_diag=(1, 2)), "inertia_diag"),
    (lambda: LoadModel(0.0), "mass"),
    (lambda: CooperativeGains(k_x=4, k_v=-4, k_q=25, k_w=10, k_Q=20, k_yaw=2), "k_v"),
    (lambda: FreeFlyingGains(k_x=4, k_v=4, k_Q=0, k_yaw=2), "k_Q"),
    (lambda: FlatOutputSchedule(beta=(0.5, 1.7)), r"beta\[1\]"),
    (lambda: FlatOutputSchedule(beta=(0.5,)), r"beta\[0\]"),
    (lambda: FlatOutputSchedule(beta=(0.5, 0.5, 0.5)), "azimuths"),
    (lambda: FlatOutputSchedule(beta=(0.5, 0.5), yaw=(0.0,)), "yaw"),
    (lambda: ControllerConfig("cooperative", (VEH, VEH), LoadModel(0.5), GAINS,
                              FlatOutputSchedule(beta=(0.5, 0.5)), 0.0), "control_rate_hz"),
    (lambda: ControllerConfig("cooperative", (VEH,), LoadModel(0.5), GAINS,
                              FlatOutputSchedule(beta=(0.5, 0.5)), 100.0), "schedule"),
    (lambda: ControllerConfig("cooperative", (VEH, VEH), None, GAINS,
                              FlatOutputSchedule(beta=(0.5, 0.5)), 100.0), "load"),
    (lambda: ControllerConfig("free-flying", (VEH, VEH), LoadModel(0.5), GAINS,
                              FlatOutputSchedule(beta=(0.5, 0.5)), 100.0), "gains"),
    (lambda: ControllerConfig("hovering", (VEH, VEH), LoadModel(0.5), GAINS,
                              FlatOutputSchedule(beta=(0.5, 0.5)), 100.0), "kind"),
    (lambda: config("cooperative", r_star_derivative="numeric"), "r_star_derivative"),
    (lambda: config("cooperative", prediction_horizon_s=-0.01), "prediction_horizon_s"),
    (lambda: config("cooperative", cable_direction_derivative="filtered"), "r_star_derivative"),
    (lambda: ControllerConfig("cooperative", (VEH, VehicleModel(1.5, None, 32.0)), LoadModel(0.5),
                              GAINS, FlatOutputSchedule(beta=(0.5, 0.5)), 100.0),
     r"vehicles\[1\].cable_length"),
])
def test_bad_parameters_raise_one_line_naming_the_field(build, field):
    with pytest.raises(ValueError, match=field) as info:
        build()
    assert "\n" not in str(info.value)


def test_yaw_references_follow_the_schedule():
    sch = FlatOutputSchedule(beta=(0.5, 0.5), yaw=(0.1, -0.2), yaw_rate=(0.0, 0.3))
    refs = sch.yaw_references()
    assert refs[0].at(2.0) == (0.1, 0.0)
    assert refs[1].at(2.0) == pytest.approx((0.4, 0.3))


def test_slack_schedule_is_rejected_when_the_controller_is_built():
    cfg = config("cooperative-ideal-thrust", n=3, beta=(0.5, 0.5, 0.5),
                 azimuths=(0.0, 0.2, 0.4))
    with pytest.raises(ValueError, match="slack"):
        make_controller(cfg, Circle(2.0, 1.0))


@pytest.mark.parametrize("drop", [9.80665 / 2.0, 8.0])
def test_total_tension_without_downward_part_is_reported(drop):
    """k_x (x_ld - x_l)_z = -g cancels gravity (F = 0), beyond that F points up."""
    from gcs.control import SingularReferenceError
    from gcs.trajectory import Hover

    ctl = make_controller(config("cooperative"), Hover([0.0, 0.0, -5.0]))
    q = np.array([[0.0, np.sqrt(0.5), np.sqrt(0.5)], [0.0, -np.sqrt(0.5), np.sqrt(0.5)]])
    x_l = np.array([0.0, 0.0, -5.0 - drop * 2.0 / ctl.config.gains.k_x])  # far above the ref
    st = ControllerState.from_cables(3.0, x_l, np.zeros(3), q, np.zeros((2, 3)),
                                     np.stack([np.eye(3)] * 2), np.zeros((2, 3)), np.ones(2))
    with pytest.raises(SingularReferenceError, match="t = 3.000 s"):
        ctl.compute(st)


def test_state_from_positions_gives_unit_cables_and_tangent_rates():
    x_l = np.array([0.0, 0.0, 0.0])
    x_Q = np.array([[0.0, -0.7, -0.7], [0.1, 0.7, -0.72]])
    v_l = np.array([0.3, 0.0, 0.1])
    v_Q = np.array([[0.0, 0.2, 0.0], [0.1, 0.0, -0.3]])
    R = np.stack([np.eye(3)] * 2)
    st = ControllerState.from_positions(1.0, x_l, v_l, x_Q, v_Q, R, np.zeros((2, 3)))
    np.testing.assert_allclose(np.linalg.norm(st.q, axis=1), 1.0)
    np.testing.assert_allclose(np.einsum("ij,ij->i", st.q, st.dq), 0.0, atol=1e-15)
    np.testing.assert_allclose(st.q[0], [0.0, 0.7, 0.7] / np.linalg.norm([0, 0.7, 0.7]))


def test_state_rejects_malformed_input():
    R = np.stack([np.eye(3)] * 2)
    q = np.array([[0, 0, 1.0], [0, 0, 1.0]])
    with pytest.raises(ValueError, match="q: cable directions"):
        ControllerState(0.0, R, np.zeros((2, 3)), np.zeros(3), np.zeros(3), 2 * q,
                        np.zeros((2, 3)))
    with pytest.raises(ValueError, match="omega"):
        ControllerState(0.0, R, np.zeros((3, 3)), np.zeros(3), np.zeros(3), q, np.zeros((2, 3)))
    with pytest.raises(ValueError, match="x_Q"):
        ControllerState(0.0, R, np.zeros((2, 3)))
    with pytest.raises(ValueError, match="x_l"):
        make_controller(config("cooperative"), Circle(2.0, 1.0)).compute(
            ControllerState.from_vehicles(0.0, np.zeros((2, 3)), np.zeros((2, 3)), R,
                                          np.zeros((2, 3))))


def test_quaternion_convention_is_body_frd_to_ned():
    yaw = 0.7  # about +z (down): nose turns from north towards east
    quat = np.array([[np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]])
    R = quat_to_rotation(quat)[0]
    np.testing.assert_allclose(R @ [1.0, 0.0, 0.0], [np.cos(yaw), np.sin(yaw), 0.0])
