"""Latency compensation: the state predicted ``dt`` ahead with the controller's own
model (``model.py``) under the command currently being executed."""

from __future__ import annotations

import numpy as np

from .model import E3, reduced_accelerations, rotate_body
from .state import ControllerState


def predict(state: ControllerState, dt: float, *, load_mass: float | None,
            quad_masses: np.ndarray, cable_lengths: np.ndarray | None, gravity: float,
            thrust_n: np.ndarray | None = None, body_rates: np.ndarray | None = None,
            thrust_vectors: np.ndarray | None = None, substeps: int = 2) -> ControllerState:
    """Integrate model (3) (or free quads when ``load_mass`` is None) for ``dt`` s.

    The command is held: either ``thrust_vectors`` (n, 3) T_Qi r_Qi (ideal thrust),
    or ``thrust_n`` (n,) with the attitude turning at ``body_rates`` (n, 3) FRD rad/s
    (R' = R S(omega), f_i = T_Qi R_i e3). RK4 with ``substeps`` steps; q renormalised.
    """
    if not dt > 0.0:
        return state
    if thrust_vectors is None and (thrust_n is None or body_rates is None):
        raise ValueError("predict: give thrust_vectors, or thrust_n and body_rates")
    mQ = np.asarray(quad_masses, dtype=float)
    h = dt / substeps
    R0 = state.R
    rates = np.zeros_like(state.omega) if body_rates is None else np.asarray(body_rates)

    def thrust_at(tau: float) -> np.ndarray:
        if thrust_vectors is not None:
            return np.asarray(thrust_vectors, dtype=float)
        R = rotate_body(R0, rates, tau)
        return np.asarray(thrust_n)[:, None] * R[:, :, 2]

    if load_mass is None:
        x, v = state.x_Q.copy(), state.v_Q.copy()

        def deriv_q(tau: float, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, ...]:
            return v, gravity * E3[None, :] - thrust_at(tau) / mQ[:, None]

        tau = 0.0
        for _ in range(substeps):
            k1 = deriv_q(tau, x, v)
            k2 = deriv_q(tau + h / 2, x + h / 2 * k1[0], v + h / 2 * k1[1])
            k3 = deriv_q(tau + h / 2, x + h / 2 * k2[0], v + h / 2 * k2[1])
            k4 = deriv_q(tau + h, x + h * k3[0], v + h * k3[1])
            x = x + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            tau += h
        return ControllerState.from_vehicles(state.t + dt, x, v, rotate_body(R0, rates, dt),
                                             state.omega)

    l = np.asarray(cable_lengths, dtype=float)

    def deriv(tau: float, y: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
        x_l, v_l, q, dq = y
        a_l, ddq, _ = reduced_accelerations(q, dq, thrust_at(tau), load_mass, mQ, l, gravity)
        return v_l, a_l, dq, ddq

    y = (state.x_l, state.v_l, state.q, state.dq)
    tau = 0.0
    for _ in range(substeps):
        k1 = deriv(tau, y)
        k2 = deriv(tau + h / 2, tuple(a + h / 2 * b for a, b in zip(y, k1, strict=True)))
        k3 = deriv(tau + h / 2, tuple(a + h / 2 * b for a, b in zip(y, k2, strict=True)))
        k4 = deriv(tau + h, tuple(a + h * b for a, b in zip(y, k3, strict=True)))
        y = tuple(a + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
                  for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4, strict=True))
        tau += h
    x_l, v_l, q, dq = y
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    dq = dq - np.einsum("ij,ij->i", dq, q)[:, None] * q
    return ControllerState.from_cables(state.t + dt, x_l, v_l, q, dq,
                                       rotate_body(R0, rates, dt), state.omega, l)
