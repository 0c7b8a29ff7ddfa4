"""What was measured at one instant, with per-source staleness: the one type a control
cycle reads, from the link's snapshot in ``fly`` and from the plant in ``sim``.

Vehicle positions are moved into the load tracker's frame by each vehicle's
``local_origin_ned``. The cable directions q_i and rates dq_i follow from the positions
in one place, ``gcs.control.state.ControllerState.from_positions``, where the control
cycle builds its state.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .load_tracker import LoadTrackerLink
    from .vehicle import VehicleLink


# A link this slow each way (a radio, WiFi, a proxy; not loopback) is predicted through
# by the ground station (gcs.runner.latency says why not below it); only then is the
# load at the vehicles' sample instant used.
SLOW_UPLINK_S = 0.002


@dataclass(frozen=True)
class SampleTiming:
    """How old each vehicle's newest samples are and how long a command takes to reach
    it, per vehicle (n,), s: ``attitude_age``, ``position_age`` from the samples' own
    stamps through TIMESYNC's clock offset (their receive ages where a vehicle is not
    synchronized yet, ``synced`` False); ``uplink`` half TIMESYNC's round trip
    (0 unsynchronized), ``rtt`` the round trip (NaN). ``load_age``: the load tracker's
    newest sample, from its receipt (the tracker answers no TIMESYNC; NaN without one).
    ``ref_age``: the freshest vehicle position's age; ``x_l_ref``, ``v_l_ref``: the load
    then, from the tracker's recent samples (None without a tracker, or on a link
    faster than ``SLOW_UPLINK_S``, where it is not used), so that one
    state of one instant can be formed with vehicle samples a slow link delivered late.
    """

    attitude_age: np.ndarray
    position_age: np.ndarray
    uplink: np.ndarray
    rtt: np.ndarray
    synced: np.ndarray
    load_age: float = math.nan
    ref_age: float = 0.0
    x_l_ref: np.ndarray | None = None
    v_l_ref: np.ndarray | None = None


@dataclass(frozen=True)
class Measurements:
    """Everything measured, at clock time ``t``; NaN rows where a source never spoke.

    quat (n, 4) (w, x, y, z) body FRD -> NED; omega (n, 3) body FRD rad/s;
    x_Q, v_Q (n, 3) in the tracker's frame; x_l, v_l (3,) or None without a load or
    tracker. tensions (n,): only the simulator measures them (None over a link).
    ages: source name -> age (s) of its newest sample (inf if none); stale: sources
    older than the link's telemetry timeout. timing: the samples' ages and each
    uplink's delay where a link measured them (None in ``sim``: no link, no delay).
    """

    t: float
    quat: np.ndarray
    omega: np.ndarray
    x_Q: np.ndarray  # noqa: N815 (paper symbol)
    v_Q: np.ndarray  # noqa: N815 (paper symbol)
    x_l: np.ndarray | None = None
    v_l: np.ndarray | None = None
    tensions: np.ndarray | None = None
    ages: Mapping[str, float] = field(default_factory=dict)
    stale: tuple[str, ...] = ()
    timing: SampleTiming | None = None

    @property
    def ok(self) -> bool:
        return not self.stale

    @property
    def n(self) -> int:
        return self.quat.shape[0]

    def at(self, t: float) -> Measurements:
        """The same measurements on another time base (``fly``: mission time tau)."""
        return replace(self, t=t)

    def controller_state(self):  # -> gcs.control.state.ControllerState
        """The controller's state (``gcs.control.state.ControllerState``); ValueError
        naming the stale sources if any data is missing or stale."""
        from gcs.control.state import ControllerState, quat_to_rotation

        if self.stale:
            raise ValueError(f"measurements: stale sources {', '.join(self.stale)}")
        return ControllerState.measured(self.t, quat_to_rotation(self.quat), self.omega,
                                        self.x_Q, self.v_Q, self.x_l, self.v_l)


def stale_sources(ages: Mapping[str, float], timeout_s: float) -> tuple[str, ...]:
    return tuple(k for k, a in ages.items() if not (a <= timeout_s) or math.isinf(a))


def build_measurements(t: float, vehicles: Sequence[VehicleLink], load: LoadTrackerLink | None,
                       timeout_s: float) -> Measurements:
    """The newest sample of each source at clock time t, in the tracker's frame."""
    n = len(vehicles)
    quat = np.full((n, 4), np.nan)
    omega = np.full((n, 3), np.nan)
    x_Q = np.full((n, 3), np.nan)
    v_Q = np.full((n, 3), np.nan)
    ages: dict[str, float] = {}
    att_age, pos_age = np.full(n, math.inf), np.full(n, math.inf)
    uplink, rtt, synced = np.zeros(n), np.full(n, math.nan), np.zeros(n, dtype=bool)
    for i, v in enumerate(vehicles):
        tel, sync = v.telemetry, v.timesync
        synced[i] = sync.synced
        if synced[i]:
            uplink[i], rtt[i] = sync.uplink_s, sync.rtt_s
        if tel.attitude is not None:
            quat[i], omega[i] = tel.attitude.quat, tel.attitude.omega
            att_age[i] = (sync.age(tel.attitude.t_source, t) if synced[i]
                          else tel.attitude_age(t))
        if tel.position is not None:
            x_Q[i] = tel.position.x + v.origin_ned
            v_Q[i] = tel.position.v
            pos_age[i] = (sync.age(tel.position.t_source, t) if synced[i]
                          else tel.position_age(t))
        ages[f"{v.name}.attitude"] = tel.attitude_age(t)
        ages[f"{v.name}.position"] = tel.position_age(t)
    x_l = v_l = None
    load_age = math.nan
    if load is not None:
        ages["load"] = load_age = load.age(t)
        if load.position is not None:
            x_l, v_l = load.position.x.copy(), load.position.v.copy()
    finite = pos_age[np.isfinite(pos_age)]
    # the freshest: a vehicle gone silent must not age the whole state with it
    ref_age = max(float(finite.min()), 0.0) if finite.size else 0.0
    slow = bool(uplink.max() >= SLOW_UPLINK_S)
    at_ref = load.position_at(t - ref_age) if load is not None and slow else None
    timing = SampleTiming(att_age, pos_age, uplink, rtt, synced, load_age, ref_age,
                          *(at_ref if at_ref is not None else (None, None)))
    return Measurements(t, quat, omega, x_Q, v_Q, x_l, v_l, None, ages,
                        stale_sources(ages, timeout_s), timing)
