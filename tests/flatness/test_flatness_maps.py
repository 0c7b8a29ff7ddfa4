"""Forward / inverse flat maps: round trips against two independent models."""

import numpy as np
import pytest

from gcs.control.model import reduced_accelerations
from gcs.flatness import FlatModel, SingularScheduleError, forward, inverse, tension_ratios
from gcs.trajectory import Circle, FigureEight, Helix
from sim_bridge.physics import translational_accelerations

G = 9.80665


def model(n=2, beta=None, az=None, masses=None):
    if beta is None:
        beta = (0.0,) if n == 1 else (np.pi / 4, np.pi / 5, 0.6, 0.5)[:n]
    if az is None:
        az = {1: (0.0,), 2: (0.3, 0.3 + np.pi)}.get(n, tuple(2 * np.pi * np.arange(n) / n + 0.2))
    masses = masses or (1.5, 1.2, 1.4, 1.6)[:n]
    return FlatModel(0.5, masses, (1.0, 1.3, 0.8, 1.1)[:n], beta, az, G)


REFS = [Circle(2.0, np.pi / 2), Helix(2.0, np.pi / 2, 0.5, 1.3), FigureEight(3.0, 2.0, 0.8)]


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("ref", REFS, ids=["circle", "helix", "eight"])
def test_forward_thrusts_reproduce_the_flat_motion_in_both_models(n, ref):
    fm = model(n)
    l = np.array(fm.cable_lengths)
    mQ = np.array(fm.quad_masses)
    for t in (0.3, 1.7, 4.1):
        X = ref.jet(t)
        st = forward(X, fm)
        assert st.singular is None
        q, dq = st.q[:, 0], st.q[:, 1]
        f = st.thrust_vectors[:, 0]
        # the plant (sim_bridge, Newton + constraint): thrust force is -T_Qi r_Qi
        a_l, a_Q, T = translational_accelerations(X[0], X[1], st.x_Q[:, 0], st.x_Q[:, 1], -f,
                                                  fm.load_mass, mQ, l)
        np.testing.assert_allclose(a_l, X[2], atol=1e-9)
        np.testing.assert_allclose(a_Q, st.x_Q[:, 2], atol=1e-9)
        np.testing.assert_allclose(T, st.T[:, 0], atol=1e-9)
        # the controller's own reduced model (3)
        a2, ddq, T2 = reduced_accelerations(q, dq, f, fm.load_mass, mQ, l, G)
        np.testing.assert_allclose(a2, X[2], atol=1e-9)
        np.testing.assert_allclose(ddq, st.q[:, 2], atol=1e-9)
        np.testing.assert_allclose(T2, st.T[:, 0], atol=1e-9)


@pytest.mark.parametrize("n", [2, 3])
def test_forward_jets_are_time_derivatives(n):
    fm, ref, h = model(n), Helix(2.0, np.pi / 2, 0.5, 1.3), 1e-5
    t = 2.2
    sp, sm, s0 = forward(ref.jet(t + h), fm), forward(ref.jet(t - h), fm), forward(ref.jet(t), fm)
    for k in range(1, 4):
        np.testing.assert_allclose(s0.q[:, k], (sp.q[:, k - 1] - sm.q[:, k - 1]) / (2 * h),
                                   atol=2e-5)
        np.testing.assert_allclose(s0.T[:, k], (sp.T[:, k - 1] - sm.T[:, k - 1]) / (2 * h),
                                   atol=2e-4)
        np.testing.assert_allclose(s0.x_Q[:, k], (sp.x_Q[:, k - 1] - sm.x_Q[:, k - 1]) / (2 * h),
                                   atol=2e-5)
    np.testing.assert_allclose(s0.thrust_vectors[:, 1], (sp.thrust_vectors[:, 0]
                                                         - sm.thrust_vectors[:, 0]) / (2 * h),
                               atol=2e-4)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_inverse_recovers_the_flat_outputs(n):
    fm = model(n)
    X = Circle(2.0, np.pi / 2).jet(0.8)
    st = forward(X, fm)
    yaw = np.linspace(-1.0, 2.0, n)
    R = np.stack([np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
                  for y in yaw])
    out = inverse(X[0], st.q[:, 0], st.T[:, 0], R)
    assert out.singular == []
    np.testing.assert_allclose(out.beta, fm.beta, atol=1e-9)
    np.testing.assert_allclose(out.yaw, yaw, atol=1e-12)
    np.testing.assert_allclose(out.total_tension, st.total_tension[0], atol=1e-9)
    if n >= 2:
        d = np.angle(np.exp(1j * (out.azimuths - np.array(fm.azimuths))))
        np.testing.assert_allclose(d, 0.0, atol=1e-9)
    if n == 2:
        assert abs(out.gamma - 0.3) < 1e-9


def test_gamma_zero_convention_cables_in_the_east_down_plane_at_hover():
    fm = FlatModel(0.5, (1.5, 1.5), (1.0, 1.0), (np.pi / 4, np.pi / 4), (0.0, np.pi), G)
    st = forward(np.zeros((6, 3)), fm)
    s = np.sqrt(0.5)
    np.testing.assert_allclose(st.q[:, 0], [[0, s, s], [0, -s, s]], atol=1e-12)
    np.testing.assert_allclose(st.T[:, 0], 0.5 * G / (2 * s), atol=1e-12)  # eq. (5)


