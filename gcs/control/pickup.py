"""Ground to ground: take off, pick the load up, carry it, set it down, release, land.

The cooperative law (Theorems 4 and 5) holds only with every cable taut and the load
in the air. Before and after, each vehicle flies its own position reference with the
free-flying position law (``freeflying``) plus a known force: the pull of its cable,
``s(t) T_i0 q_i0`` (T_i0, q_i0 the hover tensions and directions of the schedule,
eq. 22 at rest), which it must hold against.

Timeline (``plan_pickup``; each boundary is a phase event):
- takeoff: from standing beside the load (cable slack) to the pick-up point
  ``x_l0 - l_i q_i0``, where the cable is straight at its scheduled angle;
- pickup: the pull ramps in, s: 0 -> 1 (a quintic smoothstep), the load still on
  the ground; at s = 1 the cables carry its weight, sum_i T_i0 q_i0 = m_l g e3, and
  the ground carries nothing: the lift-off needs no snap;
- lift, carry, setdown: the cooperative law on the load reference, a C^5 segment
  from rest on the ground to the mission reference's start, the reference for
  ``duration_s``, a segment to just above the target, and a glide down at the
  touch-down speed to a little below the ground;
- release: the pull ramps out from ``release_share``, the load resting at the target;
- land: each vehicle to beside the load, a little below the ground (it sits there).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from gcs.trajectory import Hover, Trajectory
from gcs.trajectory.segments import Chain, Glide, Piece, Segment, rest_jet, timed_segment

from .freeflying import FreeFlyingLaw
from .output import ControlOutput
from .state import ControllerState

APPROACH_M = 0.1  # the glide starts this high above the ground
BELOW_GROUND_M = 0.05  # the load's glide and the landings end this far below it
SLACK_MARGIN_S = 0.5  # tensions are not watched this long past the pick-up ramp
TOUCHDOWN_MARGIN_S = 0.2  # nor from this long before the planned touch-down
PHASES = ("takeoff", "pickup", "lift", "carry", "setdown", "release", "land", "landed")
CARRY_PHASES = ("lift", "carry", "setdown")  # the cooperative law's window


@dataclass(frozen=True)
class PickupTiming:
    """Speeds (m/s) and the shortest durations (s) of the phases (``GroundToGroundSpec``)."""

    climb_speed_mps: float = 0.6
    takeoff_s: float = 4.0
    tension_ramp_s: float = 3.0
    lift_speed_mps: float = 0.5
    lift_s: float = 4.0
    setdown_s: float = 5.0
    touchdown_speed_mps: float = 0.15
    release_s: float = 2.0
    land_s: float = 4.0
    release_share: float = 0.8  # the pull at the release's start, of the hover share
    settle_s: float = 1.0  # after the landings, before the mission ends


def smoothstep(u: float) -> tuple[float, float]:
    """The quintic 0 -> 1 on u in [0, 1] with zero slope and curvature at both ends, and
    its derivative d/du."""
    u = min(max(u, 0.0), 1.0)
    return u**3 * (10 - 15 * u + 6 * u * u), 30 * u * u * (1 - u) ** 2


@dataclass(frozen=True)
class PickupPlan:
    """The whole mission on one time axis. ``starts``: each phase's start time (s)."""

    load_reference: Chain
    vehicle_references: tuple[Chain, ...]
    starts: dict[str, float]
    duration: float
    hover_tensions: np.ndarray  # (n,) N, T_i0
    cable_directions: np.ndarray  # (n, 3) q_i0
    load_start: np.ndarray
    load_target: np.ndarray
    stands: np.ndarray  # (n, 3) where the vehicles stand at the start
    landings: np.ndarray  # (n, 3) where they land (z below the ground)
    timing: PickupTiming = field(default_factory=PickupTiming)

    @property
    def carry_window(self) -> tuple[float, float]:
        """[start, end) in which the cooperative law flies."""
        return self.starts["lift"], self.starts["release"]

    def phase_at(self, t: float) -> str:
        name = PHASES[0]
        for phase in PHASES:
            if t >= self.starts[phase]:
                name = phase
        return name

    @property
    def touchdown_t(self) -> float:
        """When the load's reference reaches the ground in its glide."""
        return self.starts["release"] - BELOW_GROUND_M / self.timing.touchdown_speed_mps

    def slack_expected(self, t: float) -> bool:
        """Whether a cable may be slack at t (the tension monitor stands aside): up to
        just after the lift, and from just before the touch-down."""
        return (t < self.starts["lift"] + SLACK_MARGIN_S
                or t >= self.touchdown_t - TOUCHDOWN_MARGIN_S)

    def pull_share(self, t: float) -> tuple[float, float]:
        """(s, s'): the fraction of its hover tension each vehicle pulls with, outside the
        cooperative law's window."""
        s = self.starts
        if t < s["pickup"]:
            return 0.0, 0.0
        if t < s["lift"]:
            span = s["lift"] - s["pickup"]
            u, du = smoothstep((t - s["pickup"]) / span)
            return u, du / span
        if t < s["release"]:
            return 1.0, 0.0
        span = s["land"] - s["release"]
        u, du = smoothstep((t - s["release"]) / span)
        k = self.timing.release_share
        return k * (1.0 - u), -k * du / span


