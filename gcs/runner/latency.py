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
from collections import deque
from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from gcs.control import ControllerState
from gcs.control.filters import PositionConsistentVelocity
from gcs.control.predict import predict
from gcs.control.predict_kernel import rotate_all
from gcs.link.snapshot import SLOW_UPLINK_S, Measurements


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


@dataclass(frozen=True)
class LinkDelay:
    """What the link measured this cycle: ``lead_s``, how old the (aligned) measured
    state is; ``uplink_s`` (n,), how long a command takes to reach each vehicle."""

    lead_s: float
    uplink_s: np.ndarray


# a command history this long covers any delay the link keeps flying under (its
# telemetry timeout is 0.5 s); older commands can no longer be acting
HISTORY_S = 1.0
# The delay prediction runs once an uplink this slow is measured (a radio, WiFi, a
# proxy), not on loopback: against real PX4 SIH on loopback (uplink 0.06 ms, samples
# 2-35 ms old from the 30-50 Hz streams) predicting through the samples' age alone
# made the take-off oscillate past 45 deg of tilt within 1.5-5 s in 3 of 3 flights
# (capped at 10 ms too), where the fixed horizon flew it (mean 0.33 m): PX4's rate
# loop answers 85 ms late against the 68 ms the profile models, and a longer
# horizon through a wrong inner-loop model costs phase. docs/controller.md.
MIN_PREDICTED_UPLINK_S = SLOW_UPLINK_S
# samples of one vehicle this far apart from the freshest are stale, not just late
# (PX4 streams its attitude at 50 Hz and position at 30 Hz: 33 ms apart at most)
ALIGN_MAX_S = 0.05


