"""One control cycle, independent of the transport (``sim`` and ``fly`` share it).

measurements -> ``ControllerState`` -> controller -> setpoints (body rates, thrust
in newtons and normalized through each vehicle's thrust model, thrust vectors) ->
log row -> safety monitor. The transport (in-process plant or MAVLink) only
gathers the ``gcs.link.Measurements`` and applies the ``Setpoints``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from gcs.control import ControllerState, ControlOutput
from gcs.control.filters import PositionConsistentVelocity
from gcs.control.inner_loop import attitude_setpoints
from gcs.control.output import fast_frozen
from gcs.control.state_kernel import rotations_into
from gcs.flatness import FlatModel, forward
from gcs.flatness.frame import cable_targets_k
from gcs.link.snapshot import Measurements
from gcs.link.thrust_model import ThrustModel
from gcs.trajectory import Trajectory

from .latency import LatencyCompensator, align_to_reference
from .monitor import SafetyMonitor
from .recorder import CycleRecord, Recorder


@dataclass(frozen=True)
class Setpoints:
    """Per-vehicle commands: body rates FRD (rad/s), thrust (N and normalized 0..1),
    the thrust vectors T_Qi r_Qi (N, NED) for the ideal-thrust plant, and in attitude
    mode the attitudes R*_i (n, 4) (w, x, y, z) sent instead of the rates."""

    body_rates: np.ndarray
    thrust_n: np.ndarray
    thrust_normalized: np.ndarray
    thrust_vectors: np.ndarray
    attitude: np.ndarray | None = None


@dataclass(frozen=True)
class CycleResult:
    setpoints: Setpoints
    output: ControlOutput
    record: CycleRecord
    abort: str | None  # why the run must stop now (None: carry on)


def rotations(quat: np.ndarray) -> np.ndarray:
    """(n, 4) unit quaternions (w, x, y, z), body FRD -> NED, to (n, 3, 3) matrices.

    Compiled scalar code (``gcs.control.state_kernel``); the same result as
    ``gcs.control.quat_to_rotation`` up to round-off (it normalizes by 2 / |quat|^2).
    """
    quat = np.asarray(quat, dtype=float)
    R = np.empty((quat.shape[0], 3, 3))
    rotations_into(quat, R)
    return R


@njit(cache=True)
def _tilt_into(R: np.ndarray, out: np.ndarray) -> None:
    for i in range(R.shape[0]):
        c = R[i, 2, 2]
        # NaN stays NaN (np.clip would keep it; min/max would not)
        out[i] = math.nan if math.isnan(c) else math.degrees(math.acos(min(max(c, -1.0), 1.0)))


def tilt_deg(R: np.ndarray) -> np.ndarray:
    """Angle between each body z axis and the vertical (deg), from (n, 3, 3) rotations.

    Compiled (one call instead of four array operations); libm's acos, as numpy's
    arccos uses unless it has a vector version (then they may differ in the last bit).
    """
    R = np.asarray(R, dtype=float)
    out = np.empty(R.shape[0])
    _tilt_into(R, out)
    return out


# the default tolerance of ``gcs.flatness.forward.total_tension_singularity``
SINGULAR_TOL = 1e-9


@njit(cache=True)
def _nominal_positions(X: np.ndarray, m_l: float, g: float, l: np.ndarray, cb: np.ndarray,
                       sb: np.ndarray, ca: np.ndarray, sa: np.ndarray, c: np.ndarray,
                       out: np.ndarray) -> None:
    """Order 0 of ``forward.flat_jets``: F = m_l (g e3 - x_ld''), q_id (eqs. 4, 5, 22),
    x_Qi = x_ld - l_i q_id (eq. 1); the same operations, without the higher orders."""
    n = cb.shape[0]
    F = np.zeros((1, 3))
    for m in range(3):
        F[0, m] = -m_l * X[2, m]
    F[0, 2] += m_l * g
    qd = np.zeros((n, 1, 3))
    cable_targets_k(F, np.zeros(1), np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(1),
                    np.zeros((1, 3)), np.zeros((1, 3)), 0, cb, sb, ca, sa, c, qd,
                    np.zeros((n, 1)), np.zeros((n, 1, 3)))
    for i in range(n):
        for m in range(3):
            out[i, m] = X[0, m] - l[i] * qd[i, 0, m]


class NominalReference:
    """The vehicles' nominal positions x_Qi (eq. 1 on the forward flat map) for a load
    jet: ``forward(jet, model).x_Q[:, 0]`` with the model's constants prepared once and
    only order 0 computed (this runs every cycle, for the log)."""

    def __init__(self, model: FlatModel) -> None:
        self.model = model
        self._m_l, self._g = float(model.load_mass), float(model.gravity)
        self._consts = (np.asarray(model.cable_lengths, dtype=float), *model.angle_arrays())

    def _singular(self, a: list[float]) -> bool:
        """``total_tension_singularity`` of F = m_l (g e3 - x_ld'') on plain floats."""
        m, g = self._m_l, self._g
        F = (m * (0.0 - a[0]), m * (0.0 - a[1]), m * (g - a[2]))
        norm = math.sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2])
        return norm <= SINGULAR_TOL or abs(F[2]) <= SINGULAR_TOL * max(norm, 1.0)

    def quad_positions(self, jet: np.ndarray) -> np.ndarray:
        X = np.asarray(jet, dtype=float)
        # anything unusual (bad shape, non-finite, singular) goes through ``forward``
        if X.shape != (6, 3) or not math.isfinite(float(np.add.reduce(X, axis=None))) \
                or self._singular(X[2].tolist()):
            return forward(X, self.model).x_Q[:, 0]
        out = np.empty((self.model.n, 3))
        _nominal_positions(X, self._m_l, self._g, *self._consts, out)
        return out


class ControlCycle:
    """The per-cycle logic; ``step(measurement) -> CycleResult``."""

    def __init__(self, controller: object, trajectory: Trajectory,
                 thrust_models: Sequence[ThrustModel], recorder: Recorder | None = None,
                 monitor: SafetyMonitor | None = None,
                 compensator: LatencyCompensator | None = None,
                 flat_model: FlatModel | None = None, attitude_mode: bool = False) -> None:
        """``flat_model``: the controller's flat model, for logging each vehicle's
        nominal reference at the measurement time (None: the controller's own reference;
        without a load each vehicle's reference is the trajectory itself)."""
        self.controller = controller
        self.compensator = compensator
        self.flat_model = flat_model
        self._nominal = NominalReference(flat_model) if flat_model is not None else None
        config = getattr(controller, "config", None)
        self.attitude_mode = attitude_mode
        if attitude_mode:  # the heading references psi_i = yaw_i + yaw_rate_i t
            self._yaw0 = np.asarray(config.schedule.yaw, dtype=float)
            self._yaw_rate = np.asarray(config.schedule.yaw_rates(), dtype=float)
        self._offsets = (np.array([v.formation_offset for v in config.vehicles], dtype=float)
                         if config is not None else 0.0)
        tau_v = getattr(config, "velocity_from_position_s", 0.0)
        self._velocity = PositionConsistentVelocity(tau_v) if tau_v > 0.0 else None
        self.trajectory = trajectory
        self.thrust_models = list(thrust_models)
        self.recorder = recorder
        self.monitor = monitor

    def controller_state(self, m: Measurements, R: np.ndarray | None = None) -> ControllerState:
        """The state as measured, no alignment (no link), the vehicles' velocity made
        consistent with their positions (``velocity_from_position_s``)."""
        R = rotations(m.quat) if R is None else R
        v_Q = m.v_Q if self._velocity is None else self._velocity.update(m.t, m.x_Q, m.v_Q)
        return ControllerState.measured(m.t, R, m.omega, m.x_Q, v_Q, m.x_l, m.v_l)

    def step(self, m: Measurements) -> CycleResult:
        R = rotations(m.quat)
        if self.compensator is not None:
            prepare = getattr(self.controller, "prepare", None)  # a ground-to-ground plan's
            known = None
            if prepare is not None:
                prepare(m.t)
                known = self.controller.known_forces
            observed = getattr(self.controller, "vehicle_forces", None)
            if observed is not None:  # the drag observer's, on free-flying vehicles
                known = observed if known is None else known + observed
            self.compensator.set_known_forces(known)
            self.compensator.set_load_mass(getattr(self.controller, "load_mass", None))
            self.compensator.set_load_drag(getattr(self.controller, "load_drag", None))
            state, delay = align_to_reference(m, R, self._velocity)
            state = self.compensator.predict(state, delay)
        else:
            state = self.controller_state(m, R)
        out: ControlOutput = self.controller.compute(state)
        thrust_n = np.asarray(out.thrust_n, dtype=float)
        normalized = np.array([tm.normalized(T) for tm, T in zip(self.thrust_models,
                                                                 thrust_n.tolist(), strict=True)])
        attitude = (attitude_setpoints(np.asarray(out.r_star, dtype=float),
                                       self._yaw0 + self._yaw_rate * out.t_eval)
                    if self.attitude_mode else None)
        sp = fast_frozen(Setpoints, body_rates=np.asarray(out.body_rates, dtype=float),
                         thrust_n=thrust_n, thrust_normalized=normalized,
                         thrust_vectors=np.asarray(out.thrust_vectors, dtype=float),
                         attitude=attitude)
        if self.compensator is not None:
            self.compensator.commanded(sp.body_rates, sp.thrust_n, sp.thrust_vectors, m.t)
        jet = self.trajectory.jet(m.t)
        x_ld = jet[0]
        # the vehicles' nominal references at t (the controller's own are at its
        # evaluation time, which the latency compensation puts ahead of t)
        if self._nominal is not None:
            x_quad_ref = self._nominal.quad_positions(jet)
        elif m.x_l is None:  # the trajectory plus each vehicle's formation offset
            x_quad_ref = x_ld + self._offsets
        else:  # no flat model given: the controller's (at its evaluation time)
            x_quad_ref = np.asarray(out.reference.x_Qd, dtype=float)
        if m.x_l is None:  # no load: vehicle 0 and its own reference stand for it
            tracked, x_ld = m.x_Q[0], x_quad_ref[0]
        else:
            tracked = m.x_l
        tensions = m.tensions if m.tensions is not None else np.full(m.n, np.nan)
        lyap = out.lyapunov
        record = fast_frozen(
            CycleRecord, t=m.t, x_l=np.asarray(tracked, dtype=float), x_ld=x_ld, tensions=tensions,
            thrust_n=thrust_n, thrust_normalized=normalized, body_rates=sp.body_rates,
            x_quad=m.x_Q, x_quad_ref=x_quad_ref,
            tilt_deg=tilt_deg(R),
            lyapunov=(lyap.load, lyap.cable, lyap.inner, lyap.total),
            sample_age=None if m.timing is None else m.timing.position_age,
            uplink=None if m.timing is None else m.timing.uplink,
            quat=m.quat,
        )
        if self.recorder is not None:
            self.recorder.write(record)
        abort = None
        if self.monitor is not None:
            abort = self.monitor.check(m, record)
        return fast_frozen(CycleResult, setpoints=sp, output=out, record=record, abort=abort)
