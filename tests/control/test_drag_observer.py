"""The drag observer of the cooperative law (gcs.control.disturbance): fed the momentum
of bodies whose forces are written down here in closed form, it must give back each
body's constant force and drag, hold what it learnt when told to, stay bounded, and
keep the system's total right whatever the tension command says."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.control.disturbance import CableSystemDragObserver, DragObserver

G = 9.81
H = 0.01  # s, the control period


def _circle(t: float, radius: float = 2.0, w: float = np.pi / 2) -> tuple:
    """Velocity and acceleration (NED) of a body on the paper's circle at height."""
    v = radius * w * np.array([np.cos(w * t), -np.sin(w * t), 0.0])
    a = radius * w * w * np.array([-np.sin(w * t), -np.cos(w * t), 0.0])
    return v, a


def test_a_constant_force_and_a_drag_are_fitted_on_a_circle() -> None:
    """One 0.5 kg body circling at pi m/s, pushed by 0.5 N north and a 0.1 N s/m drag:
    the known force is what makes the motion less that unknown force."""
    m, d0, c = 0.5, np.array([0.5, -0.2, 0.0]), 0.1
    obs = DragObserver(np.array([m]), G, bandwidth_hz=1.0, horizontal=True)
    for k in range(2001):
        t = k * H
        v, a = _circle(t)
        d = d0 - c * v
        push = m * a - d - m * G * np.array([0.0, 0.0, 1.0])  # m a = push + m g e3 + d
        theta = obs.update(t, v[None], push[None])
    assert theta[0, :2] == pytest.approx(d0[:2], abs=2e-3)
    assert theta[0, 3] == pytest.approx(c, rel=0.02)
    assert theta[0, 2] == 0.0  # horizontal: the vertical is not learnt


def test_ten_minutes_of_noisy_flight_and_hover_keep_the_fit_right_and_finite() -> None:
    """With forgetting, the fit's covariance must stay symmetric and bounded: it grew
    e-fold every memory (3 s), and after about 100 s the fit jumped to its bounds, then
    to NaN; a hover, which teaches no drag, grew it without end. Five minutes of
    circling with 1 cm/s of velocity noise, then five of hovering."""
    rng = np.random.default_rng(1)
    m, d0, c = 0.5, np.array([0.5, -0.2, 0.0]), 0.1
    obs = DragObserver(np.array([m]), G, bandwidth_hz=1.0, horizontal=True)
    circling, hovering = [], []
    for k in range(60_000):
        t = k * H
        v, a = _circle(t) if t < 300.0 else (np.zeros(3), np.zeros(3))
        push = m * a - (d0 - c * v) - m * G * np.array([0.0, 0.0, 1.0])
        theta = obs.update(t, (v + 0.01 * rng.standard_normal(3))[None], push[None])
        assert np.all(np.isfinite(theta))
        (circling if 290.0 <= t < 300.0 else hovering if t >= 590.0 else []).append(
            theta[0].copy())
    # over the last 10 s of each (the noise differentiated is 0.1 N after the filter)
    late = np.mean(circling, axis=0)
    assert late[:2] == pytest.approx(d0[:2], abs=0.01)
    assert late[3] == pytest.approx(c, abs=0.01)
    # hovering, d0 - c v = d0: the force is right whatever the drag fit forgot
    assert np.mean(hovering, axis=0)[:2] == pytest.approx(d0[:2], abs=0.01)


def test_the_vertical_is_fitted_when_asked_and_gravity_is_not_a_disturbance() -> None:
    m = 1.5
    obs = DragObserver(np.array([m]), G, bandwidth_hz=1.0)
    d = np.array([0.3, 0.0, -0.4])
    for k in range(1001):  # hovering: the rotors hold the weight and the force
        theta = obs.update(k * H, np.zeros((1, 3)), (-m * G * np.array([0, 0, 1.0]) - d)[None])
    assert theta[0, :3] == pytest.approx(d, abs=1e-6)


