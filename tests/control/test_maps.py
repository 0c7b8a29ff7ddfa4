"""Each map of the controller by round trip through two independent plant models."""

import numpy as np
import pytest
from coop_closed_loop import COOP_GAINS, M_L, G, config

from gcs.control import ControllerState, make_controller
from gcs.control.maps import parallel_components, perpendicular_components, thrust_vectors
from gcs.control.model import reduced_accelerations, rotate_body
from gcs.trajectory import Circle
from sim_bridge.physics import translational_accelerations

RNG = np.random.default_rng(7)


def random_cables(n, spread=0.5):
    q = np.array([0.0, 0.0, 1.0]) + spread * RNG.normal(size=(n, 3))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    dq = 0.7 * RNG.normal(size=(n, 3))
    dq -= np.einsum("ij,ij->i", dq, q)[:, None] * q
    return q, dq


def random_attitudes(n, spread=0.2):
    R = []
    for _ in range(n):
        z = np.array([0.0, 0.0, 1.0]) + spread * RNG.normal(size=3)
        z /= np.linalg.norm(z)
        y = np.cross(z, [np.cos(0.3), np.sin(0.3), 0.0])
        y /= np.linalg.norm(y)
        R.append(np.column_stack([np.cross(y, z), y, z]))
    return np.stack(R)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_paper_thrust_maps_give_back_tensions_and_cable_accelerations(n):
    mQ = RNG.uniform(1.0, 2.0, n)
    l = RNG.uniform(0.7, 1.4, n)
    for _ in range(5):
        q, dq = random_cables(n)
        T = RNG.uniform(1.0, 8.0, n)
        tau = RNG.normal(size=(n, 3))
        tau -= np.einsum("ij,ij->i", tau, q)[:, None] * q
        f = thrust_vectors(q, dq, T, tau, M_L, mQ, l)
        np.testing.assert_allclose(np.einsum("ij,ij->i", f, q),
                                   parallel_components(q, dq, T, M_L, mQ, l))
        x_l, v_l = RNG.normal(size=3), RNG.normal(size=3)
        a_l, a_Q, T_plant = translational_accelerations(
            x_l, v_l, x_l - l[:, None] * q, v_l - l[:, None] * dq, -f, M_L, mQ, l)
        ddq = (a_l[None, :] - a_Q) / l[:, None]
        np.testing.assert_allclose(T_plant, T, atol=1e-10)
        perp = ddq - np.einsum("ij,ij->i", ddq, q)[:, None] * q
        np.testing.assert_allclose(perp, tau, atol=1e-10)
        np.testing.assert_allclose(a_l, G * np.array([0, 0, 1.0]) - (T[:, None] * q).sum(0)
                                   / M_L, atol=1e-10)
        a2, ddq2, T2 = reduced_accelerations(q, dq, f, M_L, mQ, l, G)
        np.testing.assert_allclose(T2, T, atol=1e-10)
        np.testing.assert_allclose(ddq2, ddq, atol=1e-10)
        np.testing.assert_allclose(a2, a_l, atol=1e-10)
        fperp = f - np.einsum("ij,ij->i", f, q)[:, None] * q
        np.testing.assert_allclose(fperp, perpendicular_components(q, tau, T, M_L, mQ, l))


def _state(n, t=0.7):
    q, dq = random_cables(n, 0.3)
    x_l = Circle(2.0, np.pi / 2).jet(t)[0] + 0.2 * RNG.normal(size=3)
    v_l = 0.5 * RNG.normal(size=3)
    return ControllerState.from_cables(t, x_l, v_l, q, dq, random_attitudes(n),
                                       np.zeros((n, 3)), np.ones(n))


@pytest.mark.parametrize("kind,n", [("cooperative", 2), ("cooperative-ideal-thrust", 3),
                                    ("single-slung-load", 1)])
