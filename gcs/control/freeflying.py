"""Free-flying controllers: the geometric position controller of one quadrotor
(background section), and the section-4 baseline where each vehicle tracks its own
flat-output position x_Qi,d, compensating only the share m_l g / n of the load weight.

Per vehicle: x~ = x_Qd - x_Q, v~ = v_Qd - v_Q,
f* = T* r* = m_Q (g e3 - x_Qd'' - k_x x~ - k_v v~) + w e3  (w = m_l g / n or 0),
and along the nominal closed loop (x~'' = -k_x x~ - k_v v~):
f*' = m_Q (-x_Qd''' - k_x v~ + k_v (k_x x~ + k_v v~)). Inner loop as the cooperative one.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gcs.flatness.forward import FlatModel, flat_jets, total_tension_singularity

from .disturbance import DragObserver
from .filters import DirtyDerivative, tangent
from .inner_loop import rate_law, thrust_direction
from .output import ControlOutput, LyapunovValues, Reference, fast_frozen
from .params import ControllerConfig, FreeFlyingGains
from .state import ControllerState


@njit(cache=True)
def position_law(xQd: np.ndarray, x_Q: np.ndarray, v_Q: np.ndarray, mQ: np.ndarray, g: float,
                 k_x: float, k_v: float, share: float, f: np.ndarray) -> float:
    """f (n, 2, 3): f* and f*' of the module docstring for the references xQd (n, 4, 3)
    x_Qd^(0..3); returns sum_i 1/2 (k_x |x~_i|^2 + |v~_i|^2). Scalar code in the order
    of the array expressions it replaces (same results, one call per cycle)."""
    ge3 = np.array([0.0 * g, 0.0 * g, g])
    sx = 0.0
    sv = 0.0
    for i in range(mQ.shape[0]):
        for m in range(3):
            ex = xQd[i, 0, m] - x_Q[i, m]
            ev = xQd[i, 1, m] - v_Q[i, m]
            sx += ex * ex
            sv += ev * ev
            f[i, 0, m] = mQ[i] * (ge3[m] - xQd[i, 2, m] - k_x * ex - k_v * ev)
            f[i, 1, m] = mQ[i] * (-xQd[i, 3, m] - k_x * ev + k_v * (k_x * ex + k_v * ev))
        f[i, 0, 2] += share
    return 0.5 * (k_x * sx + sv)


class FreeFlyingLaw:
    """kinds 'free-flying' (with a load, section 4) and 'free-flying-quad' (no load)."""

    def __init__(self, config: ControllerConfig, trajectory: object) -> None:
        gains = config.gains
        assert isinstance(gains, FreeFlyingGains)
        self.config = config
        self.gains = gains
        self.traj = trajectory
        n = config.n
        self.mQ = np.array([v.mass for v in config.vehicles], dtype=float)
        sch = config.schedule
        self.psi0 = np.asarray(sch.yaw, dtype=float)
        self.psi_rate = np.asarray(sch.yaw_rates(), dtype=float)
        self.with_load = config.load is not None
        if self.with_load:
            self.flat = FlatModel(config.load.mass, tuple(self.mQ),
                                  tuple(v.cable_length for v in config.vehicles), sch.beta,
                                  sch.cable_azimuths(), config.gravity, sch.min_tension_share)
            self.weight_share = config.load.mass * config.gravity / n
            self._ge3 = np.array([0.0, 0.0, config.gravity])
            self._angles = self.flat.angle_arrays()
            self._l = np.array([v.cable_length for v in config.vehicles], dtype=float)
            self._F = np.zeros((4, 3))
            self._qref = np.zeros((n, 4, 3))
            self._Tref = np.zeros((n, 4))
            self._xQd = np.zeros((n, 4, 3))
            self._fref = np.zeros((n, 2, 3))
        else:
            self.weight_share = 0.0
        # without a load each vehicle flies the reference plus its formation offset
        self._offsets = np.array([v.formation_offset for v in config.vehicles], dtype=float)
        self.analytic = config.r_star_derivative == "analytic"
        self._filter = DirtyDerivative(config.filter_time_constant_s)
        self._f = np.zeros((n, 2, 3))
        self._rstar = np.zeros((n, 3))
        self._rsdot = np.zeros((n, 3))
        self._Tstar = np.zeros(n)
        self._rates = np.zeros((n, 3))
        self._thrust = np.zeros(n)
        self._w0 = np.zeros((n, 3))
        self._observer = (DragObserver(self.mQ, config.gravity, gains.disturbance_observer_hz,
                                       horizontal=True)
                          if gains.disturbance_observer_hz > 0.0 else None)
        self._d = np.zeros((n, 3))  # the observed force d^_i = d0_i - c_i v_i now

    def reset(self) -> None:
        self._filter.reset()
        if self._observer is not None:
            self._observer.reset()
            self._d[:] = 0.0

    @property
    def observed_forces(self) -> np.ndarray | None:
        """(n, 3) N: the drag observer's force on each vehicle at the last evaluation
        (None when it is off), for the latency prediction."""
        return None if self._observer is None else self._d

    def compute(self, st: ControllerState) -> ControlOutput:
        t = st.t
        X = self.traj.jet(t)
        n = self.config.n
        if self.with_load:
            g0 = self.config.gravity
            why = total_tension_singularity(self.config.load.mass * (self._ge3 - X[2]))
            if why is not None:
                raise ValueError(f"t = {t:.3f} s: reference outside the flat map: {why}")
            cb, sb, ca, sa, c = self._angles
            flat_jets(X, self.config.load.mass, g0, self.mQ, self._l, cb, sb, ca, sa, c,
                      self._F, self._qref, self._Tref, self._xQd, self._fref)
            xQd = self._xQd
            Td = self._Tref[:, 0].copy()
            qd = self._qref[:, 0].copy()
            qjets = self._qref[:, :3].copy()
        else:
            xQd = np.broadcast_to(X[:4], (n, 4, 3)).copy()
            xQd[:, 0] += self._offsets
            Td = np.zeros(n)
            qd = np.zeros((n, 3))
            qjets = np.zeros((n, 3, 3))
        return self.track(st, X, xQd, Td, qd, qjets)

    def track(self, st: ControllerState, X: np.ndarray, xQd: np.ndarray, Td: np.ndarray,
              qd: np.ndarray, qjets: np.ndarray, extra: np.ndarray | None = None
              ) -> ControlOutput:
        """Each vehicle on its own position reference ``xQd`` ((n, 4, 3): x_Qd^(0..3));
        ``extra`` ((n, 2, 3), or None) is a known force the thrust must add, with its
        derivative (a cable's pull the vehicle holds against). ``X`` (the load's or the
        formation's jet), ``Td``, ``qd``, ``qjets`` are only reported."""
        t = st.t
        g = self.gains
        v_pos = position_law(xQd, st.x_Q, st.v_Q, self.mQ, self.config.gravity, g.k_x, g.k_v,
                             self.weight_share, self._f)
        if extra is not None:
            self._f += extra
        if self._observer is not None:  # f* = m (g e3 - a_d) + d^ (gcs.control.disturbance)
            theta = self._observer.update(t, st.v_Q, -self._thrust[:, None] * st.R[:, :, 2])
            c = theta[:, 3:4]
            self._d[:] = theta[:, :3]
            self._d[:, :2] -= c * st.v_Q[:, :2]  # d^ = d0 - c v
            self._f[:, 0] += self._d
            self._f[:, 1, :2] -= c * xQd[:, 2, :2]  # d^' = -c a, a the reference's
        thrust_direction(self._f, self._rstar, self._rsdot, self._Tstar)
        if not self.analytic:
            self._rsdot[:] = tangent(self._filter.update(self._rstar.copy(), t), self._rstar)
        W = rate_law(st.R, self._rstar, self._rsdot, self._Tstar, g.k_Q, g.k_yaw,
                     self.psi0, self.psi_rate, t, self._w0, self._rates, self._thrust)
        ref = fast_frozen(Reference, x_ld=X[0].copy(), v_ld=X[1].copy(), x_Qd=xQd[:, 0].copy())
        return fast_frozen(
            ControlOutput,
            body_rates=self._rates.copy(),
            thrust_n=self._thrust.copy(),
            thrust_vectors=self._f[:, 0].copy(),
            lyapunov=fast_frozen(LyapunovValues, load=v_pos, cable=0.0, inner=W,
                                 total=v_pos + W),
            reference=ref,
            desired_tensions=Td,
            desired_cable_directions=qd,
            r_star=self._rstar.copy(),
            t_eval=t,
            cable_jets=qjets,
            r_star_rate=self._rsdot.copy(),
        )
