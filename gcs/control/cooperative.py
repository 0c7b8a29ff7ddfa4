"""Cooperative controller (Theorems 4 and 5) around the compiled outer loop."""

from __future__ import annotations

import math

import numpy as np

from gcs.flatness.frame import tension_ratios

from .cooperative_law import DIAG_WIDTH, law_outputs, outer_loop
from .disturbance import CableSystemDragObserver
from .filters import DirtyDerivative, tangent
from .inner_loop import backstepping_rates, rate_law, thrust_direction
from .load_mass import LoadMassEstimator
from .output import ControlOutput, LyapunovValues, Reference, fast_frozen
from .params import ControllerConfig, CooperativeGains
from .state import ControllerState


class SingularReferenceError(ValueError):
    """The commanded total tension left the flat map's domain (Assumption 1)."""


# a longer gap between two evaluations (a stall, a phase without control) is not
# integrated over: the error then was not what the integral should learn from
MAX_INTEGRATION_STEP_S = 0.1


class LoadIntegral:
    """The integral term k_i I of the load loop, I = int (x_ld - x_l) dt, with two
    anti-windup rules: it integrates only while the error is within ``zone_m`` (a large
    transient, like the paper's 4 m start, is the PD's business), and |k_i I| stays
    within ``limit_mps2``. It removes the steady error a constant force leaves (a load
    heavier or lighter than believed, steady wind), where the PD alone leaves
    F / (m_l k_x)."""

    def __init__(self, k_i: float, limit_mps2: float, zone_m: float) -> None:
        self.k_i, self.limit, self.zone = float(k_i), float(limit_mps2), float(zone_m)
        self.term = np.zeros(3)  # k_i I, m/s^2
        self._t: float | None = None

    def reset(self) -> None:
        self.term = np.zeros(3)
        self._t = None

    def update(self, t: float, x_ld: np.ndarray, x_l: np.ndarray) -> None:
        if self.k_i <= 0.0:
            return
        dt = 0.0 if self._t is None else min(max(t - self._t, 0.0), MAX_INTEGRATION_STEP_S)
        self._t = t
        e = x_ld - x_l
        if dt > 0.0 and float(e @ e) < self.zone * self.zone:
            term = self.term + self.k_i * dt * e
            norm = float(np.sqrt(term @ term))
            self.term = term if norm <= self.limit else term * (self.limit / norm)