def _side(q: np.ndarray) -> np.ndarray:
    """The horizontal unit vector from the load towards a vehicle on cable direction q
    (the vehicle is at x_l - l q); along north for a vertical cable."""
    h = np.array([-q[0], -q[1], 0.0])
    norm = float(np.linalg.norm(h))
    return h / norm if norm > 1e-6 else np.array([1.0, 0.0, 0.0])


def _speed_bound(timing: PickupTiming, jet: np.ndarray) -> float:
    """Peak speed allowed on a segment to or from the reference at ``jet``: the lift
    speed, or a quarter above the reference's own speed there (a segment that ends at
    a speed overshoots it on the way, less the longer it lasts)."""
    return max(timing.lift_speed_mps, 1.25 * float(np.linalg.norm(jet[1])))


def plan_pickup(reference: Trajectory, duration_s: float, cable_directions: np.ndarray,
                cable_lengths: Sequence[float], hover_tensions: np.ndarray,
                stand_ratio: float, target_xy: tuple[float, float] | None,
                timing: PickupTiming) -> PickupPlan:
    """The plan for the mission reference ``reference`` flown for ``duration_s``: the
    load starts below its start point and is set down at ``target_xy`` (default: below
    its end point)."""
    q0 = np.asarray(cable_directions, dtype=float)
    lengths = np.asarray(cable_lengths, dtype=float)
    n = q0.shape[0]
    start_jet = np.asarray(reference.jet(0.0), dtype=float)
    end_jet = np.asarray(reference.jet(duration_s), dtype=float)
    x_l0 = np.array([start_jet[0, 0], start_jet[0, 1], 0.0])
    x_t = np.array([end_jet[0, 0], end_jet[0, 1], 0.0]) if target_xy is None else \
        np.array([target_xy[0], target_xy[1], 0.0])
    sides = np.array([_side(q) for q in q0])
    stands = x_l0 + stand_ratio * lengths[:, None] * sides
    pickups = x_l0 - lengths[:, None] * q0
    releases = x_t - lengths[:, None] * q0
    landings = x_t + stand_ratio * lengths[:, None] * sides
    landings[:, 2] = BELOW_GROUND_M
    tm = timing
    # take-off: one duration for every vehicle (the longest any needs)
    climbs = [timed_segment(rest_jet(a), rest_jet(b), tm.climb_speed_mps, tm.takeoff_s)
              for a, b in zip(stands, pickups, strict=True)]
    t_takeoff = max(seg.duration for seg in climbs)
    t_pickup = t_takeoff
    t_lift = t_pickup + tm.tension_ramp_s
    lift = timed_segment(rest_jet(x_l0), start_jet, _speed_bound(tm, start_jet), tm.lift_s)
    t_carry = t_lift + lift.duration
    t_setdown = t_carry + duration_s
    v_td = tm.touchdown_speed_mps
    approach = rest_jet(x_t + np.array([0.0, 0.0, -APPROACH_M]))
    approach[1, 2] = v_td  # arriving in the glide (NED: down is +z)
    setdown = timed_segment(end_jet, approach, _speed_bound(tm, end_jet), tm.setdown_s)
    t_glide = t_setdown + setdown.duration
    t_release = t_glide + (APPROACH_M + BELOW_GROUND_M) / v_td
    t_land = t_release + tm.release_s
    lands = [timed_segment(rest_jet(a), rest_jet(b), tm.climb_speed_mps, tm.land_s)
             for a, b in zip(releases, landings, strict=True)]
    t_landed = t_land + max(seg.duration for seg in lands)
    starts = {"takeoff": 0.0, "pickup": t_pickup, "lift": t_lift, "carry": t_carry,
              "setdown": t_setdown, "release": t_release, "land": t_land, "landed": t_landed}
    total = t_landed + tm.settle_s
    load_reference = Chain([
        Piece(0.0, Hover(position=x_l0)),
        Piece(t_lift, lift),
        Piece(t_carry, reference),
        Piece(t_setdown, setdown),
        Piece(t_glide, Glide(approach[0], approach[1])),
        Piece(t_release, Hover(position=x_t)),  # resting there (the law is off by then)
    ], duration=total)
    vehicles = []
    for i in range(n):
        land = Segment(rest_jet(releases[i]), rest_jet(landings[i]), t_landed - t_land)
        vehicles.append(Chain([
            Piece(0.0, Segment(rest_jet(stands[i]), rest_jet(pickups[i]), t_takeoff)),
            Piece(t_release, Hover(position=releases[i])),
            Piece(t_land, land),
        ], duration=total))
    return PickupPlan(load_reference=load_reference, vehicle_references=tuple(vehicles),
                      starts=starts, duration=total,
                      hover_tensions=np.asarray(hover_tensions, dtype=float).copy(),
                      cable_directions=q0.copy(), load_start=x_l0, load_target=x_t,
                      stands=stands, landings=landings, timing=timing)


