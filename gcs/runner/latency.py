"""Latency compensation between a measurement and the moment its command acts.

A command computed at t is held for one control period (on average it acts half a
period late) and reaches the rotors through the vehicle's rate loop and motors
(a lag of a few tens of ms). The controller is therefore evaluated on the state
predicted ``horizon_s`` ahead (its own model, ``gcs.control.predict``), under the
commands actually in effect over that interval: the rates and thrust relax from
their current values (measured rates; thrust estimated from the command history)
toward the last command with the vehicle's known first-order time constants.
Transport-independent: ``fly`` uses it as ``sim`` does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from gcs.control import ControllerState
from gcs.control.predict import predict


@dataclass(frozen=True)
class ResponseModel:
    """horizon_s: s, look-ahead. control_period_s: s. rate_time_constant_s: s, closed-loop
    body-rate response. thrust_time_constant_s: s, rotor thrust response.
    load_mass, quad_masses, cable_lengths, gravity: the controller's model (SI);
    load_mass None without a load. ideal_thrust: the command is a thrust vector
    applied at once (only the hold is compensated)."""

    horizon_s: float
    control_period_s: float
    rate_time_constant_s: float
    thrust_time_constant_s: float
    load_mass: float | None
    quad_masses: tuple[float, ...]
    cable_lengths: tuple[float, ...] | None
    gravity: float
    ideal_thrust: bool = False


def _mean_relaxation(tau: float, h: float) -> float:
    """Weight of the initial value in the mean of a first-order relaxation over [0, h]."""
    return 0.0 if tau <= 0.0 else tau / h * (1.0 - math.exp(-h / tau))


@njit(cache=True)
def _relax(a: np.ndarray, b: np.ndarray, w: float) -> np.ndarray:
    """a + w (b - a) elementwise (compiled: one call instead of three array operations)."""
    fa = a.ravel()
    fb = b.ravel()
    out = np.empty(fa.shape[0])
    for j in range(fa.shape[0]):
        out[j] = fa[j] + w * (fb[j] - fa[j])
    return out.reshape(a.shape)


class LatencyCompensator:
    """``predict(state) -> state at t + horizon``; ``commanded(output)`` after each cycle."""

    def __init__(self, model: ResponseModel) -> None:
        self.model = model
        self._rates: np.ndarray | None = None  # last commanded body rates (n, 3)
        self._thrust: np.ndarray | None = None  # last commanded thrust (n,) or vectors (n, 3)
        self._thrust_est: np.ndarray | None = None  # estimated rotor thrust at the next cycle
        self._mQ = np.array(model.quad_masses, dtype=float)
        self._l = None if model.cable_lengths is None else np.array(model.cable_lengths)
        h = model.horizon_s
        self._w_rates = _mean_relaxation(model.rate_time_constant_s, h) if h > 0 else 0.0
        self._w_thrust = _mean_relaxation(model.thrust_time_constant_s, h) if h > 0 else 0.0
        tau_T = model.thrust_time_constant_s
        self._alpha = 1.0 if tau_T <= 0 else 1.0 - math.exp(-model.control_period_s / tau_T)

    def predict(self, state: ControllerState) -> ControllerState:
        m = self.model
        if m.horizon_s <= 0.0 or self._thrust is None:
            return state
        if m.ideal_thrust:
            return predict(state, m.horizon_s, load_mass=m.load_mass, quad_masses=self._mQ,
                           cable_lengths=self._l, gravity=m.gravity,
                           thrust_vectors=self._thrust, substeps=1)
        # compiled: as array expressions each of the three operations per line costs ~1 us
        rates = _relax(self._rates, state.omega, self._w_rates)
        thrust = _relax(self._thrust, self._thrust_est, self._w_thrust)
        return predict(state, m.horizon_s, load_mass=m.load_mass, quad_masses=self._mQ,
                       cable_lengths=self._l, gravity=m.gravity, thrust_n=thrust,
                       body_rates=rates, substeps=1)

    def commanded(self, body_rates: np.ndarray, thrust_n: np.ndarray,
                  thrust_vectors: np.ndarray) -> None:
        """Record the command just sent (it acts from now on)."""
        if self.model.ideal_thrust:
            self._thrust = np.array(thrust_vectors, dtype=float)
            return
        cmd = np.array(thrust_n, dtype=float)
        est = cmd if self._thrust_est is None else self._thrust_est
        # the rotor thrust at the next cycle: relaxed toward this command for one period
        self._thrust_est = _relax(est, cmd, self._alpha)
        self._rates = np.array(body_rates, dtype=float)
        self._thrust = cmd
