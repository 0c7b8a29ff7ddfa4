"""The ground station's MAVLink link layer (see docs/link.md).

    link = GroundLink(LinkConfig(vehicles=(VehicleEndpoint("udpin://127.0.0.1:14540"),)))
    report = link.connect(timeout_s=10.0)
    link.poll()                       # every cycle, never blocks
    link.send_rates_thrust(0, (0.0, 0.0, 0.0), 0.5)
    pending = link.set_mode_async(0, "OFFBOARD")  # answered in a later poll
    m = link.snapshot()               # Measurements + staleness
"""

from gcs.clock import Clock, ManualClock, UnixClock, WallClock

from .commands import CommandResult, PendingCommand
from .config import (
    DEFAULT_TRACKER_URL,
    LinkConfig,
    LoadTrackerEndpoint,
    VehicleEndpoint,
    sitl_vehicle_url,
)
from .connection import Endpoint, parse_url
from .discovery import DiscoveryReport, LinkError, TrackerReport, VehicleReport
from .ground_link import GroundLink
from .px4_modes import custom_mode, mode_name
from .setpoints import RatesThrust
from .snapshot import Measurements
from .statustext import StatusText
from .thrust_model import ThrustModel

__all__ = [
    "DEFAULT_TRACKER_URL", "Clock", "CommandResult", "DiscoveryReport", "Endpoint", "GroundLink",
    "LinkConfig",
    "LinkError", "LoadTrackerEndpoint", "ManualClock", "Measurements", "PendingCommand",
    "RatesThrust", "StatusText", "ThrustModel", "TrackerReport", "UnixClock", "VehicleEndpoint",
    "VehicleReport", "WallClock", "custom_mode", "mode_name", "parse_url",
    "sitl_vehicle_url",
]