def test_a_gust_is_followed_at_the_filters_bandwidth() -> None:
    """The force changes at 0.05 Hz (a gust far slower than the 1 Hz filter): the
    estimate follows within a tenth of its swing (the filter's lag is 5 % of it; the
    rest is the drag fit, which the changing force moves a little)."""
    m, c = 0.5, 0.1
    obs = DragObserver(np.array([m]), G, bandwidth_hz=1.0, horizontal=True)
    worst = 0.0
    for k in range(3001):
        t = k * H
        v, a = _circle(t)
        d0 = np.array([0.5 + 0.2 * np.sin(2 * np.pi * 0.05 * t), 0.0, 0.0])
        push = m * a - (d0 - c * v) - m * G * np.array([0.0, 0.0, 1.0])
        theta = obs.update(t, v[None], push[None])
        if t > 10.0:
            worst = max(worst, abs(theta[0, 0] - d0[0]))
    assert worst < 0.04  # N, of a 0.4 N swing
    assert theta[0, 3] == pytest.approx(c, rel=0.1)


def test_nothing_comes_out_before_the_filters_settle_or_while_learning_is_held() -> None:
    m = 1.0
    obs = DragObserver(np.array([m]), G, bandwidth_hz=1.0, horizontal=True)
    push = np.array([[-0.5, 0.0, -m * G]])  # 0.5 N unknown north force, at rest
    for k in range(50):  # 0.5 s: under SETTLE_MIN_S
        theta = obs.update(k * H, np.zeros((1, 3)), push)
    assert not theta.any()
    for k in range(50, 300):
        theta = obs.update(k * H, np.zeros((1, 3)), push)
    assert theta[0, 0] == pytest.approx(0.5, abs=1e-6)
    held = theta.copy()
    for k in range(300, 400):  # the force changes while learning is held
        theta = obs.update(k * H, np.zeros((1, 3)), np.array([[5.0, 0.0, -m * G]]), learn=False)
    assert theta == pytest.approx(held)


def test_the_estimates_are_bounded() -> None:
    m = 1.0
    obs = DragObserver(np.array([m]), G, bandwidth_hz=1.0, horizontal=True, limit_g=0.5)
    for k in range(500):  # 100 N unknown: beyond the 0.5 g bound
        theta = obs.update(k * H, np.zeros((1, 3)), np.array([[-100.0, 0.0, -m * G]]))
    assert np.linalg.norm(theta[0, :3]) == pytest.approx(0.5 * m * G)
    assert 0.0 <= theta[0, 3] <= 2.0 * m


def test_a_tension_off_its_command_moves_force_between_rows_not_out_of_their_sum() -> None:
    """A load hanging still under two vehicles in a wind (0.5 N on the load, 0.75 N on
    each vehicle): with the true tensions each row is its body's force; with tension
    commands 0.4 N off the rows change but their sum is still the system's 2 N."""
    m_l, mQ = 0.5, np.array([1.5, 1.5])
    wind = np.array([[0.5, 0.0, 0.0], [0.75, 0.0, 0.0], [0.75, 0.0, 0.0]])  # N per body
    c45 = np.sqrt(0.5)
    q = np.array([[c45, 0.0, c45], [-c45, 0.0, c45]])  # quad -> load
    # load: sum T_i q_i = m_l g e3 + d_l; solve T for the true tensions
    A = q.T[[0, 2]]
    T = np.linalg.solve(A, np.array([wind[0, 0], m_l * G]))
    R = np.tile(np.eye(3), (2, 1, 1))  # thrust straight up; the rest is their tilt's
    thrust_vec = T[:, None] * q + mQ[:, None] * G * np.array([0, 0, 1.0]) + wind[1:]
    # rotors give -T_i r_i: pick R_i so that r_i is along the needed force
    thrust = np.linalg.norm(thrust_vec, axis=1)
    for i in range(2):
        z = thrust_vec[i] / thrust[i]
        x = np.cross([0.0, 1.0, 0.0], z)
        x /= np.linalg.norm(x)
        R[i] = np.column_stack([x, np.cross(z, x), z])
    zero = np.zeros(3)
    for tension, expect_rows in ((T, True), (T + np.array([0.4, -0.4]), False)):
        obs = CableSystemDragObserver(m_l, mQ, np.full(2, 40.0), G, bandwidth_hz=1.0)
        for k in range(300):
            theta = obs.observe(k * H, zero, np.zeros((2, 3)), R, thrust, tension, q, m_l)
        if expect_rows:
            assert theta[:, :3] == pytest.approx(wind, abs=1e-6)
        else:
            assert not np.allclose(theta[:, :3], wind, atol=1e-3)
        assert theta[:, 0].sum() == pytest.approx(wind[:, 0].sum(), abs=1e-6)
