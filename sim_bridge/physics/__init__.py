"""Coupled n-quadrotor + point-mass-load dynamics (the plant everything is tested on).

See ``docs/architecture.md``. Public surface:

- ``translational_accelerations`` (fixed contract), the reduced model (3);
- ``PhysicsParams`` / ``QuadrotorParams``, ``SystemState``, ``hover_state``,
  ``load_ground_state``;
- ``CoupledSimulator`` (hybrid slack/taut cables and the load's ground contact,
  ``hybrid``) with ``NonFiniteStateError``.
"""

from .params import STANDARD_GRAVITY, PhysicsParams, QuadrotorParams, quad_x_allocation
from .simulator import CoupledSimulator, NonFiniteStateError
from .state import (
    FreeState,
    SystemState,
    equilibrium_tensions,
    ground_state,
    hover_state,
    load_ground_state,
)
from .translational import translational_accelerations

__all__ = [
    "STANDARD_GRAVITY",
    "CoupledSimulator",
    "FreeState",
    "NonFiniteStateError",
    "PhysicsParams",
    "QuadrotorParams",
    "SystemState",
    "equilibrium_tensions",
    "ground_state",
    "hover_state",
    "load_ground_state",
    "quad_x_allocation",
    "translational_accelerations",
]
