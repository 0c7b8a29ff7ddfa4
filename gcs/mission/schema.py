"""The mission file schema (pydantic v2): one source of truth for every parameter.

Top-level sections: ``vehicles``, ``load``, ``controller``, ``schedule`` (flat
outputs), ``trajectory``, ``duration_s``, ``initial``, ``safety``, ``simulation``,
and the ground-station sections ``connections``, ``end``, ``monitor``, ``abort``,
``bridge``, ``faults`` (optional, with defaults; no faults by default), and
``ground_to_ground`` (a load picked up from and set down on the ground). Profiles
named by string are resolved by ``gcs.mission.loader`` before this schema sees the data.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from gcs.control.params import ControllerKind

from .airframe import AirframeSpec, LoadSpec
from .ground import AbortSpec, BridgeSpec, ConnectionsSpec, EndSpec, MonitorSpec
from .pickup import GroundToGroundSpec
from .types import (
    STANDARD_GRAVITY,
    Angle,
    Beta,
    Fraction,
    Length,
    Mass,
    Name,
    NonNegativeReal,
    PositiveReal,
    RateHz,
    Real,
    Seconds,
    Section,
    Seed,
    TiltDeg,
    Vec3,
)

# The controller kinds are gcs.control's own (ControllerConfig.kind), not a copy.
CONTROLLER_KINDS: tuple[str, ...] = ControllerKind.__args__


class VehicleSpec(Section):
    """One vehicle: its airframe, its cable and its heading."""

    name: Name | None = None
    airframe: AirframeSpec
    cable_length: Length  # m, l_i
    yaw: Angle = 0.0  # rad, heading held by the controller (NED, from north)
    # Without a load: this vehicle's place in the formation, its offset (NED, m) from
    # the reference (a formation flies x_d(t) + offset_i); must be zero with a load.
    formation_offset: Vec3 = (0.0, 0.0, 0.0)


class GainsSpec(Section):
    """Controller gains: load PD (k_x 1/s^2, k_v 1/s), cable S^2 PD (k_q, k_w), thrust
    direction k_Q (1/s), yaw k_yaw (1/s), and the weight of the inner-loop term of the
    Lyapunov function (20) for the backstepping rate law.

    The free-flying kinds use ``k_x``, ``k_v`` on each vehicle's position, ``k_Q`` and
    ``k_yaw``; the others are ignored there. ``disturbance_observer_hz``: bandwidth of
    the horizontal force observer (0: off), on each vehicle (free-flying kinds) or on
    the load and its vehicles together (cooperative kinds). ``k_i`` (cooperative
    kinds, 1/s^3, 0: off): integral action on the load's position error, below
    k_x k_v; ``integral_limit_mps2`` bounds it, ``integral_zone_m`` is the error within
    which it integrates (gcs.control.cooperative.LoadIntegral).
    ``load_mass_time_constant_s`` (cooperative kinds, s, 0: off): an online estimate
    of the load's mass from the system's momentum (gcs.control.load_mass).
    """

    k_x: PositiveReal = 4.0
    k_v: PositiveReal = 4.0
    k_q: PositiveReal = 16.0
    k_w: PositiveReal = 8.0
    k_Q: PositiveReal = 20.0  # noqa: N815 - the paper's symbol
    k_yaw: PositiveReal = 2.0
    # c of (20)-(21); 1 (the paper's) does not converge with the backstepping law
    # (docs/controller.md); only reported in V_inner with the cascade law.
    inner_weight: PositiveReal = 10.0
    disturbance_observer_hz: NonNegativeReal = 0.0
    k_i: NonNegativeReal = 0.0
    integral_limit_mps2: PositiveReal = 2.0
    integral_zone_m: PositiveReal = 0.5
    load_mass_time_constant_s: NonNegativeReal = 0.0
    # N, the floor of the tension command (8) (null: (8) as it is, negative possible)
    min_tension_command_n: NonNegativeReal | None = None


class ControllerSpec(Section):
    kind: ControllerKind = "cooperative"
    gains: GainsSpec = Field(default_factory=GainsSpec)
    # The controller's belief of the load mass (kg); None: the true one.
    load_mass_estimate: Mass | None = None
    # Look-ahead for a held command and the rate loop's lag (s); None: half a control
    # period plus the airframe's rate-response time constant (docs/reproduction.md).
    prediction_horizon_s: NonNegativeReal | None = None
    # Who predicts: the ground station with the vehicles' response model (rates and
    # thrust relax toward the command), the controller itself (command applied at
    # once), or nobody.
    latency_compensation: Literal["response-model", "controller", "none"] = "response-model"
    # r*' of the inner loop and q_id', q_id'' of the cable loop: differentiated along
    # the model, or the paper's filter (analytic r*' needs analytic q_id derivatives).
    r_star_derivative: Literal["analytic", "filtered"] = "analytic"
    cable_direction_derivative: Literal["analytic", "filtered"] = "analytic"
    filter_time_constant_s: Seconds = 0.02
    # The vehicles' velocity made consistent with their position estimate below 1 / this
    # (s; 0: as the vehicle reports it): an EKF's velocity error need not be its
    # position error's derivative (docs/controller.md, docs/px4.md: on real PX4 the
    # load missions' error fell by half to two thirds with it)
    velocity_from_position_s: NonNegativeReal = 0.3
    inner_loop_law: Literal["cascade", "backstepping"] = "cascade"
    # What the vehicles are sent: body rates + thrust (the inner loop on the ground), or
    # the attitude R*_i (thrust direction r*_i, heading psi_i) + thrust, closed by PX4's
    # own attitude controller on board, next to its sensors (fly only).
    setpoint_mode: Literal["rates", "attitude"] = "rates"


class ScheduleSpec(Section):
    """Flat-output schedule (constant): cable angles beta_i to the total-tension
    direction, eq. (4)-(5), and the rotation gamma of the cable plane about it."""

    beta: list[Beta] = Field(max_length=16)
    gamma: Angle = 0.0
    # Azimuths of the cables about the total-tension direction (n > 2, paper 5.3).
    azimuth: list[Angle] | None = None
    # Each cable's least share of the total tension: n > 3 leaves n - 3 tensions free,
    # chosen as the smallest (minimum norm) that keep every cable at this share or more.
    min_tension_share: float = Field(default=0.05, ge=0.0, lt=1.0)


class CircleSpec(Section):
    """x_ld(t) = c + [A sin(w t), A cos(w t), 0] (the paper's Section 4)."""

    kind: Literal["circle"]
    center: Vec3
    radius: PositiveReal
    omega: Real  # rad/s


class HelixSpec(Section):
    """The circle with a sinusoidal altitude: z = c_z + h sin(w_z t)."""

    kind: Literal["helix"]
    center: Vec3
    radius: PositiveReal
    omega: Real
    altitude_amplitude: NonNegativeReal
    altitude_omega: Real


class HoverSpec(Section):
    kind: Literal["hover"]
    position: Vec3


TrajectorySpec = Annotated[CircleSpec | HelixSpec | HoverSpec, Field(discriminator="kind")]


class InitialSpec(Section):
    """Start airborne at the reference's start point plus ``offset`` (the paper's way).

    ``ground_start``: the embedded bridge starts load-free vehicles disarmed on the
    ground below that point, and ``cooplift fly`` takes off along an anchored segment.
    """

    offset: Vec3 = (0.0, 0.0, 0.0)
    ground_start: bool = False


class GeofenceSpec(Section):
    """Axis-aligned box (NED, m) every vehicle and the load must stay inside."""

    min: Vec3
    max: Vec3

    @model_validator(mode="after")
    def _ordered(self) -> GeofenceSpec:
        if any(lo >= hi for lo, hi in zip(self.min, self.max, strict=True)):
            raise ValueError("every component of min must be below max")
        return self


class SafetySpec(Section):
    max_tilt_deg: TiltDeg = 60.0
    min_tension_n: NonNegativeReal = 0.5
    # Per-vehicle collective thrust limit (N); None: what the rotors can give.
    max_thrust_n: PositiveReal | None = None
    geofence: GeofenceSpec | None = None
    # Clearance kept between two vehicles' rotor discs (their centres at least the two
    # footprints plus this apart): checked in preflight and on every cycle; null: not
    # checked (the paper's point-mass vehicles, the free-flying baseline of Fig. 5).
    separation_margin_m: NonNegativeReal | None = 0.1


class GustsSpec(Section):
    """Turbulence on top of ``wind_velocity`` (sim_bridge.physics.wind): per axis a
    first-order Gauss-Markov process, standard deviation ``std_mps``, correlation time
    ``time_constant_s``, the vertical scaled by ``vertical_ratio``; seeded by
    ``simulation.seed``."""

    std_mps: NonNegativeReal = 0.0
    time_constant_s: PositiveReal = 2.0
    vertical_ratio: NonNegativeReal = 0.5


class SimulationSpec(Section):
    physics_rate_hz: RateHz = 1000.0
    control_rate_hz: RateHz = 100.0
    seed: Seed = 0
    gravity: PositiveReal = STANDARD_GRAVITY
    wind_velocity: Vec3 = (0.0, 0.0, 0.0)  # NED, m/s
    gusts: GustsSpec = Field(default_factory=GustsSpec)

    @model_validator(mode="after")
    def _integer_ratio(self) -> SimulationSpec:
        ratio = self.physics_rate_hz / self.control_rate_hz
        if ratio < 1.0 or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError("physics_rate_hz must be a whole multiple of control_rate_hz")
        return self


class LinkFaultSettings(Section):
    """One direction of a link's injected faults (``sim_bridge.faults.LinkFaults``):
    probabilities per datagram, seconds of the run's clock."""

    loss: Fraction = 0.0
    delay_s: NonNegativeReal = 0.0
    jitter_s: NonNegativeReal = 0.0
    duplicate: Fraction = 0.0
    reorder: Fraction = 0.0
    reorder_hold_s: NonNegativeReal = 0.05
    corrupt: Fraction = 0.0
    corrupt_bits: Annotated[int, Field(strict=True, ge=1, le=64)] = 1
    blackouts: list[tuple[NonNegativeReal, NonNegativeReal]] = Field(
        default_factory=list, max_length=100)
    # None: link k (vehicles 0..n-1, then the load tracker) gets simulation.seed + k
    seed: Seed | None = None

    @model_validator(mode="after")
    def _windows(self) -> LinkFaultSettings:
        for k, (t_start, t_end) in enumerate(self.blackouts):
            if not t_end > t_start:
                raise ValueError(f"blackouts[{k}]: t_end must be above t_start")
        return self


class LinkFaultsSpec(LinkFaultSettings):
    """Both directions: the settings apply to each, ``uplink`` (ground -> vehicle) and
    ``downlink`` (vehicle -> ground) override them."""

    uplink: LinkFaultSettings | None = None
    downlink: LinkFaultSettings | None = None


class FaultsSpec(Section):
    """Link faults ``cooplift fly`` injects on the embedded bridge's links (default
    none): ``vehicles`` on every vehicle link, or ``per_vehicle`` one entry per vehicle
    in mission order; ``load_tracker`` on the tracker's link."""

    vehicles: LinkFaultsSpec | None = None
    per_vehicle: list[LinkFaultsSpec] | None = Field(default=None, max_length=16)
    load_tracker: LinkFaultsSpec | None = None

    @model_validator(mode="after")
    def _one_way(self) -> FaultsSpec:
        if self.vehicles is not None and self.per_vehicle is not None:
            raise ValueError("give vehicles (every link) or per_vehicle, not both")
        return self


class MissionSpec(Section):
    name: Name
    description: str = ""
    vehicles: list[VehicleSpec] = Field(min_length=1, max_length=16)
    load: LoadSpec | None  # None: free-flying vehicles with no load
    controller: ControllerSpec = Field(default_factory=ControllerSpec)
    schedule: ScheduleSpec | None = None
    trajectory: TrajectorySpec
    duration_s: Seconds
    initial: InitialSpec = Field(default_factory=InitialSpec)
    safety: SafetySpec = Field(default_factory=SafetySpec)
    simulation: SimulationSpec = Field(default_factory=SimulationSpec)
    connections: ConnectionsSpec = Field(default_factory=ConnectionsSpec)
    end: EndSpec = Field(default_factory=EndSpec)
    monitor: MonitorSpec = Field(default_factory=MonitorSpec)
    abort: AbortSpec = Field(default_factory=AbortSpec)
    bridge: BridgeSpec = Field(default_factory=BridgeSpec)
    faults: FaultsSpec = Field(default_factory=FaultsSpec)
    ground_to_ground: GroundToGroundSpec | None = None

    @model_validator(mode="after")
    def _consistent(self) -> MissionSpec:
        n = len(self.vehicles)
        kind = self.controller.kind
        per_vehicle = self.faults.per_vehicle
        if per_vehicle is not None and len(per_vehicle) != n:
            raise ValueError(f"faults.per_vehicle: expected {n} entries (one per vehicle), "
                             f"got {len(per_vehicle)}")
        c = self.controller
        if (kind in ("cooperative", "single-slung-load") and c.r_star_derivative == "analytic"
                and c.cable_direction_derivative == "filtered"):
            raise ValueError("controller.r_star_derivative: 'analytic' needs analytic cable "
                             "derivatives; with cable_direction_derivative 'filtered' use "
                             "'filtered' here too")
        if self.load is not None:
            for i, v in enumerate(self.vehicles):
                if any(v.formation_offset):
                    raise ValueError(f"vehicles[{i}].formation_offset: only without a load "
                                     "(with one, the cable angles place the vehicles)")
        if self.ground_to_ground is not None:
            if self.load is None or kind not in ("cooperative", "single-slung-load"):
                raise ValueError("ground_to_ground: needs a load and controller.kind "
                                 "'cooperative' or 'single-slung-load'")
            if self.controller.setpoint_mode != "rates":
                raise ValueError("ground_to_ground: flies with controller.setpoint_mode "
                                 "'rates'")
            if self.initial.ground_start or any(self.initial.offset):
                raise ValueError("ground_to_ground: starts on the ground by itself; leave "
                                 "initial.ground_start and initial.offset unset")
        elif self.initial.ground_start and self.load is not None:
            raise ValueError("initial.ground_start: a mission with a load starts on the "
                             "ground with a ground_to_ground section")
        elif self.initial.ground_start and n > 1:
            # check, sim and fly agree: the lifecycle takes off one vehicle from the
            # ground; a formation's take-off is not built yet
            raise ValueError(f"initial.ground_start: one vehicle only, got {n} (a formation "
                             "starts airborne)")
        if self.load is None:
            if kind != "free-flying-quad":
                raise ValueError(f"load: required by controller.kind {kind!r} "
                                 "(only 'free-flying-quad' flies without a load)")
            return self
        if kind == "free-flying-quad":
            raise ValueError("controller.kind: 'free-flying-quad' flies without a load; "
                             "set load: null or pick another kind")
        if kind == "single-slung-load" and n != 1:
            raise ValueError(f"controller.kind: 'single-slung-load' takes 1 vehicle, got {n}")
        if n == 1:
            # One cable follows the required tension direction: nothing to schedule.
            if self.schedule is not None and len(self.schedule.beta) not in (0, 1):
                raise ValueError("schedule.beta: one vehicle takes at most one angle")
            return self
        if self.schedule is None:
            raise ValueError("schedule: required when two or more vehicles carry a load")
        if len(self.schedule.beta) != n:
            raise ValueError(f"schedule.beta: expected {n} angles (one per vehicle), "
                             f"got {len(self.schedule.beta)}")
        if n == 2 and self.schedule.beta[0] + self.schedule.beta[1] >= math.pi:
            raise ValueError("schedule.beta: beta_1 + beta_2 must be below pi")
        if n > 2 and (self.schedule.azimuth is None or len(self.schedule.azimuth) != n):
            raise ValueError(f"schedule.azimuth: expected {n} azimuths for {n} vehicles")
        return self

    @property
    def n(self) -> int:
        return len(self.vehicles)