def test_controller_thrust_vectors_realise_tension_command_and_cable_law(kind, n):
    kw = {"beta": (0.6, 0.5, 0.55), "azimuths": (0.0, 2.1, 4.2)} if n == 3 else {}
    cfg = config(kind, n=n, **kw)
    ctl = make_controller(cfg, Circle(2.0, np.pi / 2))
    mQ = np.array([v.mass for v in cfg.vehicles])
    l = np.array([v.cable_length for v in cfg.vehicles])
    for _ in range(4):
        st = _state(n)
        out = ctl.compute(st)
        f = out.thrust_vectors
        a_l, a_Q, T = translational_accelerations(st.x_l, st.v_l, st.x_Q, st.v_Q, -f, M_L, mQ,
                                                  l)
        # (8): the tensions the plant produces are T*_i = q_i . (T_id q_id)
        T_star = np.einsum("ij,ij->i", st.q, out.desired_tensions[:, None]
                           * out.desired_cable_directions)
        np.testing.assert_allclose(T, T_star, atol=1e-9)
        # V_q' = -k_w |e_w|^2 with the plant's cable accelerations (Theorem 4, re-derived)
        ddq = (a_l[None, :] - a_Q) / l[:, None]
        qd, dqd, ddqd = out.cable_jets[:, 0], out.cable_jets[:, 1], out.cable_jets[:, 2]
        wd = np.cross(qd, dqd)
        eq = st.q - qd
        ew = st.dq - np.cross(wd, st.q)
        dew = ddq - np.cross(np.cross(qd, ddqd), st.q) - np.cross(wd, st.dq)
        vdot = COOP_GAINS["k_q"] * np.sum(eq * (st.dq - dqd)) + np.sum(ew * dew)
        assert vdot == pytest.approx(-COOP_GAINS["k_w"] * np.sum(ew * ew), rel=1e-9, abs=1e-9)
        assert out.lyapunov.cable == pytest.approx(
            0.5 * COOP_GAINS["k_q"] * np.sum(eq * eq) + 0.5 * np.sum(ew * ew))


def _advance(ctl, st, h, steps=20):
    """RK4 of the ideal-thrust closed loop (model 3) for time h, the law continuous."""
    mQ = np.array([v.mass for v in ctl.config.vehicles])
    l = np.array([v.cable_length for v in ctl.config.vehicles])

    def d(t, y):
        q = y[2] / np.linalg.norm(y[2], axis=1, keepdims=True)
        s = ControllerState.from_cables(t, y[0], y[1], q, y[3], st.R, st.omega, l)
        a, ddq, _ = reduced_accelerations(q, y[3], ctl.compute(s).thrust_vectors, M_L, mQ, l,
                                          G)
        return [y[1], a, y[3], ddq]

    y, t, dt = [st.x_l, st.v_l, st.q, st.dq], st.t, h / steps
    for _ in range(steps):
        k1 = d(t, y)
        k2 = d(t + dt / 2, [a + dt / 2 * b for a, b in zip(y, k1, strict=True)])
        k3 = d(t + dt / 2, [a + dt / 2 * b for a, b in zip(y, k2, strict=True)])
        k4 = d(t + dt, [a + dt * b for a, b in zip(y, k3, strict=True)])
        y = [a + dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
             for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4, strict=True)]
        t += dt
    q = y[2] / np.linalg.norm(y[2], axis=1, keepdims=True)
    return ControllerState.from_cables(t, y[0], y[1], q, y[3], st.R, st.omega, l)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_analytic_derivatives_are_those_of_the_closed_loop(n):
    """q_id', q_id'' and r*' equal finite differences along the (ideal) closed loop."""
    kind = "single-slung-load" if n == 1 else "cooperative"
    kw = {"beta": (0.6, 0.5, 0.55), "azimuths": (0.0, 2.1, 4.2)} if n == 3 else {}
    ctl = make_controller(config(kind, n=n, **kw), Circle(2.0, np.pi / 2))
    st = _state(n)
    h = 5e-4
    o0 = ctl.compute(st)
    op = ctl.compute(_advance(ctl, st, h))
    om = ctl.compute(_advance(ctl, st, -h))
    qd = [o.desired_cable_directions for o in (om, o0, op)]
    np.testing.assert_allclose(o0.cable_jets[:, 1], (qd[2] - qd[0]) / (2 * h), atol=1e-4)
    np.testing.assert_allclose(o0.cable_jets[:, 2], (qd[2] - 2 * qd[1] + qd[0]) / h**2,
                               atol=2e-3)
    np.testing.assert_allclose(o0.r_star_rate, (op.r_star - om.r_star) / (2 * h), atol=1e-4)


