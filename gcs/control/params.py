"""Parameters of the controller's view of the system (all SI, NED, body FRD).

Every value comes from the mission file (``gcs/mission`` builds these); nothing
here has a default that a code path relies on silently. Each dataclass validates
itself and names the offending field in its ``ValueError``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from gcs.trajectory.base import YawReference

ControllerKind = Literal[
    "cooperative",  # full cascade with inner loop: body rates + thrust (Theorems 4, 5)
    "cooperative-ideal-thrust",  # inner loop neglected: thrust vectors T_Qi r_Qi (Fig. 3)
    "free-flying",  # section 4 baseline: each quad tracks x_Qi,d, load weight m_l g / n
    "single-slung-load",  # background section: one quad and its load (n = 1)
    "free-flying-quad",  # background section: geometric position control, no load
]
FREE_FLYING_KINDS: tuple[str, ...] = ("free-flying", "free-flying-quad")  # no cable loops
DerivativeMode = Literal["analytic", "filtered"]
InnerLoopLaw = Literal["cascade", "backstepping"]

KINDS: tuple[str, ...] = (
    "cooperative",
    "cooperative-ideal-thrust",
    "free-flying",
    "single-slung-load",
    "free-flying-quad",
)


def _finite(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return v


def _positive(name: str, value: float) -> float:
    v = _finite(name, value)
    if v <= 0.0:
        raise ValueError(f"{name}: must be > 0, got {value!r}")
    return v


def _nonnegative(name: str, value: float) -> float:
    v = _finite(name, value)
    if v < 0.0:
        raise ValueError(f"{name}: must be >= 0, got {value!r}")
    return v


def _floats(name: str, values: tuple[float, ...]) -> tuple[float, ...]:
    try:
        items = tuple(values)
    except TypeError:
        raise ValueError(f"{name}: expected a sequence of numbers, got {values!r}") from None
    return tuple(_finite(f"{name}[{i}]", v) for i, v in enumerate(items))


@dataclass(frozen=True)
class VehicleModel:
    """One quadrotor as the controller sees it.

    mass: kg. cable_length: m (None only for ``free-flying-quad``).
    max_thrust_n: N, total collective thrust available (e.g. 4 x 8 N).
    max_tilt_deg: deg, limit used by the preflight feasibility check.
    inertia_diag: kg m^2 (optional, body FRD diagonal; the rate loop is PX4's, the
    controller does not need it).
    formation_offset: m, NED: without a load, the vehicle flies the reference plus this.
    """

    mass: float
    cable_length: float | None
    max_thrust_n: float
    max_tilt_deg: float = 90.0
    inertia_diag: tuple[float, float, float] | None = None
    formation_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m, NED, no load only

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", _positive("mass", self.mass))
        object.__setattr__(self, "formation_offset",
                           _floats("formation_offset", self.formation_offset))
        if len(self.formation_offset) != 3:
            raise ValueError(f"formation_offset: expected 3 values, got "
                             f"{len(self.formation_offset)}")
        if self.cable_length is not None:
            object.__setattr__(self, "cable_length", _positive("cable_length", self.cable_length))
        object.__setattr__(self, "max_thrust_n", _positive("max_thrust_n", self.max_thrust_n))
        tilt = _positive("max_tilt_deg", self.max_tilt_deg)
        if tilt > 180.0:
            raise ValueError(f"max_tilt_deg: must be <= 180, got {tilt!r}")
        object.__setattr__(self, "max_tilt_deg", tilt)
        if self.inertia_diag is not None:
            J = _floats("inertia_diag", self.inertia_diag)
            if len(J) != 3 or any(j <= 0.0 for j in J):
                raise ValueError(f"inertia_diag: expected 3 positive values, got {J!r}")
            object.__setattr__(self, "inertia_diag", J)


@dataclass(frozen=True)
class LoadModel:
    """Point-mass load. mass: kg."""

    mass: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", _positive("mass", self.mass))


def _bandwidth(hz: float) -> float:
    hz = float(hz)
    if not (math.isfinite(hz) and hz >= 0.0):
        raise ValueError(f"disturbance_observer_hz: must be finite and >= 0, got {hz!r}")
    return hz


@dataclass(frozen=True)
class CooperativeGains:
    """Gains of the cascade (Theorems 4 and 5).

    k_x: 1/s^2 and k_v: 1/s, load PD (the a_ld of section 3.3).
    k_q: 1/s^2 and k_w: 1/s, cable-direction PD on S^2 (eq. 11, re-derived).
    k_Q: 1/s, thrust-direction tracking gain of the inner loop (eq. 17, Theorem 5).
    k_yaw: 1/s, yaw tracking gain (yaw-rate law).
    inner_weight: weight c of the inner-loop term c * sum(1 - r_i . r*_i) in the
    Lyapunov function (20); only used by the ``backstepping`` rate law (1/(N s)^...:
    it scales the cross term, see docs/controller.md).
    k_i: 1/s^3, integral action on the load's position error (not the paper's; 0 off):
    the error's characteristic polynomial is s^3 + k_v s^2 + k_x s + k_i, stable for
    k_i < k_x k_v (Routh). integral_limit_mps2: bound of |k_i I|; integral_zone_m: the
    error within which it integrates. load_mass_time_constant_s: the filters of the online
    load-mass estimate (``gcs.control.load_mass``; 0 off: the mission's mass).
    min_tension_command_n: N, the floor of the tension command T*_i (8): a cable
    cannot push (None: (8) as it is). Opt-in: with a dead rotor on one vehicle
    (tests/reliability/test_vehicle_faults.py) the floor made the *other* vehicle tilt
    past 60 deg first, so the abort named the healthy one.
    disturbance_observer_hz: bandwidth (Hz) of the drag observer of the load and each
    vehicle (``gcs.control.disturbance``: the load's force added to the load loop's F,
    each vehicle's to its thrust); 0 turns it off.
    """

    k_x: float
    k_v: float
    k_q: float
    k_w: float
    k_Q: float  # noqa: N815 (paper symbol)
    k_yaw: float
    inner_weight: float = 10.0
    k_i: float = 0.0
    integral_limit_mps2: float = 2.0
    integral_zone_m: float = 0.5
    load_mass_time_constant_s: float = 0.0
    min_tension_command_n: float | None = None
    disturbance_observer_hz: float = 0.0

    def __post_init__(self) -> None:
        for name in ("k_x", "k_v", "k_q", "k_w", "k_Q", "k_yaw", "inner_weight",
                     "integral_limit_mps2", "integral_zone_m"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        object.__setattr__(self, "disturbance_observer_hz",
                           _bandwidth(self.disturbance_observer_hz))
        object.__setattr__(self, "k_i", _nonnegative("k_i", self.k_i))
        object.__setattr__(self, "load_mass_time_constant_s",
                           _nonnegative("load_mass_time_constant_s",
                                        self.load_mass_time_constant_s))
        if self.min_tension_command_n is not None:
            object.__setattr__(self, "min_tension_command_n",
                               _nonnegative("min_tension_command_n",
                                            self.min_tension_command_n))
        if self.k_i >= self.k_x * self.k_v:
            raise ValueError(f"k_i: must be below k_x k_v = {self.k_x * self.k_v:g} "
                             f"(Routh: the load loop is unstable), got {self.k_i:g}")


@dataclass(frozen=True)
class FreeFlyingGains:
    """Gains of the geometric position controller of one free-flying quadrotor.

    k_x: 1/s^2, k_v: 1/s (position PD); k_Q: 1/s (thrust direction); k_yaw: 1/s.
    disturbance_observer_hz: bandwidth (Hz) of the horizontal external-force observer
    (``gcs.control.disturbance``); 0 turns it off.
    """

    k_x: float
    k_v: float
    k_Q: float  # noqa: N815 (paper symbol)
    k_yaw: float
    disturbance_observer_hz: float = 0.0

    def __post_init__(self) -> None:
        for name in ("k_x", "k_v", "k_Q", "k_yaw"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        object.__setattr__(self, "disturbance_observer_hz",
                           _bandwidth(self.disturbance_observer_hz))


@dataclass(frozen=True)
class FlatOutputSchedule:
    """The flat outputs other than the load position (held constant, as in the paper).

    beta: rad, per vehicle, the angle between cable i and the total tension q_t,
    each in ]0, pi/2[ for n >= 2 (n = 1: must be 0, the cable lies along q_t).
    gamma: rad, rotation of the cable plane about q_t for n = 2 (gamma = 0: the
    plane contains q_t and y' = normalize(q_t x e1); see docs/controller.md).
    azimuths: rad, per vehicle for n >= 3 (eq. 22: a_i measured from y' towards z');
    None for n <= 2 (n = 2 uses (gamma, gamma + pi)).
    yaw: rad, per vehicle heading reference psi_i at t = 0.
    yaw_rate: rad/s, per vehicle constant heading rate (None: all zero).
    min_tension_share: each cable's least share of the total tension; for n > 3 the
    free tensions are the minimum-norm ones that respect it (``tension_ratios``).
    cables: False for load-free vehicles (a formation): one zero beta per vehicle.
    """

    beta: tuple[float, ...]
    gamma: float = 0.0
    azimuths: tuple[float, ...] | None = None
    yaw: tuple[float, ...] = ()
    yaw_rate: tuple[float, ...] | None = None
    min_tension_share: float = 0.0  # each cable's least share of the total (n > 3)
    cables: bool = True  # False: load-free vehicles (only yaw is scheduled; beta all 0)

    def __post_init__(self) -> None:
        beta = _floats("beta", self.beta)
        n = len(beta)
        if n < 1:
            raise ValueError("beta: need one angle per vehicle")
        object.__setattr__(self, "beta", beta)
        object.__setattr__(self, "gamma", _finite("gamma", self.gamma))
        if not self.cables:
            if any(beta) or self.azimuths is not None:
                raise ValueError("beta, azimuths: load-free vehicles have no cable angles "
                                 "(beta all 0, no azimuths)")
        elif n == 1:
            if beta[0] != 0.0:
                raise ValueError(f"beta[0]: a single cable lies along q_t, must be 0, "
                                 f"got {beta[0]}")
        else:
            for i, b in enumerate(beta):
                if not 0.0 < b < math.pi / 2:
                    raise ValueError(f"beta[{i}]: must lie in ]0, pi/2[, got {b}")
        if self.azimuths is None:
            if n >= 3 and self.cables:
                raise ValueError("azimuths: required for 3 or more vehicles (eq. 22)")
        else:
            az = _floats("azimuths", self.azimuths)
            if len(az) != n:
                raise ValueError(f"azimuths: expected {n} values (one per beta), got {len(az)}")
            if n <= 2:
                raise ValueError("azimuths: only for 3 or more vehicles; n = 2 uses gamma")
            object.__setattr__(self, "azimuths", az)
        yaw = _floats("yaw", self.yaw) if len(tuple(self.yaw)) else (0.0,) * n
        if len(yaw) != n:
            raise ValueError(f"yaw: expected {n} values, got {len(yaw)}")
        object.__setattr__(self, "yaw", yaw)
        if self.yaw_rate is not None:
            rate = _floats("yaw_rate", self.yaw_rate)
            if len(rate) != n:
                raise ValueError(f"yaw_rate: expected {n} values, got {len(rate)}")
            object.__setattr__(self, "yaw_rate", rate)

    @property
    def n(self) -> int:
        return len(self.beta)

    def cable_azimuths(self) -> tuple[float, ...]:
        """a_i of eq. (22) for every n: n = 1 -> (0,), n = 2 -> (gamma, gamma + pi)."""
        if self.azimuths is not None:
            return self.azimuths
        if self.n == 1 or not self.cables:
            return (0.0,) * self.n
        return (self.gamma, self.gamma + math.pi)

    def yaw_rates(self) -> tuple[float, ...]:
        return self.yaw_rate if self.yaw_rate is not None else (0.0,) * self.n

    def yaw_references(self) -> tuple[YawReference, ...]:
        """One ``gcs.trajectory.YawReference`` per vehicle (psi_i(t) = yaw_i + rate_i t)."""
        return tuple(YawReference(p, r) for p, r in zip(self.yaw, self.yaw_rates(),
                                                          strict=True))


@dataclass(frozen=True)
class ControllerConfig:
    """Everything a controller needs besides the trajectory.

    kind: see ``ControllerKind``. vehicles: one ``VehicleModel`` per quadrotor.
    load: the load (None only for ``free-flying-quad``). gains: ``CooperativeGains``
    (cooperative kinds, single-slung-load) or ``FreeFlyingGains`` (free-flying kinds).
    schedule: flat outputs beta/gamma/azimuths/yaw (for ``free-flying-quad`` only yaw
    is used; give beta = (0,)). control_rate_hz: Hz, rate at which ``compute`` is
    called (filters and the command hold). prediction_horizon_s: s, evaluate the
    control law on the state predicted this far ahead (0: no prediction).
    r_star_derivative: derivative of the desired thrust direction r*: 'analytic'
    (differentiated along the closed-loop model) or 'filtered' (dirty derivative,
    the paper's option, section 4). cable_direction_derivative: the same choice for
    q_id' and q_id'' (the prototype's 63 mm case; 'filtered' with the inner loop is
    unstable at the suggested gains, see docs/controller.md). filter_time_constant_s:
    s, time constant of those filters. inner_loop_law: 'cascade' (omega = k_Q r x r* +
    r* x r*') or 'backstepping' (adds the cross term of Theorem 5, re-derived).
    gravity: m/s^2 (+z in NED).
    """

    kind: ControllerKind
    vehicles: tuple[VehicleModel, ...]
    load: LoadModel | None
    gains: CooperativeGains | FreeFlyingGains
    schedule: FlatOutputSchedule
    control_rate_hz: float
    prediction_horizon_s: float = 0.0
    r_star_derivative: DerivativeMode = "analytic"
    cable_direction_derivative: DerivativeMode = "analytic"
    filter_time_constant_s: float = 0.02
    inner_loop_law: InnerLoopLaw = "cascade"
    velocity_from_position_s: float = 0.0
    gravity: float = 9.80665

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind: expected one of {KINDS}, got {self.kind!r}")
        vehicles = tuple(self.vehicles)
        if not vehicles:
            raise ValueError("vehicles: need at least one vehicle")
        for i, v in enumerate(vehicles):
            if not isinstance(v, VehicleModel):
                raise ValueError(f"vehicles[{i}]: expected VehicleModel, got {type(v).__name__}")
        object.__setattr__(self, "vehicles", vehicles)
        n = len(vehicles)
        if self.kind == "free-flying-quad":
            if self.load is not None:
                raise ValueError("load: must be None for kind 'free-flying-quad'")
        else:
            if not isinstance(self.load, LoadModel):
                raise ValueError(f"load: kind {self.kind!r} needs a LoadModel")
            for i, v in enumerate(vehicles):
                if v.cable_length is None:
                    raise ValueError(f"vehicles[{i}].cable_length: required with a load")
        if self.kind == "single-slung-load" and n != 1:
            raise ValueError(f"vehicles: kind {self.kind!r} needs exactly 1, got {n}")
        want = FreeFlyingGains if self.kind in FREE_FLYING_KINDS else \
            CooperativeGains
        if not isinstance(self.gains, want):
            raise ValueError(f"gains: kind {self.kind!r} needs {want.__name__}, "
                             f"got {type(self.gains).__name__}")
        if not isinstance(self.schedule, FlatOutputSchedule):
            raise ValueError("schedule: expected a FlatOutputSchedule")
        if self.schedule.n != n:
            raise ValueError(f"schedule: {self.schedule.n} betas for {n} vehicles")
        object.__setattr__(self, "control_rate_hz",
                           _positive("control_rate_hz", self.control_rate_hz))
        object.__setattr__(self, "prediction_horizon_s",
                           _nonnegative("prediction_horizon_s", self.prediction_horizon_s))
        if self.r_star_derivative not in ("analytic", "filtered"):
            raise ValueError("r_star_derivative: expected 'analytic' or 'filtered', "
                             f"got {self.r_star_derivative!r}")
        if self.cable_direction_derivative not in ("analytic", "filtered"):
            raise ValueError("cable_direction_derivative: expected 'analytic' or 'filtered', "
                             f"got {self.cable_direction_derivative!r}")
        if self.kind in ("cooperative", "single-slung-load") and \
                self.cable_direction_derivative == "filtered" and \
                self.r_star_derivative == "analytic":
            raise ValueError("r_star_derivative: 'analytic' needs the third derivative of "
                             "q_id, so cable_direction_derivative 'analytic' too")
        object.__setattr__(self, "filter_time_constant_s",
                           _positive("filter_time_constant_s", self.filter_time_constant_s))
        if self.inner_loop_law not in ("cascade", "backstepping"):
            raise ValueError("inner_loop_law: expected 'cascade' or 'backstepping', "
                             f"got {self.inner_loop_law!r}")
        object.__setattr__(self, "gravity", _positive("gravity", self.gravity))

    @property
    def n(self) -> int:
        return len(self.vehicles)