class LatencyCompensator:
    """``predict(state, delay) -> state when the next command acts``; ``commanded(t, ...)``
    after each cycle.

    Without a measured delay (``sim``) the state is predicted ``horizon_s`` ahead under
    the last command. With one (``fly``: TIMESYNC and the samples' stamps,
    ``gcs.link.timesync``), a Smith predictor: from the moment the state was measured
    (``lead_s`` ago) to the moment the command now computed acts (``uplink_s`` ahead,
    plus ``horizon_s``), each vehicle is driven by the commands that were actually in
    effect on it over that interval, the ones sent up to ``uplink_s`` before, taken from
    the history of commands sent; body rates and rotor thrust relax toward each with
    their first-order time constants.
    """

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
        # (time sent, body rates, thrust): the commands of the last HISTORY_S
        self._history: deque[tuple[float, np.ndarray, np.ndarray]] = deque()
        self._rotor_t: float | None = None  # the rotor thrust estimate is at this time
        self._rotor: np.ndarray | None = None
        self._external: np.ndarray | None = None
        self._load_drag: np.ndarray | None = None

    def set_load_drag(self, drag: np.ndarray | None) -> None:
        """The controller's observed forces (n + 1, 4) [d0_N, d0_E, d0_D, c], d = d0 - c v,
        on the load and each vehicle (``gcs.control.disturbance``); None: none."""
        self._load_drag = drag

    def set_known_forces(self, forces: np.ndarray | None) -> None:
        """Forces (n, 3) N on the vehicles besides their thrust while they fly free of the
        load model (a ground-to-ground phase: each cable's planned pull; the drag
        observer's force on a free-flying vehicle); None: none."""
        self._external = forces

    def set_load_mass(self, mass: float | None) -> None:
        """The controller's current belief of the load mass (it may estimate it); None
        for a mission with a load: the vehicles fly free of it now (its cables slack,
        before a pick-up or after a release), and are predicted so."""
        if self._l is None or mass == self.model.load_mass:
            return
        self.model = replace(self.model, load_mass=None if mass is None else float(mass))

    def predict(self, state: ControllerState, delay: LinkDelay | None = None
                ) -> ControllerState:
        m = self.model
        if m.horizon_s <= 0.0 or self._thrust is None:
            return state
        if m.ideal_thrust:
            return predict(state, m.horizon_s, load_mass=m.load_mass, quad_masses=self._mQ,
                           cable_lengths=self._l, gravity=m.gravity,
                           thrust_vectors=self._thrust, substeps=1,
                           load_drag=self._load_drag)
        if delay is not None:
            return self._predict_delayed(state, delay)
        # compiled: as array expressions each of the three operations per line costs ~1 us
        rates = _relax(self._rates, state.omega, self._w_rates)
        thrust = _relax(self._thrust, self._thrust_est, self._w_thrust)
        return self._predict(state, m.horizon_s, thrust, rates)

    def _predict(self, state: ControllerState, dt: float, thrust: np.ndarray,
                 rates: np.ndarray) -> ControllerState:
        m = self.model
        return predict(state, dt, load_mass=m.load_mass, quad_masses=self._mQ,
                       cable_lengths=self._l, gravity=m.gravity, thrust_n=thrust,
                       body_rates=rates, substeps=1,
                       external_forces=self._external if m.load_mass is None else None,
                       load_drag=self._load_drag)

    def _segments(self, t_a: float, t_b: float, up: np.ndarray
                  ) -> list[tuple[float, np.ndarray, np.ndarray]]:
        """[t_a, t_b] cut where any vehicle's acting command changes: (length, rates
        (n, 3), thrust (n,)) of the command acting on each vehicle in each piece."""
        hist = self._history
        sent = np.array([h[0] for h in hist])
        acts = sent[:, None] + up[None, :]  # (K, n): when command k starts acting on i
        cuts = np.unique(acts[(acts > t_a) & (acts < t_b)])
        edges = [t_a, *cuts.tolist(), t_b]
        cols = np.arange(up.shape[0])
        out = []
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            if b - a <= 1e-9:
                continue
            mid = 0.5 * (a + b)
            k = np.maximum((acts <= mid).sum(axis=0) - 1, 0)  # (n,) acting command index
            rates = np.stack([hist[j][1][i] for i, j in zip(cols, k, strict=True)])
            thrust = np.array([hist[j][2][i] for i, j in zip(cols, k, strict=True)])
            out.append((b - a, rates, thrust))
        return out

    def _rotor_thrust_at(self, t: float, up: np.ndarray) -> np.ndarray:
        """The rotors' thrust at t: the first-order response to the acting commands,
        advanced from the last estimate (never backwards: a later call for an earlier
        t gets the estimate it has)."""
        tau = self.model.thrust_time_constant_s
        if self._rotor is None:
            self._rotor_t, self._rotor = self._history[0][0], self._history[0][2].copy()
        if t > self._rotor_t:
            for h, _, cmd in self._segments(self._rotor_t, t, up):
                decay = 0.0 if tau <= 0 else math.exp(-h / tau)
                self._rotor = cmd + (self._rotor - cmd) * decay
            self._rotor_t = t
        return self._rotor

    def _predict_delayed(self, state: ControllerState, delay: LinkDelay) -> ControllerState:
        m = self.model
        up = np.asarray(delay.uplink_s, dtype=float)
        now = state.t
        t0, t_end = now - delay.lead_s, now + float(up.mean()) + m.horizon_s
        tau_r, tau_T = m.rate_time_constant_s, m.thrust_time_constant_s
        omega = np.asarray(state.omega, dtype=float)
        rotor = self._rotor_thrust_at(t0, up)
        st = ControllerState.trusted(t0, state.R, state.omega, state.x_l, state.v_l, state.q,
                                     state.dq, state.x_Q, state.v_Q)
        for h, rates_cmd, thrust_cmd in self._segments(t0, t_end, up):
            w_r, w_T = _mean_relaxation(tau_r, h), _mean_relaxation(tau_T, h)
            rates = rates_cmd + (omega - rates_cmd) * w_r
            thrust = thrust_cmd + (rotor - thrust_cmd) * w_T
            st = self._predict(st, h, thrust, rates)
            omega = rates_cmd + (omega - rates_cmd) * (math.exp(-h / tau_r) if tau_r > 0 else 0)
            rotor = thrust_cmd + (rotor - thrust_cmd) * (math.exp(-h / tau_T) if tau_T > 0 else 0)
        return ControllerState.trusted(st.t, st.R, state.omega, st.x_l, st.v_l, st.q, st.dq,
                                       st.x_Q, st.v_Q)

    def commanded(self, body_rates: np.ndarray, thrust_n: np.ndarray,
                  thrust_vectors: np.ndarray, t: float | None = None) -> None:
        """Record the command just sent at ``t`` (it acts from now on, or an uplink
        delay later)."""
        if self.model.ideal_thrust:
            self._thrust = np.array(thrust_vectors, dtype=float)
            return
        cmd = np.array(thrust_n, dtype=float)
        est = cmd if self._thrust_est is None else self._thrust_est
        # the rotor thrust at the next cycle: relaxed toward this command for one period
        self._thrust_est = _relax(est, cmd, self._alpha)
        self._rates = np.array(body_rates, dtype=float)
        self._thrust = cmd
        if t is not None:
            hist = self._history
            hist.append((float(t), self._rates, cmd))
            while len(hist) > 2 and hist[1][0] < t - HISTORY_S:
                hist.popleft()