def test_body_rates_turn_the_thrust_axis_as_the_rate_law_asks():
    cfg = config("cooperative")
    ctl = make_controller(cfg, Circle(2.0, np.pi / 2))
    st = _state(2)
    out = ctl.compute(st)
    h = 1e-6
    r0 = st.R[:, :, 2]
    rp = rotate_body(st.R, out.body_rates, h)[:, :, 2]
    rm = rotate_body(st.R, out.body_rates, -h)[:, :, 2]
    rdot = (rp - rm) / (2 * h)
    rs, rsd = out.r_star, out.r_star_rate
    w = COOP_GAINS["k_Q"] * np.cross(r0, rs) + np.cross(rs, rsd)
    np.testing.assert_allclose(rdot, np.cross(w, r0), atol=1e-7)
    # thrust (17) and the inner Lyapunov derivative -k_Q |r x r*|^2
    Tstar = np.linalg.norm(out.thrust_vectors, axis=1)
    np.testing.assert_allclose(out.thrust_n, Tstar * np.einsum("ij,ij->i", r0, rs))
    wdot = -np.einsum("ij,ij->i", rdot, rs) - np.einsum("ij,ij->i", r0, rsd)
    np.testing.assert_allclose(wdot, -COOP_GAINS["k_Q"]
                               * np.sum(np.cross(r0, rs) ** 2, axis=1), atol=1e-7)


def test_yaw_law_turns_towards_the_reference_heading():
    cfg = config("free-flying-quad", n=1)
    ctl = make_controller(cfg, Circle(2.0, 0.0))  # angular rate 0: a fixed point
    yaw = 0.4  # reference is 0
    R = np.array([[[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]]])
    x = Circle(2.0, 0.0).jet(0.0)[0][None, :]
    out = ctl.compute(ControllerState.from_vehicles(0.0, x, np.zeros((1, 3)), R,
                                                    np.zeros((1, 3))))
    np.testing.assert_allclose(out.body_rates[0], [0.0, 0.0, -cfg.gains.k_yaw * yaw], atol=1e-12)
    assert out.thrust_n[0] == pytest.approx(cfg.vehicles[0].mass * G)


@pytest.mark.parametrize("n", [1, 2, 4])
def test_own_model_matches_the_plant_contract(n):
    mQ = RNG.uniform(1.0, 2.0, n)
    l = RNG.uniform(0.7, 1.4, n)
    for _ in range(5):
        q, dq = random_cables(n)
        f = RNG.normal(size=(n, 3)) * 3 + np.array([0, 0, 15.0])
        x_l, v_l = RNG.normal(size=3), RNG.normal(size=3)
        a_l, a_Q, T = translational_accelerations(x_l, v_l, x_l - l[:, None] * q,
                                                  v_l - l[:, None] * dq, -f, M_L, mQ, l)
        a2, ddq, T2 = reduced_accelerations(q, dq, f, M_L, mQ, l, G)
        np.testing.assert_allclose(a2, a_l, atol=1e-10)
        np.testing.assert_allclose(ddq, (a_l[None, :] - a_Q) / l[:, None], atol=1e-10)
        np.testing.assert_allclose(T2, T, atol=1e-10)


def test_the_tension_command_never_asks_a_cable_to_push():
    """Cable 0 turned 120 deg from its target: (8) would ask for a negative tension;
    the command is held at the floor (min_tension_command_n) and the plant, driven by
    the commanded thrust vectors, then sees that tension on it, and (8) on the other."""
    from gcs.control import CooperativeGains

    gains = CooperativeGains(**{**COOP_GAINS, "min_tension_command_n": 0.5})
    cfg = config("cooperative-ideal-thrust", n=2, gains=gains)
    ctl = make_controller(cfg, Circle(2.0, np.pi / 2))
    mQ = np.array([v.mass for v in cfg.vehicles])
    l = np.array([v.cable_length for v in cfg.vehicles])
    t = 0.7
    ref = ctl.compute(_state(2, t))
    qd = ref.desired_cable_directions
    axis = np.cross(qd[0], [0.0, 0.0, 1.0])
    axis /= np.linalg.norm(axis)
    ang = np.deg2rad(120.0)  # Rodrigues: q_d0 turned by 120 deg
    q0 = qd[0] * np.cos(ang) + np.cross(axis, qd[0]) * np.sin(ang)
    q = np.array([q0, qd[1]])
    x_l = Circle(2.0, np.pi / 2).jet(t)[0]
    st = ControllerState.from_cables(t, x_l, np.zeros(3), q, np.zeros((2, 3)),
                                     random_attitudes(2), np.zeros((2, 3)), l)
    out = ctl.compute(st)
    T_star = np.einsum("ij,ij->i", q, out.desired_tensions[:, None]
                       * out.desired_cable_directions)
    assert T_star[0] < 0.0 < T_star[1]  # what (8) alone would command
    _, _, T = translational_accelerations(st.x_l, st.v_l, st.x_Q, st.v_Q,
                                          -out.thrust_vectors, M_L, mQ, l)
    np.testing.assert_allclose(T, [0.5, T_star[1]], atol=1e-9)
