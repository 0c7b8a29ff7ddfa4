"""State of the coupled plant and the static equilibria it can start from."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernel import LOAD_WIDTH, OFF_DQ, OFF_F, OFF_OMEGA, OFF_Q, OFF_QUAT, QUAD_WIDTH, state_width
from .params import PhysicsParams
from .rotations import quat_from_matrix, rotation_with_z_axis


@dataclass
class SystemState:
    """Full plant state in NED; quaternions are (w, x, y, z) body FRD -> NED.

    ``q[i]`` is the unit cable direction from quad i to the load, ``dq[i]`` its
    rate (tangent to S^2), ``omega[i]`` the body rates, ``motor_thrust[i]`` the
    four rotor thrusts (N) in PX4 quad-X order.
    """

    x_l: np.ndarray
    v_l: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    quat: np.ndarray
    omega: np.ndarray
    motor_thrust: np.ndarray

    @property
    def n(self) -> int:
        return self.q.shape[0]

    def validate(self, n: int | None = None) -> None:
        """Raise ValueError naming the first malformed or non-finite field."""
        n = self.n if n is None else n
        shapes = {"x_l": (3,), "v_l": (3,), "q": (n, 3), "dq": (n, 3), "quat": (n, 4),
                  "omega": (n, 3), "motor_thrust": (n, 4)}
        _check_fields(self, shapes)
        if np.any(np.abs(np.linalg.norm(self.q, axis=1) - 1.0) > 1e-6):
            raise ValueError("state.q: cable directions must be unit vectors")

    def to_vector(self) -> np.ndarray:
        return _pack(self.x_l, self.v_l, self.q, self.dq, self.quat, self.omega,
                     self.motor_thrust)

    @classmethod
    def from_vector(cls, s: np.ndarray, n: int) -> SystemState:
        blocks = s[LOAD_WIDTH:].reshape(n, QUAD_WIDTH)
        return cls(
            x_l=s[0:3].copy(),
            v_l=s[3:6].copy(),
            q=blocks[:, OFF_Q : OFF_Q + 3].copy(),
            dq=blocks[:, OFF_DQ : OFF_DQ + 3].copy(),
            quat=blocks[:, OFF_QUAT : OFF_QUAT + 4].copy(),
            omega=blocks[:, OFF_OMEGA : OFF_OMEGA + 3].copy(),
            motor_thrust=blocks[:, OFF_F : OFF_F + 4].copy(),
        )

    def quad_positions(self, cable_lengths: np.ndarray) -> np.ndarray:
        """x_Qi = x_l - l_i q_i, eq. (1)."""
        return self.x_l[None, :] - cable_lengths[:, None] * self.q

    def quad_velocities(self, cable_lengths: np.ndarray) -> np.ndarray:
        return self.v_l[None, :] - cable_lengths[:, None] * self.dq


@dataclass
class FreeState:
    """State of load-free quadrotors: positions and velocities in NED, attitude,
    body rates and rotor thrusts as in ``SystemState``."""

    x_quads: np.ndarray
    v_quads: np.ndarray
    quat: np.ndarray
    omega: np.ndarray
    motor_thrust: np.ndarray

    @property
    def n(self) -> int:
        return self.x_quads.shape[0]

    def validate(self, n: int | None = None) -> None:
        n = self.n if n is None else n
        shapes = {"x_quads": (n, 3), "v_quads": (n, 3), "quat": (n, 4), "omega": (n, 3),
                  "motor_thrust": (n, 4)}
        _check_fields(self, shapes)

    def to_vector(self) -> np.ndarray:
        return _pack(np.zeros(3), np.zeros(3), self.x_quads, self.v_quads, self.quat,
                     self.omega, self.motor_thrust)

    @classmethod
    def from_vector(cls, s: np.ndarray, n: int) -> FreeState:
        blocks = s[LOAD_WIDTH:].reshape(n, QUAD_WIDTH)
        return cls(
            x_quads=blocks[:, OFF_Q : OFF_Q + 3].copy(),
            v_quads=blocks[:, OFF_DQ : OFF_DQ + 3].copy(),
            quat=blocks[:, OFF_QUAT : OFF_QUAT + 4].copy(),
            omega=blocks[:, OFF_OMEGA : OFF_OMEGA + 3].copy(),
            motor_thrust=blocks[:, OFF_F : OFF_F + 4].copy(),
        )

    def quad_positions(self, cable_lengths: np.ndarray | None = None) -> np.ndarray:
        return self.x_quads.copy()

    def quad_velocities(self, cable_lengths: np.ndarray | None = None) -> np.ndarray:
        return self.v_quads.copy()


def _check_fields(state: SystemState | FreeState, shapes: dict[str, tuple[int, ...]]) -> None:
    for name, shape in shapes.items():
        value = np.asarray(getattr(state, name), dtype=float)
        if value.shape != shape:
            raise ValueError(f"state.{name}: expected shape {shape}, got {value.shape}")
        if not np.all(np.isfinite(value)):
            raise ValueError(f"state.{name}: must be finite")
    if np.any(np.abs(np.linalg.norm(state.quat, axis=1) - 1.0) > 1e-6):
        raise ValueError("state.quat: quaternions must have unit norm")


def _pack(x_l, v_l, a, b, quat, omega, motors) -> np.ndarray:
    n = quat.shape[0]
    s = np.empty(state_width(n))
    s[0:3] = x_l
    s[3:6] = v_l
    blocks = s[LOAD_WIDTH:].reshape(n, QUAD_WIDTH)
    blocks[:, OFF_Q : OFF_Q + 3] = a
    blocks[:, OFF_DQ : OFF_DQ + 3] = b
    blocks[:, OFF_QUAT : OFF_QUAT + 4] = quat
    blocks[:, OFF_OMEGA : OFF_OMEGA + 3] = omega
    blocks[:, OFF_F : OFF_F + 4] = motors
    return s


def ground_state(params: PhysicsParams, x_quads: np.ndarray, yaw: np.ndarray | None = None
                 ) -> FreeState:
    """Load-free vehicles at rest, level, rotors stopped, at ``x_quads`` (z = 0 on the ground)."""
    n = params.n
    x_quads = np.asarray(x_quads, dtype=float).reshape(n, 3)
    yaw = np.zeros(n) if yaw is None else np.asarray(yaw, dtype=float).reshape(n)
    quat = np.column_stack([np.cos(yaw / 2), np.zeros(n), np.zeros(n), np.sin(yaw / 2)])
    state = FreeState(x_quads=x_quads.copy(), v_quads=np.zeros((n, 3)), quat=quat,
                      omega=np.zeros((n, 3)), motor_thrust=np.zeros((n, 4)))
    state.validate(n)
    return state


def _balances(q: np.ndarray, T: np.ndarray, load_weight: float) -> bool:
    """Whether tensions ``T`` along ``q`` hold the load's weight: sum_i T_i q_i = m_l g e3."""
    residual = q.T @ T - np.array([0.0, 0.0, load_weight])
    return bool(np.linalg.norm(residual) <= 1e-9 * max(load_weight, 1.0))


