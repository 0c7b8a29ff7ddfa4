"""State of the coupled plant and the static equilibria it can start from."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .layout import (
    AIRBORNE,
    LOAD_WIDTH,
    OFF_CONTACT,
    OFF_DQ,
    OFF_F,
    OFF_OMEGA,
    OFF_Q,
    OFF_QUAT,
    OFF_TAUT,
    QUAD_WIDTH,
    RESTING,
    SLIDING,
    state_width,
)
from .params import PhysicsParams
from .rotations import quat_from_matrix, rotation_with_z_axis


@dataclass
class SystemState:
    """Full plant state in NED; quaternions are (w, x, y, z) body FRD -> NED.

    ``q[i]`` is the unit cable direction from quad i to the load, ``dq[i]`` its
    rate (tangent to S^2), ``omega[i]`` the body rates, ``motor_thrust[i]`` the
    four rotor thrusts (N) in PX4 quad-X order.

    The hybrid modes (``hybrid``): ``taut[i]`` whether cable i is taut (default:
    all); for a slack cable the quad's own position and velocity are
    ``slack_x[i]``, ``slack_v[i]`` (``q[i]`` is then its direction to the load and
    ``dq[i]`` zero, for reading only). ``load_contact``: ``"airborne"``,
    ``"resting"`` or ``"sliding"`` on the ground (z = 0).
    """

    x_l: np.ndarray
    v_l: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    quat: np.ndarray
    omega: np.ndarray
    motor_thrust: np.ndarray
    taut: np.ndarray | None = None
    slack_x: np.ndarray | None = None
    slack_v: np.ndarray | None = None
    load_contact: str = "airborne"

    def __post_init__(self) -> None:
        n = np.asarray(self.q).shape[0]
        if self.taut is None:
            self.taut = np.ones(n, dtype=bool)
        if self.slack_x is None:
            self.slack_x = np.zeros((n, 3))
        if self.slack_v is None:
            self.slack_v = np.zeros((n, 3))

    @property
    def n(self) -> int:
        return self.q.shape[0]

    def validate(self, n: int | None = None) -> None:
        """Raise ValueError naming the first malformed or non-finite field."""
        n = self.n if n is None else n
        shapes = {"x_l": (3,), "v_l": (3,), "q": (n, 3), "dq": (n, 3), "quat": (n, 4),
                  "omega": (n, 3), "motor_thrust": (n, 4), "slack_x": (n, 3),
                  "slack_v": (n, 3)}
        _check_fields(self, shapes)
        taut = np.asarray(self.taut, dtype=bool)
        if taut.shape != (n,):
            raise ValueError(f"state.taut: expected shape ({n},), got {taut.shape}")
        if np.any(np.abs(np.linalg.norm(self.q[taut], axis=1) - 1.0) > 1e-6):
            raise ValueError("state.q: cable directions must be unit vectors")
        if self.load_contact not in _CONTACT_CODES:
            raise ValueError(f"state.load_contact: one of {', '.join(_CONTACT_CODES)}, "
                             f"got {self.load_contact!r}")

    def to_vector(self) -> np.ndarray:
        taut = np.asarray(self.taut, dtype=bool)
        a = np.where(taut[:, None], self.q, self.slack_x)
        b = np.where(taut[:, None], self.dq, self.slack_v)
        s = _pack(self.x_l, self.v_l, a, b, self.quat, self.omega, self.motor_thrust)
        s[LOAD_WIDTH + OFF_TAUT :: QUAD_WIDTH] = taut
        s[OFF_CONTACT] = _CONTACT_CODES[self.load_contact]
        return s

    @classmethod
    def from_vector(cls, s: np.ndarray, n: int) -> SystemState:
        blocks = s[LOAD_WIDTH:].reshape(n, QUAD_WIDTH)
        taut = blocks[:, OFF_TAUT] > 0.5
        a = blocks[:, OFF_Q : OFF_Q + 3]
        b = blocks[:, OFF_DQ : OFF_DQ + 3]
        toward_load = s[None, 0:3] - a
        dist = np.linalg.norm(toward_load, axis=1, keepdims=True)
        slack_q = np.divide(toward_load, dist, out=np.tile([0.0, 0.0, 1.0], (n, 1)),
                            where=dist > 0.0)
        return cls(
            x_l=s[0:3].copy(),
            v_l=s[3:6].copy(),
            q=np.where(taut[:, None], a, slack_q),
            dq=np.where(taut[:, None], b, 0.0),
            quat=blocks[:, OFF_QUAT : OFF_QUAT + 4].copy(),
            omega=blocks[:, OFF_OMEGA : OFF_OMEGA + 3].copy(),
            motor_thrust=blocks[:, OFF_F : OFF_F + 4].copy(),
            taut=taut,
            slack_x=np.where(taut[:, None], 0.0, a),
            slack_v=np.where(taut[:, None], 0.0, b),
            load_contact=_CONTACT_NAMES[int(s[OFF_CONTACT])],
        )

    def quad_positions(self, cable_lengths: np.ndarray) -> np.ndarray:
        """x_Qi = x_l - l_i q_i, eq. (1), for taut cables; the quad's own for slack ones."""
        taut = np.asarray(self.taut, dtype=bool)[:, None]
        return np.where(taut, self.x_l[None, :] - cable_lengths[:, None] * self.q,
                        self.slack_x)

    def quad_velocities(self, cable_lengths: np.ndarray) -> np.ndarray:
        taut = np.asarray(self.taut, dtype=bool)[:, None]
        return np.where(taut, self.v_l[None, :] - cable_lengths[:, None] * self.dq,
                        self.slack_v)


_CONTACT_CODES = {"airborne": AIRBORNE, "resting": RESTING, "sliding": SLIDING}
_CONTACT_NAMES = {code: name for name, code in _CONTACT_CODES.items()}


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
    s = np.zeros(state_width(n))  # the mode slots: slack / airborne unless set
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


def load_ground_state(params: PhysicsParams, x_l: np.ndarray, x_quads: np.ndarray,
                      yaw: np.ndarray | None = None) -> SystemState:
    """The load resting on the ground at ``x_l`` (its z set to 0) and the vehicles at rest
    on the ground at ``x_quads``, level, rotors stopped, every cable slack: each vehicle
    must stand closer to the load than its cable is long."""
    n = params.n
    x_l = np.asarray(x_l, dtype=float).reshape(3).copy()
    x_l[2] = 0.0
    quads = ground_state(params, x_quads, yaw)
    for i, (x, length) in enumerate(zip(quads.x_quads, params.cable_lengths, strict=True)):
        dist = float(np.linalg.norm(x_l - x))
        if dist >= length:
            raise ValueError(f"vehicles[{i}]: stands {dist:.2f} m from the load, its cable "
                             f"is {length:.2f} m: a slack cable needs less")
    toward = x_l[None, :] - quads.x_quads
    q = toward / np.linalg.norm(toward, axis=1, keepdims=True)
    state = SystemState(x_l=x_l, v_l=np.zeros(3), q=q, dq=np.zeros((n, 3)), quat=quads.quat,
                        omega=np.zeros((n, 3)), motor_thrust=np.zeros((n, 4)),
                        taut=np.zeros(n, dtype=bool), slack_x=quads.x_quads.copy(),
                        slack_v=np.zeros((n, 3)), load_contact="resting")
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