def align_to_reference(m: Measurements, R: np.ndarray,
                       velocity: PositionConsistentVelocity | None = None
                       ) -> tuple[ControllerState, LinkDelay | None]:
    """The measured state at one instant, so that the cables' directions come from
    positions of one moment; each sample is moved by its own velocity and body rates
    over at most ``ALIGN_MAX_S`` (an older sample is a stale one, held as it is until
    the link monitor calls it lost).

    Over a slow link (an uplink of ``MIN_PREDICTED_UPLINK_S`` or more) the instant is
    the freshest vehicle sample's (``ref_age`` ago), the load there from the tracker's
    recent samples, and the returned delay has the prediction start from it. Otherwise
    every sample is brought to now (the load is fresh from the tracker; the vehicles'
    streams are a few ms old) and no delay is returned: the fixed horizon follows.
    Without a link's timing (``sim``), the state as measured.

    ``velocity`` (``velocity_from_position_s``): the vehicles' velocity made consistent
    with their positions as aligned here, at the instant they are aligned to (a 10 ms
    jitter read at the wrong time is 0.1 m/s of velocity).
    """
    tm = m.timing
    if tm is None:
        v_Q = m.v_Q if velocity is None else velocity.update(m.t, m.x_Q, m.v_Q)
        return ControllerState.measured(m.t, R, m.omega, m.x_Q, v_Q, m.x_l, m.v_l), None
    slow = bool(np.max(tm.uplink) >= MIN_PREDICTED_UPLINK_S)
    ref = tm.ref_age if slow else 0.0
    lead = min(ref, HISTORY_S / 2)
    dt_pos = np.clip(np.where(np.isfinite(tm.position_age), tm.position_age - ref, 0.0),
                     -ALIGN_MAX_S, ALIGN_MAX_S)
    dt_att = np.clip(np.where(np.isfinite(tm.attitude_age), tm.attitude_age - ref, 0.0),
                     -ALIGN_MAX_S, ALIGN_MAX_S)
    x_Q = m.x_Q + m.v_Q * dt_pos[:, None]
    v_Q = m.v_Q if velocity is None else velocity.update(m.t - lead, x_Q, m.v_Q)
    R = rotate_all(R, m.omega * dt_att[:, None], 1.0)
    x_l, v_l = m.x_l, m.v_l
    if x_l is not None:
        if slow and tm.x_l_ref is not None:
            x_l, v_l = tm.x_l_ref, tm.v_l_ref
        elif not slow and math.isfinite(tm.load_age):
            x_l = x_l + v_l * min(max(tm.load_age, 0.0), ALIGN_MAX_S)
    state = ControllerState.measured(m.t, R, m.omega, x_Q, v_Q, x_l, v_l)
    if not slow:
        return state, None
    return state, LinkDelay(lead, np.clip(tm.uplink, 0.0, HISTORY_S / 2))