def equilibrium_tensions(q: np.ndarray, load_weight: float) -> np.ndarray:
    """Cable tensions holding the load at rest: ``sum_i T_i q_i = m_l g e3``.

    The minimum-norm solution when it keeps every cable taut; otherwise (four cables
    or more leave the split free) the one that maximises the smallest tension, a
    linear programme. Raises ValueError when no split keeps every cable taut (for
    example one cable that is not vertical).
    """
    target = np.array([0.0, 0.0, load_weight])
    T, *_ = np.linalg.lstsq(q.T, target, rcond=None)
    balanced = _balances(q, T, load_weight)
    if balanced and np.all(T > 0.0):
        return T
    if balanced and len(T) > 3:
        from scipy.optimize import linprog

        n = len(T)
        # variables (T_1..T_n, s): maximise s subject to q^T T = target, T_i >= s
        cost = np.zeros(n + 1)
        cost[-1] = -1.0
        a_ub = np.hstack([-np.eye(n), np.ones((n, 1))])
        lp = linprog(cost, A_ub=a_ub, b_ub=np.zeros(n), A_eq=np.hstack([q.T, np.zeros((3, 1))]),
                     b_eq=target, bounds=[(None, None)] * (n + 1), method="highs")
        if lp.status == 0 and lp.x[-1] > 0.0:
            return lp.x[:n]
    raise ValueError("q: these cable directions cannot hold the load at rest with taut cables")


def hover_state(
    params: PhysicsParams,
    x_l: np.ndarray,
    q: np.ndarray,
    yaw: np.ndarray | None = None,
    tensions: np.ndarray | None = None,
) -> SystemState:
    """Static equilibrium with the load at ``x_l`` and cables along ``q``.

    Each quad's thrust balances its weight plus its cable's pull:
    ``T_Qi r_i = m_i g e3 + T_i q_i`` from (2) at rest; the rotors share it equally.
    ``tensions``: the split to start in (four cables or more leave it free; checked to
    hold the load with every cable taut), else ``equilibrium_tensions``.
    """
    n = params.n
    q = np.asarray(q, dtype=float).reshape(n, 3)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    yaw = np.zeros(n) if yaw is None else np.asarray(yaw, dtype=float).reshape(n)
    g = params.gravity
    if tensions is None:
        T = equilibrium_tensions(q, params.load_mass * g)
    else:
        T = np.asarray(tensions, dtype=float).reshape(n)
        if not _balances(q, T, params.load_mass * g) or np.any(T <= 0.0):
            raise ValueError("tensions: do not hold the load at rest with taut cables")
    quat = np.empty((n, 4))
    motors = np.empty((n, 4))
    for i, quad in enumerate(params.quads):
        thrust_vec = quad.mass * g * np.array([0.0, 0.0, 1.0]) + T[i] * q[i]
        r = thrust_vec / np.linalg.norm(thrust_vec)
        quat[i] = quat_from_matrix(rotation_with_z_axis(r, yaw[i]))
        motors[i] = np.linalg.norm(thrust_vec) / 4.0
    state = SystemState(
        x_l=np.asarray(x_l, dtype=float).copy(),
        v_l=np.zeros(3),
        q=q,
        dq=np.zeros((n, 3)),
        quat=quat,
        omega=np.zeros((n, 3)),
        motor_thrust=motors,
    )
    state.validate(n)
    return state
