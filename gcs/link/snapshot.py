"""What the link measured at one instant, for the controller, with per-source staleness.

Vehicle positions are moved into the load tracker's frame by each vehicle's
``local_origin_ned``; cable directions and rates follow from the positions
(paper conventions, x_Qi = x_l - l_i q_i):
  q_i  = (x_l - x_Qi) / |x_l - x_Qi|
  dq_i = Pi_qi (v_l - v_Qi) / |x_l - x_Qi|,   Pi_q = I - q q^T (tangent plane of S2).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .load_tracker import LoadTrackerLink
    from .vehicle import VehicleLink


def cable_directions(x_l: np.ndarray, v_l: np.ndarray, x_Q: np.ndarray,
                     v_Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(q, dq), each (n, 3), from the load (3,) and vehicle (n, 3) positions and velocities.

    dq_i is d/dt of q_i = rel/|rel|: (I - q q^T) d(rel)/dt / |rel|. ValueError if a vehicle
    sits on the load (direction undefined).
    """
    rel = np.asarray(x_l, dtype=float)[None, :] - np.asarray(x_Q, dtype=float)
    dist = np.linalg.norm(rel, axis=1)
    if np.any(dist <= 0.0) or not np.all(np.isfinite(dist)):
        raise ValueError("x_Q: a vehicle coincides with the load or is unknown")
    q = rel / dist[:, None]
    drel = (np.asarray(v_l, dtype=float)[None, :] - np.asarray(v_Q, dtype=float)) / dist[:, None]
    dq = drel - np.sum(drel * q, axis=1)[:, None] * q
    return q, dq


@dataclass(frozen=True)
class Measurements:
    """Everything measured, at clock time ``t``; NaN rows where a source never spoke.

    quat (n, 4) (w, x, y, z) body FRD -> NED; omega (n, 3) body FRD rad/s;
    x_Q, v_Q (n, 3) in the tracker's frame; x_l, v_l (3,), q, dq (n, 3) or None
    without a tracker. ages: source name -> age (s) of its newest sample (inf if
    none); stale: sources older than the link's telemetry timeout.
    """

    t: float
    quat: np.ndarray
    omega: np.ndarray
    x_Q: np.ndarray  # noqa: N815 (paper symbol)
    v_Q: np.ndarray  # noqa: N815 (paper symbol)
    x_l: np.ndarray | None
    v_l: np.ndarray | None
    q: np.ndarray | None
    dq: np.ndarray | None
    ages: Mapping[str, float] = field(default_factory=dict)
    stale: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return not self.stale

    @property
    def n(self) -> int:
        return self.quat.shape[0]

    def controller_state(self):  # -> gcs.control.state.ControllerState
        """The controller's state (``gcs.control.state.ControllerState``); ValueError
        naming the stale sources if any data is missing or stale."""
        from gcs.control.state import ControllerState, quat_to_rotation

        if self.stale:
            raise ValueError(f"measurements: stale sources {', '.join(self.stale)}")
        R = quat_to_rotation(self.quat)
        if self.x_l is None:
            return ControllerState.from_vehicles(self.t, self.x_Q, self.v_Q, R, self.omega)
        return ControllerState(t=self.t, R=R, omega=self.omega, x_l=self.x_l, v_l=self.v_l,
                               q=self.q, dq=self.dq, x_Q=self.x_Q, v_Q=self.v_Q)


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
    for i, v in enumerate(vehicles):
        tel = v.telemetry
        if tel.attitude is not None:
            quat[i], omega[i] = tel.attitude.quat, tel.attitude.omega
        if tel.position is not None:
            x_Q[i] = tel.position.x + np.asarray(v.endpoint.local_origin_ned, dtype=float)
            v_Q[i] = tel.position.v
        ages[f"{v.name}.attitude"] = tel.attitude_age(t)
        ages[f"{v.name}.position"] = tel.position_age(t)
    x_l = v_l = q = dq = None
    if load is not None:
        ages["load"] = load.age(t)
        if load.position is not None:
            x_l, v_l = load.position.x.copy(), load.position.v.copy()
            if np.all(np.isfinite(x_Q)):
                q, dq = cable_directions(x_l, v_l, x_Q, v_Q)
    return Measurements(t, quat, omega, x_Q, v_Q, x_l, v_l, q, dq, ages,
                        stale_sources(ages, timeout_s))
