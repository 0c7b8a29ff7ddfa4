"""The coupled-dynamics simulator: fixed-step RK4 on the reduced model (3), with the
hybrid slack/taut cable and ground-contact events between steps (``hybrid``)."""

from __future__ import annotations

import numpy as np

from .kernel import advance, evaluate, state_width
from .params import Q_FMAX, Q_FMIN, PhysicsParams
from .state import FreeState, SystemState


def _check_modes(params: PhysicsParams, state: SystemState | FreeState) -> None:
    """The hybrid modes must fit the plant: a slack cable no longer than its length, a
    load on the ground only where there is one (ValueError naming the field)."""
    if not isinstance(state, SystemState):
        return
    if state.load_contact != "airborne" and not params.ground:
        raise ValueError("state.load_contact: a load on the ground needs ground=True")
    for i in np.flatnonzero(~np.asarray(state.taut, dtype=bool)):
        dist = float(np.linalg.norm(state.x_l - state.slack_x[i]))
        if dist > params.cable_lengths[i] + 1e-9:
            raise ValueError(f"state.slack_x[{i}]: {dist:.3f} m from the load, farther than "
                             f"its {params.cable_lengths[i]:g} m cable")


class NonFiniteStateError(FloatingPointError):
    """The integration produced a NaN or infinity (the state is not advanced)."""


class CoupledSimulator:
    """n quadrotors and one point-mass load on cables, stepped at ``params.dt``.

    Each cable is taut or slack and the load in the air or on the ground; the modes
    change between steps (``mode_changes`` counts them).

    Inputs are per-motor thrust commands (N, PX4 quad-X order), held over each
    step and passed through each rotor's first-order lag and thrust limits. Time
    is an integer step count times dt, so runs are bit-for-bit deterministic.
    """

    def __init__(self, params: PhysicsParams, state: SystemState | FreeState) -> None:
        self.params = params
        self._state_type = SystemState if params.has_load else FreeState
        if not isinstance(state, self._state_type):
            raise ValueError(f"state: expected {self._state_type.__name__} for this plant")
        state.validate(params.n)
        _check_modes(params, state)
        self._scal, self._qp = params.packed()
        self._s = state.to_vector()
        self._tensions = np.empty(params.n)
        self._steps = 0
        self.mode_changes = 0
        self.noise = np.random.default_rng(params.seed)  # for sensors that publish this state
        self._refresh_tensions(np.zeros((params.n, 4)))

    @property
    def n(self) -> int:
        return self.params.n

    @property
    def time(self) -> float:
        return self._steps * self.params.dt

    @property
    def state(self) -> SystemState | FreeState:
        return self._state_type.from_vector(self._s, self.n)

    @property
    def state_vector(self) -> np.ndarray:
        """Read-only view of the flat state (layout in ``kernel``)."""
        view = self._s.view()
        view.flags.writeable = False
        return view

    @property
    def tensions(self) -> np.ndarray:
        """Cable tensions (N) at the start of the last step taken."""
        return self._tensions.copy()

    def set_state(self, state: SystemState | FreeState) -> None:
        if not isinstance(state, self._state_type):
            raise ValueError(f"state: expected {self._state_type.__name__} for this plant")
        state.validate(self.n)
        _check_modes(self.params, state)
        self._s = state.to_vector()

    def step(self, motor_commands: np.ndarray, steps: int = 1) -> None:
        """Advance ``steps`` steps of dt with the motor thrust commands held."""
        cmd = np.ascontiguousarray(motor_commands, dtype=float)
        if cmd.shape != (self.n, 4):
            raise ValueError(f"motor_commands: expected shape ({self.n}, 4), got {cmd.shape}")
        if not np.all(np.isfinite(cmd)):
            raise ValueError("motor_commands: must be finite")
        before = self._s.copy()
        changes = advance(self._s, cmd, self._scal, self._qp, self.params.dt, steps,
                          self.params.has_load, self._tensions)
        self._finish_advance(before, changes, steps)

    def degrade_rotor(self, i: int, rotor: int, thrust_scale: float) -> None:
        """Fault: rotor ``rotor`` (0-based, PX4 quad-X order) of quad ``i`` keeps only
        ``thrust_scale`` (0..1) of its thrust range from now on (0: a dead motor)."""
        if not 0 <= i < self.n or not 0 <= rotor < 4:
            raise ValueError(f"rotor: no rotor {rotor} on vehicle {i}")
        if not 0.0 <= thrust_scale <= 1.0:
            raise ValueError(f"thrust_scale: must be in [0, 1], got {thrust_scale!r}")
        hi = Q_FMAX.start + rotor
        lo = Q_FMIN.start + rotor
        self._qp[i, hi] *= thrust_scale
        self._qp[i, lo] = min(self._qp[i, lo], self._qp[i, hi])

    def _finish_advance(self, before: np.ndarray, changes: int, steps: int) -> None:
        """Book-keeping after the compiled kernel ran ``steps`` steps."""
        if not np.all(np.isfinite(self._s)):
            self._s[:] = before
            raise NonFiniteStateError(f"state became non-finite within {steps} steps after "
                                      f"t = {self.time:.3f} s")
        self._steps += steps
        self.mode_changes += changes

    def _refresh_tensions(self, motor_commands: np.ndarray) -> None:
        out = np.empty(state_width(self.n))
        evaluate(self._s, motor_commands, self._scal, self._qp, self.params.has_load, out,
                 self._tensions, np.empty((self.n + 1, 3)))

    def energy(self) -> float:
        """Kinetic + potential energy of all bodies (J), potential from NED altitude."""
        st = self.state
        g = self.params.gravity
        L = self.params.cable_lengths
        x_q = st.quad_positions(L)
        v_q = st.quad_velocities(L)
        kin, pot = 0.0, 0.0
        if self.params.has_load:
            kin += 0.5 * self.params.load_mass * st.v_l @ st.v_l
            pot -= self.params.load_mass * g * st.x_l[2]
        for i, quad in enumerate(self.params.quads):
            kin += 0.5 * quad.mass * v_q[i] @ v_q[i]
            kin += 0.5 * st.omega[i] @ quad.inertia @ st.omega[i]
            pot -= quad.mass * g * x_q[i, 2]
        return float(kin + pot)