class GroundToGroundController:
    """``compute(state) -> ControlOutput`` over a ``PickupPlan``: the cooperative
    ``carry`` controller (a ``Controller`` on ``plan.load_reference``) inside the plan's
    carry window, each vehicle on its own reference with ``vehicle_law`` outside it.
    ``phase_log`` collects (t, phase) as the phases are entered."""

    def __init__(self, carry: object, vehicle_law: FreeFlyingLaw, plan: PickupPlan) -> None:
        self.carry = carry
        self.vehicle_law = vehicle_law
        self.plan = plan
        self.trajectory = plan.load_reference
        self.phase_log: list[tuple[float, str]] = []
        self._phase: str | None = None
        self._t: float | None = None
        self._pull = plan.hover_tensions[:, None] * plan.cable_directions
        self._extra = np.zeros((len(plan.vehicle_references), 2, 3))

    @property
    def config(self) -> object:
        return self.carry.config

    @property
    def kind(self) -> str:
        return self.carry.kind

    def prepare(self, t: float) -> None:
        """The instant the next ``compute`` is for: what ``load_mass`` and
        ``known_forces`` say (a latency prediction reads them first)."""
        self._t = t

    def _carrying(self) -> bool:
        return self._t is not None and self.plan.phase_at(self._t) in CARRY_PHASES

    @property
    def load_mass(self) -> float | None:
        """The carry's load mass while it flies; None while the vehicles fly free of the
        load (a latency prediction then treats them as free bodies)."""
        return self.carry.load_mass if self._carrying() else None

    @property
    def load_drag(self) -> np.ndarray | None:
        """The carry's observed force on the load while it flies (None outside)."""
        return self.carry.load_drag if self._carrying() else None

    @property
    def known_forces(self) -> np.ndarray | None:
        """(n, 3) N: each cable's planned pull on its vehicle, ``s(t) T_i0 q_i0`` towards
        the load, outside the carry (None inside: the load model has the cables)."""
        if self._t is None or self._carrying():
            return None
        return self.plan.pull_share(self._t)[0] * self._pull

    def reset(self) -> None:
        self.carry.reset()
        self.vehicle_law.reset()

    def predict(self, state: ControllerState, dt: float) -> ControllerState:
        lo, hi = self.plan.carry_window
        return self.carry.predict(state, dt) if lo <= state.t < hi else state

    def compute(self, state: ControllerState) -> ControlOutput:
        t = state.t
        phase = self.plan.phase_at(t)
        if phase != self._phase:
            if self._phase in CARRY_PHASES and phase not in CARRY_PHASES:
                self.vehicle_law.reset()  # its filters last ran before the carry
            self.phase_log.append((t, phase))
            self._phase = phase
        lo, hi = self.plan.carry_window
        if lo <= t < hi:
            return self.carry.compute(state)
        X = self.plan.load_reference.jet(t)
        xQd = np.array([ref.jet(t)[:4] for ref in self.plan.vehicle_references])
        s, ds = self.plan.pull_share(t)
        self._extra[:, 0] = s * self._pull
        self._extra[:, 1] = ds * self._pull
        n = xQd.shape[0]
        return self.vehicle_law.track(state, X, xQd, s * self.plan.hover_tensions,
                                      self.plan.cable_directions.copy(), np.zeros((n, 3, 3)),
                                      self._extra)


def touchdown_speed(t: np.ndarray, z: np.ndarray, after_s: float) -> float | None:
    """The load's vertical speed (m/s) when it first reaches the ground (z >= -1 cm)
    after ``after_s``, from its recorded altitude; None if it never does."""
    for k in range(1, len(t)):
        if t[k] >= after_s and z[k] >= -0.01 and z[k - 1] < -0.01:
            lo = max(k - 5, 0)
            return float((z[k] - z[lo]) / (t[k] - t[lo])) if t[k] > t[lo] else None
    return None


__all__ = ["PHASES", "GroundToGroundController", "PickupPlan", "PickupTiming", "plan_pickup",
           "smoothstep", "touchdown_speed"]