def test_singular_set_is_reported_not_divided_by():
    fm = model(2)
    X = np.zeros((6, 3))
    X[2] = [0.0, 0.0, G]  # free fall: zero total tension
    st = forward(X, fm)
    assert st.singular and "zero" in st.singular
    assert np.all(np.isnan(st.q))
    X[2] = [3.0, 0.0, G]  # horizontal total tension
    assert "vertical" in forward(X, fm).singular
    R = np.stack([np.eye(3)] * 2)
    s = np.sqrt(0.5)
    q = np.array([[0, 0.99, 0.14], [0, -0.99, 0.14]])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    out = inverse(np.zeros(3), q, np.array([10.0, 1.0]), R)  # q_t near q_1: beta_2 > pi/2
    assert out.beta[1] > np.pi / 2
    assert any("beta" in m and "outside" in m for m in out.singular)
    out = inverse(np.zeros(3), np.array([[0, s, s], [0, -s, s]]), np.array([3.0, -1.0]), R)
    assert any("slack" in m for m in out.singular)
    out = inverse(np.zeros(3), np.array([[s, 0, -s], [s, 0, s]]), np.array([1.0, 1.0]), R)
    assert any("vertical" in m or "e1" in m for m in out.singular)


def test_tension_distribution_balances_and_rejects_slack():
    for n in (2, 3, 4, 5):
        beta = tuple(np.linspace(0.3, 0.7, n))
        az = (0.1, 0.1 + np.pi) if n == 2 else tuple(2 * np.pi * np.arange(n) / n)
        c = tension_ratios(beta, az)
        b, a = np.array(beta), np.array(az)
        cols = np.vstack([np.cos(b), np.sin(b) * np.cos(a), np.sin(b) * np.sin(a)])
        np.testing.assert_allclose(cols @ c, [1.0, 0.0, 0.0], atol=1e-12)
        assert np.all(c > 0)
    with pytest.raises(SingularScheduleError, match="slack"):
        tension_ratios((0.5, 0.5, 0.5), (0.0, 0.3, 0.6))  # all cables on one side
    with pytest.raises(ValueError, match="span"):
        tension_ratios((0.5, 0.5, 0.5), (0.0, np.pi, 0.0))


def _by_active_sets(A: np.ndarray, floor: float) -> np.ndarray | None:
    """The QP's solution by enumerating which ratios sit on the floor (an independent
    closed form: on each face, the minimum-norm solution of the free ratios; the optimum
    is the feasible candidate of least norm)."""
    import itertools

    n = A.shape[1]
    e1 = np.array([1.0, 0.0, 0.0])
    best = None
    for k in range(n + 1):
        for fixed in itertools.combinations(range(n), k):
            free = [i for i in range(n) if i not in fixed]
            c = np.full(n, floor)
            rhs = e1 - A[:, list(fixed)].sum(axis=1) * floor
            if free:
                Af = A[:, free]
                if np.linalg.matrix_rank(Af) < 3 and len(free) >= 3:
                    continue
                sol, *_ = np.linalg.lstsq(Af, rhs, rcond=None)
                c[free] = sol
            if not np.allclose(A @ c, e1, atol=1e-9) or np.any(c < floor - 1e-9):
                continue
            if best is None or c @ c < best @ best - 1e-12:
                best = c
    return best


def test_the_constrained_split_is_the_qp_optimum_for_every_feasible_schedule() -> None:
    """n = 4, random angles: wherever a split with every ratio >= the floor exists, the
    split is it, at the least norm (checked against the active-set enumeration); where
    the minimum-norm split already respects the floor it is unchanged. The minimum-norm
    split alone refused about a quarter of these feasible schedules (a negative ratio)."""
    from scipy.optimize import linprog

    from gcs.flatness.frame import SingularScheduleError, cable_directions_at_hover

    rng = np.random.default_rng(20261218)
    floor = 0.02
    feasible = unchanged = rescued = 0
    for _ in range(600):
        b, a = rng.uniform(0.1, 1.4, 4), rng.uniform(0.0, 2 * np.pi, 4)
        A = cable_directions_at_hover(b, a)
        exists = linprog(np.zeros(4), A_eq=A, b_eq=[1, 0, 0], bounds=[(floor, None)] * 4,
                         method="highs").status == 0
        if not exists:
            with pytest.raises(SingularScheduleError):
                tension_ratios(tuple(b), tuple(a), floor)
            continue
        feasible += 1
        c = tension_ratios(tuple(b), tuple(a), floor)
        np.testing.assert_allclose(A @ c, [1.0, 0.0, 0.0], atol=1e-10)
        assert np.all(c >= floor - 1e-12)
        np.testing.assert_allclose(c, _by_active_sets(A, floor), atol=1e-7)
        min_norm = A.T @ np.linalg.solve(A @ A.T, [1.0, 0.0, 0.0])
        if np.all(min_norm >= floor):
            unchanged += 1
            np.testing.assert_allclose(c, min_norm, atol=1e-12)
        else:
            rescued += 1
    assert feasible > 200 and unchanged > 0 and rescued > 0.1 * feasible


def test_a_share_above_what_the_angles_allow_is_refused_in_one_line() -> None:
    from gcs.flatness.frame import SingularScheduleError

    with pytest.raises(SingularScheduleError, match="schedule.min_tension_share"):
        tension_ratios((np.pi / 4, np.pi / 4), (), 0.9)  # n = 2: 0.707 each
