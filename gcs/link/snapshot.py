"""What the link measured at one instant, for the controller, with per-source staleness.

Vehicle positions are moved into the load tracker's frame by each vehicle's
``local_origin_ned``; cable directions and rates follow from the positions
(paper conventions, x_Qi = x_l - l_i q_i):
  q_i  = (x_l - x_Qi) / |x_l - x_Qi|
  dq_i = Pi_qi (v_l - v_Qi) / |x_l - x_Qi|,   Pi_q = I - q q^T (tangent plane of S2).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np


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
