"""Drag observers: the external force on each body as a constant force and a linear
drag, d = d0 - c v, fitted from its momentum (``DragObserver``).

Newton for a body of momentum p, NED: p' = m g e3 + u + d, u the force the controller
knows it applies (the rotors' thrust -T_i r_i, r_i = R_i e3, from the collective
thrust last commanded and the measured attitude; a cable's pull) and d what the model
does not know: drag, wind, an unmodelled cable.

- On each free-flying vehicle (``DragObserver``, u_i = -T_i r_i): the position law
  adds d^_i to f*_i = T*_i r*_i (f* = m (g e3 - a_d) + d) and d^_i' = -c_i a_d to f*',
  and the latency prediction integrates with d^_i. On ``px4-sitl-quad.yaml`` (SIH's
  1 N s/m drag) against the emulated bridge with an ideal estimate, the mean error of
  8.7 cm (a first-order force observer) became 7.0 cm with the drag model and 0.17 cm
  with the prediction taking the force too (docs/px4.md).
- ``CableSystemDragObserver``: the load and each vehicle on its cable, each fitting a
  constant force and a linear drag (``DragObserver``). The load loop adds the load's
  to its force F = sum T_id q_id (section 3.3) and each vehicle's thrust takes its own
  (``cooperative_law``). Put all of it at the load, the vehicles' drag in a 5 m/s wind
  made the error worse than none (the cables then pull the load against a force on
  the vehicles).

Both fit horizontally. The cooperative law applies the fitted drag c to all three axes
(a linear drag taken as isotropic, as the plant's is: applied horizontally only, the
steady-wind flight ended 1.9 cm off instead of 0.65 cm); the free-flying law applies it
horizontally, its vertical velocity being the take-off's and the landing's. A free
vehicle's d0: before lift-off the ground's push is a
vertical "external force" the observer would learn and then cancel, holding it
down. The load's: a vertical force and an error of the load's mass are one thing in
a hover, and the vertical split between the load and its vehicles needs the tensions,
of which only the command is known; fitted per body the vertical turned the loop
unstable (tilts past 50 deg). The position PD and, for the load, the load-mass
estimate (``gcs.control.load_mass``, whose mass the observer's momentum uses) hold
altitude. Estimates are bounded by ``limit_g`` times the weight (anti-windup).
"""

from __future__ import annotations

import math

import numpy as np

MAX_GAP_S = 0.1  # a longer gap between samples restarts the observer
SETTLE_TIME_CONSTANTS = 5.0  # the drag observer's output is used from 5 tau on...
SETTLE_MIN_S = 1.0  # ...and at least 1 s after it started


