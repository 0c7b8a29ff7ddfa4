"""Physical parameters of the coupled n-quadrotor + point-mass-load plant.

The simulator defines its own parameter types (the design brief): the mission
parser builds them, nothing in ``sim_bridge`` reads a mission file. Every value is
SI. Each dataclass validates itself on construction and names the offending
field in its ``ValueError``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .wind import GustParams

STANDARD_GRAVITY = 9.80665  # m/s^2, +z in NED

# Column layout of the packed per-quadrotor parameter row used by the compiled kernel.
Q_MASS, Q_CABLE, Q_MOTOR_TAU, Q_DRAG = 0, 1, 2, 3
Q_J = slice(4, 13)
Q_JINV = slice(13, 22)
Q_ALLOC = slice(22, 38)
Q_FMIN = slice(38, 42)
Q_FMAX = slice(42, 46)
Q_WIDTH = 46

# Packed scalar parameters: load mass, load drag, g, wind (3), then the contact model:
# the cables' and the ground's restitution, the load's friction on the ground.
S_LOAD_MASS, S_LOAD_DRAG, S_GRAVITY = 0, 1, 2
S_WIND = slice(3, 6)
S_CABLE_RESTITUTION, S_GROUND_RESTITUTION, S_GROUND_FRICTION, S_GROUND = 6, 7, 8, 9
S_WIDTH = 10


def _require_finite(name: str, value: np.ndarray | float) -> None:
    if not np.all(np.isfinite(value)):
        raise ValueError(f"{name}: must be finite, got {value!r}")


def _require_positive(name: str, value: float) -> None:
    _require_finite(name, value)
    if not value > 0.0:
        raise ValueError(f"{name}: must be > 0, got {value!r}")


def _require_nonnegative(name: str, value: float) -> None:
    _require_finite(name, value)
    if value < 0.0:
        raise ValueError(f"{name}: must be >= 0, got {value!r}")


def quad_x_allocation(arm_length: float, yaw_moment_coeff: float) -> np.ndarray:
    """Matrix ``B`` with ``[T, tau_x, tau_y, tau_z] = B @ f`` for a PX4 quad-X.

    Motor order and spin as PX4's ``quad_x`` airframe (body FRD): 1 front-right
    CCW, 2 rear-left CCW, 3 front-left CW, 4 rear-right CW. Each motor pushes along
    body -z, so a motor at ``p`` gives the torque ``p x (-f e3) = f (-p_y, p_x, 0)``;
    a CCW rotor (seen from above) yaws the body clockwise, which is +z in FRD.
    """
    _require_positive("arm_length", arm_length)
    _require_nonnegative("yaw_moment_coeff", yaw_moment_coeff)
    d = arm_length / np.sqrt(2.0)
    px = np.array([d, -d, d, -d])
    py = np.array([d, -d, -d, d])
    spin = np.array([1.0, 1.0, -1.0, -1.0])  # +1 CCW seen from above
    return np.vstack([np.ones(4), -py, px, yaw_moment_coeff * spin])


@dataclass(frozen=True)
class QuadrotorParams:
    """One quad-X airframe with its cable (the cable hangs from the centre of mass)."""

    mass: float
    inertia: np.ndarray  # (3, 3) body FRD, kg m^2
    arm_length: float
    cable_length: float | None  # m; None for a vehicle that carries no load
    motor_thrust_max: float = 8.0  # N per motor
    motor_thrust_min: float = 0.0  # N per motor
    motor_time_constant: float = 0.03  # s, first-order lag
    yaw_moment_coeff: float = 0.016  # m, rotor drag torque per newton of thrust
    drag_coeff: float = 0.0  # N s/m, linear drag on the airframe

    def __post_init__(self) -> None:
        _require_positive("mass", self.mass)
        if self.cable_length is not None:
            _require_positive("cable_length", self.cable_length)
        _require_positive("arm_length", self.arm_length)
        _require_positive("motor_time_constant", self.motor_time_constant)
        _require_nonnegative("motor_thrust_min", self.motor_thrust_min)
        _require_positive("motor_thrust_max", self.motor_thrust_max)
        if self.motor_thrust_max <= self.motor_thrust_min:
            raise ValueError("motor_thrust_max: must exceed motor_thrust_min")
        _require_nonnegative("yaw_moment_coeff", self.yaw_moment_coeff)
        _require_nonnegative("drag_coeff", self.drag_coeff)
        J = np.asarray(self.inertia, dtype=float)
        if J.shape == (3,):
            J = np.diag(J)
        if J.shape != (3, 3):
            raise ValueError(f"inertia: expected (3, 3) or 3 diagonal terms, got {J.shape}")
        _require_finite("inertia", J)
        if not np.allclose(J, J.T) or np.any(np.linalg.eigvalsh(J) <= 0.0):
            raise ValueError("inertia: must be symmetric positive definite")
        object.__setattr__(self, "inertia", J)

    @property
    def allocation(self) -> np.ndarray:
        return quad_x_allocation(self.arm_length, self.yaw_moment_coeff)

    def packed(self) -> np.ndarray:
        row = np.zeros(Q_WIDTH)
        row[Q_MASS] = self.mass
        row[Q_CABLE] = 0.0 if self.cable_length is None else self.cable_length
        row[Q_MOTOR_TAU] = self.motor_time_constant
        row[Q_DRAG] = self.drag_coeff
        row[Q_J] = self.inertia.ravel()
        row[Q_JINV] = np.linalg.inv(self.inertia).ravel()
        row[Q_ALLOC] = self.allocation.ravel()
        row[Q_FMIN] = self.motor_thrust_min
        row[Q_FMAX] = self.motor_thrust_max
        return row


@dataclass(frozen=True)
class PhysicsParams:
    """The whole plant: n quadrotors, one point-mass load, environment.

    ``load_mass=None`` means no load: each quadrotor flies free above flat ground
    at z = 0 (NED), as a vehicle waiting on the ground for take-off.

    The contact model (``sim_bridge.physics.hybrid``): a cable becoming taut is an
    impact with restitution ``cable_restitution`` (0: inelastic, the cable stays
    taut); the load meets the ground (z = 0) with ``ground_restitution`` and rests or
    slides on it with Coulomb friction ``ground_friction``. ``ground=False`` leaves
    free space (the paper's model), for checks of the flight dynamics alone.
    """

    quads: tuple[QuadrotorParams, ...]
    load_mass: float | None
    load_drag_coeff: float = 0.0
    gravity: float = STANDARD_GRAVITY
    wind_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))  # NED, m/s
    gusts: GustParams = field(default_factory=GustParams)  # on top of wind_velocity
    dt: float = 1e-3  # integration step, s
    seed: int = 0  # seeds the sensor-noise source
    cable_restitution: float = 0.0
    ground_restitution: float = 0.0
    ground_friction: float = 0.5
    ground: bool = True

    def __post_init__(self) -> None:
        quads = tuple(self.quads)
        if not 1 <= len(quads) <= 16:
            raise ValueError(f"quads: need 1 to 16 quadrotors, got {len(quads)}")
        for i, quad in enumerate(quads):
            if not isinstance(quad, QuadrotorParams):
                raise ValueError(f"quads[{i}]: expected QuadrotorParams, got {type(quad).__name__}")
        object.__setattr__(self, "quads", quads)
        if self.load_mass is not None:
            _require_positive("load_mass", self.load_mass)
            for i, quad in enumerate(quads):
                if quad.cable_length is None:
                    raise ValueError(f"quads[{i}].cable_length: required when there is a load")
        _require_nonnegative("load_drag_coeff", self.load_drag_coeff)
        _require_positive("gravity", self.gravity)
        _require_positive("dt", self.dt)
        wind = np.asarray(self.wind_velocity, dtype=float)
        if wind.shape != (3,):
            raise ValueError(f"wind_velocity: expected 3 components, got shape {wind.shape}")
        _require_finite("wind_velocity", wind)
        object.__setattr__(self, "wind_velocity", wind)
        for name in ("cable_restitution", "ground_restitution"):
            value = getattr(self, name)
            _require_nonnegative(name, value)
            if value > 1.0:
                raise ValueError(f"{name}: must be in [0, 1], got {value!r}")
        _require_nonnegative("ground_friction", self.ground_friction)
        if not isinstance(self.gusts, GustParams):
            raise ValueError(f"gusts: expected GustParams, got {type(self.gusts).__name__}")

    @property
    def n(self) -> int:
        return len(self.quads)

    @property
    def has_load(self) -> bool:
        return self.load_mass is not None

    @property
    def quad_masses(self) -> np.ndarray:
        return np.array([q.mass for q in self.quads])

    @property
    def cable_lengths(self) -> np.ndarray:
        return np.array([q.cable_length or 0.0 for q in self.quads])

    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """(scalars (S_WIDTH,), per-quad rows (n, Q_WIDTH)) for the compiled kernel."""
        scal = np.zeros(S_WIDTH)
        scal[S_LOAD_MASS] = self.load_mass or 0.0
        scal[S_LOAD_DRAG] = self.load_drag_coeff
        scal[S_GRAVITY] = self.gravity
        scal[S_WIND] = self.wind_velocity
        scal[S_CABLE_RESTITUTION] = self.cable_restitution
        scal[S_GROUND_RESTITUTION] = self.ground_restitution
        scal[S_GROUND_FRICTION] = self.ground_friction
        scal[S_GROUND] = 1.0 if self.ground else 0.0
        return scal, np.vstack([q.packed() for q in self.quads])
