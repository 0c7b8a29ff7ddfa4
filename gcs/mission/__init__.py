"""Mission files: schema, loading with profiles, and the views built from them.

``load_mission(path) -> MissionSpec`` raises ``MissionError`` (one line) on any
invalid input. ``gcs.mission.views`` builds the simulator's and the controller's
parameter types from a ``MissionSpec``; the command line is the one caller.
"""

from .airframe import AirframeSpec, LoadSpec
from .loader import DEFAULT_PROFILES_DIR, load_mission, with_overrides, write_mission
from .schema import CONTROLLER_KINDS, MissionSpec, VehicleSpec
from .yaml_io import MissionError

__all__ = [
    "CONTROLLER_KINDS",
    "DEFAULT_PROFILES_DIR",
    "AirframeSpec",
    "LoadSpec",
    "MissionError",
    "MissionSpec",
    "VehicleSpec",
    "load_mission",
    "with_overrides",
    "write_mission",
]
