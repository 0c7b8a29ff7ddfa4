"""Test helpers: the paper's setup and closed loops integrated with the controller's
own model (RK4, the law evaluated continuously inside the integrator)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gcs.control import (
    ControllerConfig,
    ControllerState,
    CooperativeGains,
    FlatOutputSchedule,
    FreeFlyingGains,
    LoadModel,
    VehicleModel,
    make_controller,
)
from gcs.control.model import reduced_accelerations, skew
from gcs.flatness import FlatModel, forward

M_L, M_Q, L, G = 0.5, 1.5, 1.0, 9.80665
OFFSET = np.array([3.0, -2.0, 2.0])  # paper, section 4 (an offset from the start point)
# the suggested gains of docs/controller.md (peak thrust 28.8 N < 4 x 8 N from the offset)
COOP_GAINS = dict(k_x=2.0, k_v=2.5, k_q=12.0, k_w=7.0, k_Q=20.0, k_yaw=2.0, inner_weight=10.0)
# stiffer gains: settle sooner, for tests about steady-state accuracy on short runs
STIFF_GAINS = dict(k_x=4.0, k_v=4.0, k_q=25.0, k_w=10.0, k_Q=20.0, k_yaw=2.0, inner_weight=10.0)


def config(kind: str, n: int = 2, beta=None, azimuths=None, gains=None, **kw) -> ControllerConfig:
    if gains is None:
        gains = FreeFlyingGains(k_x=2.0, k_v=2.5, k_Q=20.0, k_yaw=2.0) \
            if kind.startswith("free-flying") else CooperativeGains(**COOP_GAINS)
    if beta is None:
        beta = (0.0,) if n == 1 else (np.pi / 4,) * n
    load = None if kind == "free-flying-quad" else LoadModel(M_L)
    return ControllerConfig(kind=kind, vehicles=tuple(VehicleModel(M_Q, L, 32.0)
                                                      for _ in range(n)),
                            load=load, gains=gains,
                            schedule=FlatOutputSchedule(beta=beta, azimuths=azimuths),
                            control_rate_hz=100.0, **kw)


def flat_model(cfg: ControllerConfig) -> FlatModel:
    sch = cfg.schedule
    return FlatModel(M_L, tuple(v.mass for v in cfg.vehicles),
                     tuple(v.cable_length for v in cfg.vehicles), sch.beta,
                     sch.cable_azimuths(), cfg.gravity)


def rotation_with_z(r: np.ndarray) -> np.ndarray:
    z = r / np.linalg.norm(r)
    y = np.cross(z, [1.0, 0.0, 0.0])
    y /= np.linalg.norm(y)
    return np.column_stack([np.cross(y, z), y, z])


def _orthonormal(R: np.ndarray) -> np.ndarray:
    U, _, Vt = np.linalg.svd(R)
    return U @ Vt


@dataclass
class Run:
    t: np.ndarray
    err: np.ndarray  # |x_l - x_ld| (or vehicle error for free-flying-quad)
    v_load: np.ndarray
    v_cable: np.ndarray
    v_inner: np.ndarray
    v_total: np.ndarray
    min_tension: np.ndarray
    max_thrust: np.ndarray


def run_coupled(cfg: ControllerConfig, traj, t_end: float, dt: float, *,
                kinematic_inner: bool, offset: np.ndarray = OFFSET, zoh: bool = False) -> Run:
    """Load + n quads, model (3). Ideal thrust: f_i = the commanded thrust vector.
    Kinematic inner loop: f_i = T_Qi R_i e3 with R_i' = R_i S(omega_i) (omega as
    commanded). zoh: the law is evaluated once per step (for stateful filters)."""
    ctl = make_controller(cfg, traj)
    n = cfg.n
    mQ = np.array([v.mass for v in cfg.vehicles])
    l = np.array([v.cable_length for v in cfg.vehicles])
    fs = forward(traj.jet(0.0), flat_model(cfg))
    R0 = np.stack([rotation_with_z(fs.thrust_vectors[i, 0]) for i in range(n)])
    y = [traj.jet(0.0)[0] + offset, np.zeros(3), fs.q[:, 0].copy(), np.zeros((n, 3)), R0]

    def deriv(t, y):
        x, v, q, dq, R = y
        q = q / np.linalg.norm(q, axis=1, keepdims=True)
        R = np.stack([_orthonormal(Ri) for Ri in R])
        st = ControllerState.from_cables(t, x, v, q, dq, R, np.zeros((n, 3)), l)
        o = ctl.compute(st)
        f = o.thrust_n[:, None] * R[:, :, 2] if kinematic_inner else o.thrust_vectors
        a, ddq, T = reduced_accelerations(q, dq, f, M_L, mQ, l, G)
        dR = np.stack([R[i] @ skew(o.body_rates[i]) for i in range(n)]) if kinematic_inner \
            else np.zeros_like(R)
        return [v, a, dq, ddq, dR], o, T

    return _integrate(deriv, y, traj, t_end, dt, zoh, lambda y: y[0])


def run_free_quad(cfg: ControllerConfig, traj, t_end: float, dt: float,
                  offset: np.ndarray) -> Run:
    """One quad, no load, kinematic inner loop."""
    ctl = make_controller(cfg, traj)
    m = cfg.vehicles[0].mass
    y = [traj.jet(0.0)[0][None, :] + offset, np.zeros((1, 3)), np.eye(3)[None]]

    def deriv(t, y):
        x, v, R = y
        R = np.stack([_orthonormal(R[0])])
        o = ctl.compute(ControllerState.from_vehicles(t, x, v, R, np.zeros((1, 3))))
        a = G * np.array([0.0, 0.0, 1.0]) - o.thrust_n[:, None] * R[:, :, 2] / m
        return [v, a, np.stack([R[0] @ skew(o.body_rates[0])])], o, np.zeros(1)

    return _integrate(deriv, y, traj, t_end, dt, False, lambda y: y[0][0])


def _integrate(deriv, y, traj, t_end, dt, zoh, position) -> Run:
    rows = []
    t = 0.0
    for _ in range(int(round(t_end / dt)) + 1):
        k1, o, T = deriv(t, y)
        lv = o.lyapunov
        rows.append((t, np.linalg.norm(position(y) - traj.jet(t)[0]), lv.load, lv.cable,
                     lv.inner, lv.total, T.min(), o.thrust_n.max()))
        if zoh:
            y = [a + dt * b for a, b in zip(y, k1, strict=True)]
        else:
            k2 = deriv(t + dt / 2, [a + dt / 2 * b for a, b in zip(y, k1, strict=True)])[0]
            k3 = deriv(t + dt / 2, [a + dt / 2 * b for a, b in zip(y, k2, strict=True)])[0]
            k4 = deriv(t + dt, [a + dt * b for a, b in zip(y, k3, strict=True)])[0]
            y = [a + dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
                 for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4, strict=True)]
        if len(y) == 5:  # back onto the sphere (the integrator drifts off it)
            q = y[2] / np.linalg.norm(y[2], axis=1, keepdims=True)
            y[2], y[3] = q, y[3] - np.einsum("ij,ij->i", y[3], q)[:, None] * q
        t += dt
    a = np.array(rows)
    return Run(*[a[:, k] for k in range(a.shape[1])])
