"""A momentum observer of the horizontal external force on each vehicle.

Newton for vehicle i (NED, the thrust force -T_i r_i, r_i = R_i e3):
    m_i v_i' = m_i g e3 - T_i r_i + d_i,
with d_i what the model does not know: drag, wind, an unmodelled cable. With the
momentum p_i = m_i v_i, the observer
    p^_i' = m_i g e3 - T_i r_i + d^_i,    d^_i = L (p_i - p^_i)
gives d^_i' = L (d_i - d^_i): the estimate follows the true force through a
first-order lag of bandwidth L = 2 pi f (Hz), from measured velocity and attitude
and the collective thrust last commanded (no acceleration is differentiated).
The position law adds d^_i to f*_i = T*_i r*_i (f* = m (g e3 - a_d) + d), so a
steady or slowly turning force (SIH's 1 N s/m drag around a circle turns at the
circle's rate) leaves a residual error scaled by its rate over L.

Horizontal only: before lift-off the ground's push is a vertical "external force"
the observer would learn and then cancel, holding the vehicle down; the position
PD holds altitude. The estimate is bounded by ``limit_g`` times the weight
(anti-windup: the momentum estimate is moved with it).
"""

from __future__ import annotations

import math

import numpy as np

MAX_GAP_S = 0.1  # a longer gap between samples restarts the observer


class HorizontalForceObserver:
    def __init__(self, masses: np.ndarray, gravity: float, bandwidth_hz: float,
                 limit_g: float = 0.5) -> None:
        self.m = np.asarray(masses, dtype=float)
        self.g = float(gravity)
        self.gain = 2.0 * math.pi * bandwidth_hz
        self.limit = limit_g * self.m * self.g  # N per vehicle
        self.d = np.zeros((self.m.shape[0], 3))
        self._p = np.zeros((self.m.shape[0], 2))
        self._t: float | None = None

    def reset(self) -> None:
        self.d[:] = 0.0
        self._t = None

    def update(self, t: float, v: np.ndarray, R: np.ndarray, thrust: np.ndarray) -> np.ndarray:
        """The estimate d^ (n, 3) N at ``t`` from velocities v (n, 3), attitudes R
        (n, 3, 3) and the collective thrusts (n,) N acting since the last update."""
        p = self.m[:, None] * v[:, :2]
        h = None if self._t is None else t - self._t
        self._t = t
        if h is None or not 0.0 < h <= MAX_GAP_S:
            self._p[:] = p
            self.d[:] = 0.0
            return self.d
        push = -thrust[:, None] * R[:, :2, 2]  # horizontal part of -T r
        self._p += h * (push + self.d[:, :2])
        d = self.gain * (p - self._p)
        norm = np.linalg.norm(d, axis=1)
        over = norm > self.limit
        if np.any(over):
            d[over] *= (self.limit[over] / norm[over])[:, None]
            self._p[over] = p[over] - d[over] / self.gain
        self.d[:, :2] = d
        return self.d
