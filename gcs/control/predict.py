"""Latency compensation: the state predicted ``dt`` ahead with the controller's own
model (model (3), ``predict_kernel``) under the command currently being executed."""

from __future__ import annotations

import numpy as np

from .model import E3
from .predict_kernel import predict_state, rotate_all
from .state import ControllerState


def predict(state: ControllerState, dt: float, *, load_mass: float | None,
            quad_masses: np.ndarray, cable_lengths: np.ndarray | None, gravity: float,
            thrust_n: np.ndarray | None = None, body_rates: np.ndarray | None = None,
            thrust_vectors: np.ndarray | None = None, substeps: int = 2,
            external_forces: np.ndarray | None = None,
            load_drag: np.ndarray | None = None) -> ControllerState:
    """Integrate model (3) (free quads when ``load_mass`` is None: a load in ``state``
    then moves on at its measured velocity, and ``external_forces`` (n, 3) N act on the
    quads besides their thrust, a cable's known pull) for ``dt`` s. ``load_drag``: the
    observed forces (n + 1, 4) [d0_N, d0_E, d0_D, c], d = d0 - c v, on the load and then on
    each vehicle (``gcs.control.disturbance``; None: none).

    The command is held: either ``thrust_vectors`` (n, 3) T_Qi r_Qi (ideal thrust,
    attitude unchanged), or ``thrust_n`` (n,) N with the attitude turning at
    ``body_rates`` (n, 3) FRD rad/s (R' = R S(omega), f_i = T_Qi R_i e3).
    RK4 with ``substeps`` steps; q renormalised. ``omega`` is kept as measured.
    """
    if not dt > 0.0:
        return state
    ideal = thrust_vectors is not None
    if not ideal and (thrust_n is None or body_rates is None):
        raise ValueError("predict: give thrust_vectors, or thrust_n and body_rates")
    n = state.n
    mQ = np.asarray(quad_masses, dtype=float)
    rates = np.zeros((n, 3)) if ideal else np.asarray(body_rates, dtype=float)
    thrust = np.zeros(n) if ideal else np.asarray(thrust_n, dtype=float)
    f_fixed = np.asarray(thrust_vectors, dtype=float) if ideal else np.zeros((n, 3))
    if load_mass is None:
        R_new = state.R if ideal else rotate_all(state.R, rates, dt)
        # free quads: a = g e3 - f / m; f turns with R, integrate by RK4 on (x, v)
        h = dt / substeps
        x, v = state.x_Q.copy(), state.v_Q.copy()
        for s in range(substeps):
            tau = s * h
            f = [f_fixed if ideal else thrust[:, None] * rotate_all(state.R, rates, tt)[:, :, 2]
                 for tt in (tau, tau + h / 2, tau + h)]
            a = [gravity * E3[None, :] - fk / mQ[:, None] for fk in f]
            if external_forces is not None:
                a = [ak + external_forces / mQ[:, None] for ak in a]
            x = x + h * v + h * h / 6 * (a[0] + 2 * a[1])
            v = v + h / 6 * (a[0] + 4 * a[1] + a[2])
        if not state.has_load:
            return ControllerState.trusted(state.t + dt, R_new, state.omega, None, None, None,
                                           None, x, v)
        # a load on slack cables (a ground-to-ground phase): it goes on as measured
        return ControllerState.trusted(state.t + dt, R_new, state.omega,
                                       state.x_l + dt * state.v_l, state.v_l, state.q,
                                       state.dq, x, v)
    l = np.asarray(cable_lengths, dtype=float)
    x_l, v_l, q, dq, x_Q, v_Q, R_new = predict_state(
        state.x_l, state.v_l, state.q, state.dq, state.R, thrust, rates, f_fixed, ideal,
        float(load_mass), mQ, l, float(gravity), float(dt), int(substeps),
        np.zeros((state.n + 1, 4)) if load_drag is None
        else np.asarray(load_drag, dtype=float))
    return ControllerState.trusted(state.t + dt, R_new, state.omega, x_l, v_l, q, dq, x_Q, v_Q)