class DragObserver:
    """The external force on each of k bodies as a constant force and a linear drag on
    the body's velocity, d_j = d0_j - c_j v_j, fitted from momentum (three axes, or the
    two horizontal ones).

    For body j of momentum p_j and known force u_j (gravity included), over each step
    the residual r = (p_k - p_k-1) / h - (u_k + u_k-1) / 2 (the known force by the
    trapezoid, as the attitude turns within the step) is d at mid-step; r and the
    regressor [1, v] pass the same first-order low-pass (``bandwidth_hz``, which leaves
    the regression exact, d0 being constant) and recursive least squares with the
    forgetting time ``memory_s`` fits d0 and c (3 s: a fit poisoned by a transient is
    forgotten by 10 s, and the drag seen since is kept). The drag c is the body's and changes
    slowly; the wind in d0 = c w gusts, so d0 is taken at the filter's bandwidth from
    the low-passed residual: LP(r) + c LP(v).

    Why a model and not the force alone: the cooperative law puts d into F and into the
    vehicles' thrust, whose derivatives the flat map and r*' need (q_id', q_id''); a
    drag turning with the circle has d' = -c a, and taken as constant it left 0.2 m of
    the 0.12 m it was meant to remove. With the model the derivatives follow along
    the loop (``cooperative_law``); d0's are taken as zero.
    """

    def __init__(self, masses: np.ndarray, gravity: float, bandwidth_hz: float,
                 memory_s: float = 3.0, limit_g: float = 0.5, horizontal: bool = False
                 ) -> None:
        self.m = np.atleast_1d(np.asarray(masses, dtype=float))
        self.axes = 2 if horizontal else 3
        k = self.m.shape[0]
        self.g = float(gravity)
        self.weight = np.zeros((k, 3))
        self.weight[:, 2] = self.m * self.g
        self.tau = 1.0 / (2.0 * math.pi * bandwidth_hz)
        self.memory = float(memory_s)
        self.force_limit = limit_g * self.m * float(gravity)  # N, bound of |d0_j|
        self.drag_limit = 2.0 * self.m  # N s/m: a drag that halves the speed in 0.35 s
        self.theta = np.zeros((k, 4))  # per body [d0_N, d0_E, d0_D, c], the output
        self._fit_theta = np.zeros((k, 4))  # the regression's, over ``memory_s``
        self.reset()

    def reset(self) -> None:
        k = self.m.shape[0]
        self.theta[:] = 0.0
        self._fit_theta[:] = 0.0
        P0 = np.diag([100.0, 100.0, 100.0 if self.axes == 3 else 0.0, 10.0])
        self._P = np.broadcast_to(P0, (k, 4, 4)).copy()
        self._P_trace = float(np.trace(P0))  # the covariance's ceiling (see _fit)
        self._last: tuple[float, np.ndarray, np.ndarray] | None = None
        self._lp_r: np.ndarray | None = None
        self._lp_v = np.zeros((k, 3))
        self._t0: float | None = None

    def update(self, t: float, v: np.ndarray, push: np.ndarray, learn: bool = True
               ) -> np.ndarray:
        """theta (k, 4) at ``t`` from the velocities v (k, 3) and the known forces
        ``push`` (k, 3) at ``t`` besides gravity. With ``learn`` False (a transient the
        model does not hold through: saturated rotors, tensions far from their
        command) the filters run on but the fit and the output are held."""
        v = np.array(v, dtype=float)
        last, self._last = self._last, (t, v, push + self.weight)
        h = None if last is None else t - last[0]
        if h is None or not 0.0 < h <= MAX_GAP_S:
            self._lp_r = None
            self._t0 = t
            self.theta[:] = 0.0
            return self.theta
        r = self.m[:, None] * (v - last[1]) / h - 0.5 * (self._last[2] + last[2])
        v_mid = 0.5 * (v + last[1])
        if self._lp_r is None:
            self._lp_r, self._lp_v = r, v_mid
        else:
            w = min(h / self.tau, 1.0)
            self._lp_r = self._lp_r + w * (r - self._lp_r)
            self._lp_v = self._lp_v + w * (v_mid - self._lp_v)
        if not learn:
            self._t0 = t
            return self.theta
        self._P /= math.exp(-h / self.memory)
        self._fit()
        c = self._fit_theta[:, 3]
        d0 = self._lp_r + c[:, None] * self._lp_v
        d0[:, self.axes:] = 0.0
        norm = np.linalg.norm(d0, axis=1)
        over = norm > self.force_limit
        if np.any(over):  # anti-windup: bounded
            d0[over] *= (self.force_limit[over] / norm[over])[:, None]
        # held until the filters have settled and the fit has seen a second of motion
        if t - self._t0 >= max(SETTLE_TIME_CONSTANTS * self.tau, SETTLE_MIN_S):
            self.theta[:, :3] = d0
            self.theta[:, 3] = c
        return self.theta

    def _fit(self) -> None:
        """One RLS update per axis, every body at once, then the drag's bounds."""
        theta, P = self._fit_theta, self._P
        phi = np.zeros((theta.shape[0], 4))
        for axis in range(self.axes):
            phi[:] = 0.0
            phi[:, axis] = 1.0
            phi[:, 3] = -self._lp_v[:, axis]
            Pphi = np.einsum("kij,kj->ki", P, phi)
            gain = Pphi / (1.0 + np.einsum("ki,ki->k", phi, Pphi))[:, None]
            theta += gain * (self._lp_r[:, axis] - np.einsum("ki,ki->k", phi, theta))[:, None]
            P -= gain[:, :, None] * Pphi[:, None, :]
        # kept symmetric, and bounded: with forgetting, rounding's asymmetry grew e-fold
        # every memory and after about 100 s the fit jumped to its bounds, then NaN; a
        # direction the data does not excite (a hover teaches no drag) would grow without
        # end (a covariance ceiling: the whole matrix scaled, so it stays positive)
        P[:] = 0.5 * (P + P.transpose(0, 2, 1))
        trace = np.einsum("kii->k", P)
        over = trace > self._P_trace
        if np.any(over):
            P[over] *= (self._P_trace / trace[over])[:, None, None]
        theta[:, 3] = np.clip(theta[:, 3], 0.0, self.drag_limit)


class CableSystemDragObserver(DragObserver):
    """``DragObserver`` on the load (row 0) and each vehicle (row 1 + i). The cables'
    pull is taken as the tension command T*_i along the measured cable q_i: on the load
    -sum T*_i q_i, on vehicle i +T*_i q_i with its rotors' -T_i r_i. A tension off the
    command moves force between a vehicle's row and the load's; their sum, the
    system's, needs no tension at all."""

    def __init__(self, load_mass: float, vehicle_masses: np.ndarray, max_thrust_n: np.ndarray,
                 gravity: float, bandwidth_hz: float, memory_s: float = 3.0) -> None:
        self.max_thrust = np.asarray(max_thrust_n, dtype=float)
        mQ = np.asarray(vehicle_masses, dtype=float)
        m = np.concatenate([[float(load_mass)], mQ])
        super().__init__(m, gravity, bandwidth_hz, memory_s, horizontal=True)
        self._v = np.zeros((mQ.shape[0] + 1, 3))

    def observe(self, t: float, v_l: np.ndarray, v_Q: np.ndarray, R: np.ndarray,
                thrust: np.ndarray, tension: np.ndarray, q: np.ndarray,
                load_mass: float, learn: bool = True) -> np.ndarray:
        """theta (n + 1, 4): the load's, then each vehicle's [d0_N, d0_E, d0_D, c], from
        the velocities, attitudes R (n, 3, 3), collective thrusts (n,) N, the tension
        commands (n,) N acting since the last update and the cables q (n, 3).
        ``load_mass``: the controller's belief now (it may estimate it: a load heavier
        than believed would look like a force along its acceleration)."""
        if load_mass != self.m[0]:  # the bounds follow the mass too
            scale = load_mass / self.m[0]
            self.force_limit[0] *= scale
            self.drag_limit[0] *= scale
            self.m[0] = load_mass
            self.weight[0, 2] = load_mass * self.g
        thrust = np.minimum(np.maximum(thrust, 0.0), self.max_thrust)  # what rotors give
        pull = np.maximum(tension, 0.0)[:, None] * q  # a cable cannot push
        push = np.empty((q.shape[0] + 1, 3))
        push[0] = -pull.sum(axis=0)
        push[1:] = pull - thrust[:, None] * R[:, :, 2]
        self._v[0] = v_l
        self._v[1:] = v_Q
        return self.update(t, self._v, push, learn)
