"""A PX4-like multicopter land detector (``land_detector/MulticopterLandDetector``),
reduced to what the emulator needs.

Take-off: under rate/attitude control (offboard), as soon as the thrust command
exceeds the low-throttle threshold (PX4 v1.16 SITL reported "Takeoff detected"
at thrust 0.3 although the vehicle stayed on the ground); under position control,
only in AUTO.TAKEOFF. Landing: nearly at rest while the vehicle wants to go down
(position control) or gives low thrust (offboard), for ``detect_time``.
"""

from __future__ import annotations

import math

from .vehicle import VehicleSample

REST_VZ = 0.25  # m/s
REST_VXY = 0.5  # m/s


class LandDetector:
    def __init__(self, landed: bool) -> None:
        self.landed = landed
        self.flew_since_arm = not landed
        self.landed_since = 0.0
        self._candidate_since: float | None = None

    def on_arm(self) -> None:
        self.flew_since_arm = not self.landed

    def on_disarm(self) -> None:
        self.landed = True
        self._candidate_since = None

    def update(self, now: float, s: VehicleSample, rate_control: bool, thrust_cmd: float,
               low_thrust: float, wants_down: bool, takeoff_mode: bool,
               detect_time: float) -> str | None:
        """Returns "takeoff", "landed" or None."""
        if self.landed:
            if (rate_control and thrust_cmd > low_thrust) or takeoff_mode:
                self.landed = False
                self.flew_since_arm = True
                self._candidate_since = None
                return "takeoff"
            return None
        v = s.velocity
        at_rest = abs(v[2]) < REST_VZ and math.hypot(v[0], v[1]) < REST_VXY
        candidate = at_rest and ((rate_control and thrust_cmd <= low_thrust)
                                 or (not rate_control and wants_down))
        if not candidate:
            self._candidate_since = None
            return None
        if self._candidate_since is None:
            self._candidate_since = now
        if now - self._candidate_since >= detect_time:
            self.landed = True
            self.landed_since = now
            self._candidate_since = None
            return "landed"
        return None
