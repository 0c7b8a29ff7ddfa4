"""The cooperative controller of the reference paper and its baselines (pure numpy).

``make_controller(config, trajectory) -> Controller``; ``controller.compute(state)
-> ControlOutput``; ``controller.reset()``. See docs/controller.md.
"""

from __future__ import annotations

from .controller import Controller
from .cooperative import SingularReferenceError
from .output import ControlOutput, LyapunovValues, Reference
from .params import (
    KINDS,
    ControllerConfig,
    CooperativeGains,
    FlatOutputSchedule,
    FreeFlyingGains,
    LoadModel,
    VehicleModel,
)
from .state import ControllerState, quat_to_rotation


def make_controller(config: ControllerConfig, trajectory: object) -> Controller:
    """Build the controller of ``config.kind`` tracking ``trajectory`` (a ``jet(t)``)."""
    return Controller(config, trajectory)


__all__ = [
    "KINDS",
    "ControlOutput",
    "Controller",
    "ControllerConfig",
    "ControllerState",
    "CooperativeGains",
    "FlatOutputSchedule",
    "FreeFlyingGains",
    "LoadModel",
    "LyapunovValues",
    "Reference",
    "SingularReferenceError",
    "VehicleModel",
    "make_controller",
    "quat_to_rotation",
]
