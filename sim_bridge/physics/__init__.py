"""Coupled n-quadrotor + point-mass-load dynamics (the plant everything is tested on).

See ``docs/architecture.md``. Public surface:

- ``translational_accelerations`` (fixed contract), the reduced model (3);
- ``PhysicsParams`` / ``QuadrotorParams``, ``SystemState``, ``hover_state``;
- ``CoupledSimulator`` with ``SlackCableError`` and ``NonFiniteStateError``.
"""

from .params import STANDARD_GRAVITY, PhysicsParams, QuadrotorParams, quad_x_allocation
from .simulator import CoupledSimulator, NonFiniteStateError, SlackCableError
from .state import FreeState, SystemState, equilibrium_tensions, ground_state, hover_state
from .translational import translational_accelerations

__all__ = [
    "STANDARD_GRAVITY",
    "CoupledSimulator",
    "FreeState",
    "NonFiniteStateError",
    "PhysicsParams",
    "QuadrotorParams",
    "SlackCableError",
    "SystemState",
    "equilibrium_tensions",
    "ground_state",
    "hover_state",
    "quad_x_allocation",
    "translational_accelerations",
]
