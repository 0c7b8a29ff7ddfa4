"""An estimate of the load's mass from the whole system's momentum, online (not the
paper's; ``CooperativeGains.load_mass_time_constant_s``, 0 is off).

The cables are internal to the system of the load and the vehicles, so

    m_l (g - a_lz) = sum_i f_iz - sum_i m_Qi (g - a_Qiz)

(NED, f_i = T_Qi R_i e3 the rotor force, model (3)): the rotors' vertical force minus
what the vehicles' own weight and acceleration take is what holds the load. Both
sides are low-passed with one time constant tau (the accelerations as the derivative
of the low-passed velocities, (v - LP v) / tau, which is exactly LP a) and
m^ = LP numerator / LP denominator. It needs the thrust that acted: the commanded
collective thrust, bounded by each vehicle's maximum, of the previous evaluation.
What it trusts: the thrust model (a 1 % thrust error on two 1.5 kg vehicles and a
0.5 kg load is 7 % of the load's mass) and a vertical drag that is small.

Why not the loop's errors: a gradient law on the load error (m^' = -gamma v~ . u)
drifted on the paper circle, where the error's phase behind the centripetal term is
past 90 deg, and the vertical integral says nothing when the load is lighter than
believed (the cables then carry the difference and the load does not rise).
"""

from __future__ import annotations

import numpy as np

MASS_BOUNDS = (0.5, 2.0)  # of the mission's load mass
SETTLE_TIME_CONSTANTS = 2.0  # the estimate is used from 2 tau on (the filters settled)


class LoadMassEstimator:
    """``update(t, ...) -> the mass to control with``: the mission's until the filters
    have settled, then the momentum estimate, within ``MASS_BOUNDS``."""

    def __init__(self, mass: float, quad_masses: np.ndarray, max_thrust_n: np.ndarray,
                 time_constant_s: float, gravity: float) -> None:
        self.mass0 = float(mass)
        self.mQ = np.asarray(quad_masses, dtype=float)
        self.max_thrust = np.asarray(max_thrust_n, dtype=float)
        self.tau = float(time_constant_s)
        self.g = float(gravity)
        self.reset()

    def reset(self) -> None:
        self.mass = self.mass0
        self._t: float | None = None
        self._t0: float | None = None
        self._lp_fz = 0.0
        self._lp_vQ = np.zeros(self.mQ.shape[0])
        self._lp_vl = 0.0

    def settled(self, t: float) -> bool:
        """True once the estimate is in use (always, when it is off)."""
        return self.tau <= 0.0 or (self._t0 is not None
                                   and t - self._t0 >= SETTLE_TIME_CONSTANTS * self.tau)

    def update(self, t: float, R: np.ndarray, thrust_n: np.ndarray, v_Q: np.ndarray,
               v_l: np.ndarray) -> float:
        """Advance to t: R (n, 3, 3) attitudes, thrust_n (n,) the last commanded
        collective thrusts, v_Q (n, 3), v_l (3,) velocities, NED."""
        if self.tau <= 0.0:
            return self.mass
        T = np.minimum(np.maximum(thrust_n, 0.0), self.max_thrust)
        fz = float(T @ R[:, 2, 2])  # sum_i T_i (R_i e3)_z
        vQz, vlz = v_Q[:, 2], float(v_l[2])
        if self._t is None:
            self._t = self._t0 = t
            self._lp_fz, self._lp_vQ, self._lp_vl = fz, vQz.copy(), vlz
            return self.mass
        dt = min(max(t - self._t, 0.0), self.tau)
        self._t = t
        w = dt / self.tau
        self._lp_fz += w * (fz - self._lp_fz)
        self._lp_vQ = self._lp_vQ + w * (vQz - self._lp_vQ)
        self._lp_vl += w * (vlz - self._lp_vl)
        a_Q = (vQz - self._lp_vQ) / self.tau  # LP of the vertical accelerations
        a_l = (vlz - self._lp_vl) / self.tau
        num = self._lp_fz - float(self.mQ @ (self.g - a_Q))
        den = self.g - a_l
        if t - self._t0 >= SETTLE_TIME_CONSTANTS * self.tau and den > 0.5 * self.g:
            lo, hi = MASS_BOUNDS
            self.mass = min(max(num / den, lo * self.mass0), hi * self.mass0)
        return self.mass