class CooperativeLaw:
    """kinds 'cooperative', 'cooperative-ideal-thrust' and 'single-slung-load' (n = 1)."""

    def __init__(self, config: ControllerConfig, trajectory: object) -> None:
        gains = config.gains
        assert isinstance(gains, CooperativeGains)
        assert config.load is not None
        self.config = config
        self.traj = trajectory
        self.gains = gains
        n = config.n
        sch = config.schedule
        beta = np.asarray(sch.beta, dtype=float)
        az = np.asarray(sch.cable_azimuths(), dtype=float)
        self.cb, self.sb = np.cos(beta), np.sin(beta)
        self.ca, self.sa = np.cos(az), np.sin(az)
        self.c = tension_ratios(sch.beta, sch.cable_azimuths(), sch.min_tension_share)
        self.m_l = float(config.load.mass)
        self.mQ = np.array([v.mass for v in config.vehicles], dtype=float)
        self.l = np.array([v.cable_length for v in config.vehicles], dtype=float)
        self.psi0 = np.asarray(sch.yaw, dtype=float)
        self.psi_rate = np.asarray(sch.yaw_rates(), dtype=float)
        self.ideal = config.kind == "cooperative-ideal-thrust"
        self.analytic = config.cable_direction_derivative == "analytic"
        self.analytic_r = config.r_star_derivative == "analytic"
        self.need_fdot = self.analytic and self.analytic_r and not self.ideal
        self.backstepping = config.inner_loop_law == "backstepping" and not self.ideal
        self._scal = np.array([self.m_l, config.gravity, gains.k_x, gains.k_v, gains.k_q,
                               gains.k_w, gains.k_i,
                               -math.inf if gains.min_tension_command_n is None
                               else gains.min_tension_command_n], dtype=float)
        self._integral = LoadIntegral(gains.k_i, gains.integral_limit_mps2,
                                      gains.integral_zone_m)
        max_thrust = np.array([v.max_thrust_n for v in config.vehicles])
        self._mass = LoadMassEstimator(self.m_l, self.mQ, max_thrust,
                                       gains.load_mass_time_constant_s, config.gravity)
        self._observer = (CableSystemDragObserver(self.m_l, self.mQ, max_thrust,
                                                  config.gravity, gains.disturbance_observer_hz)
                          if gains.disturbance_observer_hz > 0.0 else None)
        # the observed forces d^ = d0 - c v, rows [d0_N, d0_E, d0_D, c]: the load's, then
        # each vehicle's
        self._drag = np.zeros((n + 1, 4))
        self._tension = np.zeros(n)  # the tension command T*_i last sent (8)
        self._cons = np.ascontiguousarray(np.vstack([self.mQ, self.l, self.cb, self.sb,
                                                     self.ca, self.sa, self.c]))
        self._eps_fz = 1e-9 * self.m_l * config.gravity
        self._f = np.zeros((n, 2, 3))
        self._qd = np.zeros((n, 4, 3))
        self._Td = np.zeros((n, 4))
        self._ew = np.zeros((n, 3))
        self._diag = np.zeros(DIAG_WIDTH)
        self._qd_ext = np.zeros((n, 3, 3))
        self._rstar = np.zeros((n, 3))
        self._rsdot = np.zeros((n, 3))
        self._Tstar = np.zeros(n)
        self._rates = np.zeros((n, 3))
        self._thrust = np.zeros(n)
        self._w_extra = np.zeros((n, 3))
        tau_f = config.filter_time_constant_s
        self._filters = [DirtyDerivative(tau_f) for _ in range(3)]

    @property
    def observed_drag(self) -> np.ndarray | None:
        """(n + 1, 4) [d0_N, d0_E, d0_D, c] of the observed forces d = d0 - c v on the load
        and each vehicle; None when the observer is off."""
        return None if self._observer is None else self._drag

    def reset(self) -> None:
        for flt in self._filters:
            flt.reset()
        self._integral.reset()
        if self._observer is not None:
            self._observer.reset()
            self._drag[:] = 0.0
            self._tension[:] = 0.0
        self._mass.reset()
        self.m_l = self._scal[0] = self._mass.mass

    def _outer(self, X: np.ndarray, st: ControllerState, analytic: bool,
               need_fdot: bool) -> None:
        try:
            outer_loop(X, st.x_l, st.v_l, st.q, st.dq, self._scal, self._cons, analytic,
                       need_fdot, self._qd_ext, self._f, self._qd, self._Td, self._ew,
                       self._diag, self._integral.term, self._drag)
        except ZeroDivisionError:
            raise SingularReferenceError(
                f"t = {st.t:.3f} s: commanded total tension is zero or horizontal "
                "(Assumption 1)") from None

    def compute(self, st: ControllerState) -> ControlOutput:
        if st.x_l is None:
            raise ValueError("state.x_l: the cooperative controller needs the load state")
        t = st.t
        X = self.traj.jet(t)
        self._integral.update(t, X[0], st.x_l)
        if self._mass.tau > 0.0:
            self.m_l = self._scal[0] = self._mass.update(t, st.R, self._thrust, st.v_Q,
                                                         st.v_l)
        if self._observer is not None:  # F = m_l (g e3 - a_d) + d^ (gcs.control.disturbance)
            # learnt once the load's mass is known: a mass off the belief is a force along
            # the acceleration, which the fit took for a drag and took 20 s to forget
            learn = self._mass.settled(t)
            self._drag[:] = self._observer.observe(t, st.v_l, st.v_Q, st.R, self._thrust,
                                                   self._tension, st.q, self.m_l, learn)
        if not self.analytic:  # the paper's option: filtered q_id', q_id''
            self._outer(X, st, False, False)
            qd0 = self._qd[:, 0].copy()
            d1 = tangent(self._filters[0].update(qd0, t), qd0)
            self._qd_ext[:, 1] = d1
            self._qd_ext[:, 2] = self._filters[1].update(d1, t)
        self._outer(X, st, self.analytic, self.need_fdot)
        if self._observer is not None:  # T*_i = q_i . (T_id q_id), floored (8)
            self._tension[:] = np.maximum(
                np.einsum("ij,ij->i", st.q, self._qd[:, 0]) * self._Td[:, 0], self._scal[7])
        f = self._f
        v_load, v_cable, Fz, finite = self._diag.tolist()  # Fz: vertical part of sum T_id q_id
        # relative round-off floor: F = 0 exactly is the singular point itself
        if not (finite and Fz > self._eps_fz):
            raise SingularReferenceError(
                f"t = {t:.3f} s: commanded total tension has no downward part "
                f"({Fz:.3g} N; Assumption 1): the cables cannot hold the load")
        thrust_direction(f, self._rstar, self._rsdot, self._Tstar)
        if not self.analytic_r and not self.ideal:
            self._rsdot[:] = tangent(self._filters[2].update(self._rstar.copy(), t),
                                     self._rstar)
        if self.backstepping:
            backstepping_rates(st.q, self._ew, st.R, self._Tstar, self.m_l, self.mQ, self.l,
                               self.gains.inner_weight, self._w_extra)
        W = rate_law(st.R, self._rstar, self._rsdot, self._Tstar, self.gains.k_Q,
                     self.gains.k_yaw, self.psi0, self.psi_rate, t, self._w_extra,
                     self._rates, self._thrust)
        v_inner = 0.0 if self.ideal else self.gains.inner_weight * W
        rates, thrust_n, f0, Td0, qd0, rstar, jets, rsdot, x_Qd = law_outputs(
            self._rates, self._Tstar if self.ideal else self._thrust, f, self._Td, self._qd,
            self._rstar, self._rsdot, X[0], self.l)
        return fast_frozen(
            ControlOutput,
            body_rates=rates,
            thrust_n=thrust_n,
            thrust_vectors=f0,
            lyapunov=fast_frozen(LyapunovValues, load=v_load, cable=v_cable, inner=v_inner,
                                 total=v_load + v_cable + v_inner),
            reference=fast_frozen(Reference, x_ld=X[0].copy(), v_ld=X[1].copy(), x_Qd=x_Qd),
            desired_tensions=Td0,
            desired_cable_directions=qd0,
            r_star=rstar,
            t_eval=t,
            cable_jets=jets,
            r_star_rate=rsdot,
        )
