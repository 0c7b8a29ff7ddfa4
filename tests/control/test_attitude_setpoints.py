"""Attitude setpoints (controller.setpoint_mode: attitude): R*_i with body z along r*_i
and heading psi_i, as unit quaternions, checked against scipy's rotations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gcs.control.inner_loop import attitude_setpoints
from gcs.link.setpoints import attitude_target_message, make_rates_thrust


def test_the_body_z_axis_is_r_star_and_the_heading_psi() -> None:
    rng = np.random.default_rng(7)
    r = rng.normal(size=(200, 3)) * [0.4, 0.4, 0.1] + [0.0, 0.0, 1.0]
    r /= np.linalg.norm(r, axis=1, keepdims=True)
    psi = rng.uniform(-np.pi, np.pi, 200)
    q = attitude_setpoints(r, psi)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    R = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()  # scipy: scalar last
    np.testing.assert_allclose(R[:, :, 2], r, atol=1e-12)
    # heading as in Lee et al.: the body x axis in the plane of r* and x_c = (cos psi,
    # sin psi, 0), on x_c's side (so y is perpendicular to x_c)
    xc = np.column_stack([np.cos(psi), np.sin(psi), np.zeros_like(psi)])
    np.testing.assert_allclose(np.sum(R[:, :, 1] * xc, axis=1), 0.0, atol=1e-12)
    assert np.all(np.sum(R[:, :, 0] * xc, axis=1) > 0.0)
    assert np.all(q[:, 0] >= 0.0)


def test_the_message_carries_the_quaternion_with_the_rates_ignored() -> None:
    q = attitude_setpoints(np.array([[0.0, 0.0, 1.0]]), np.array([0.3]))[0]
    msg = attitude_target_message(make_rates_thrust((0.1, 0.2, 0.3), 0.55, q), 1000, 1, 1)
    assert msg.type_mask == 7  # roll, pitch and yaw rates ignored; attitude and thrust used
    np.testing.assert_allclose(msg.q, q, atol=1e-7)
    assert msg.thrust == pytest.approx(0.55)
    rates_only = attitude_target_message(make_rates_thrust((0.1, 0.2, 0.3), 0.55), 1000, 1, 1)
    assert rates_only.type_mask == 128 and list(rates_only.q) == [1.0, 0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="unit quaternion"):
        make_rates_thrust((0.0, 0.0, 0.0), 0.5, (1.0, 1.0, 0.0, 0.0))
