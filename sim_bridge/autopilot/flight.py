"""Where the position-controlled modes fly: LOITER holds, LAND and the no-stick
POSCTL family descend at a set speed over the held position, TAKEOFF climbs to
its altitude then holds, RTL climbs to RTL_RETURN_ALT above home, returns, and
descends (PX4's RTL phases, reduced)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .modes import Mode

if TYPE_CHECKING:
    from .px4 import EmulatedPX4

SINK_MODES = frozenset({Mode.POSCTL, Mode.ALTCTL, Mode.STABILIZED, Mode.MANUAL, Mode.ACRO})
LAND_MODES = frozenset({Mode.AUTO_LAND, Mode.AUTO_DESCEND})
RTL_ACCEPT_RADIUS = 1.0  # m: PX4 NAV_ACC_RAD-like arrival radius


def position_target(ap: EmulatedPX4) -> tuple[np.ndarray, float | None]:
    """Position setpoint and, when descending at a set speed, that speed (NED)."""
    mode = ap.mode
    if mode in LAND_MODES:
        return ap.hold_pos, ap.params["MPC_LAND_SPEED"]
    if mode in SINK_MODES:
        return ap.hold_pos, ap.cfg.failsafe_sink_speed
    if mode is Mode.AUTO_TAKEOFF:
        target = ap.hold_pos.copy()
        target[2] = ap.home[2] - ap.cfg.takeoff_altitude
        if abs(ap.sample.position[2] - target[2]) < 0.2:
            ap.set_mode(Mode.AUTO_LOITER, ap.last_update or 0.0, user=True)
        return target, None
    if mode is Mode.AUTO_RTL:
        return _rtl_target(ap)
    return ap.hold_pos, None


def _rtl_target(ap: EmulatedPX4) -> tuple[np.ndarray, float | None]:
    pos = ap.sample.position
    return_z = min(ap.hold_pos[2], ap.home[2] - ap.params["RTL_RETURN_ALT"])
    if ap.rtl_phase == 0:  # climb
        target = np.array([ap.hold_pos[0], ap.hold_pos[1], return_z])
        if abs(pos[2] - return_z) < RTL_ACCEPT_RADIUS:
            ap.rtl_phase = 1
        return target, None
    if ap.rtl_phase == 1:  # return at altitude
        target = np.array([ap.home[0], ap.home[1], return_z])
        if np.linalg.norm(pos[:2] - ap.home[:2]) < RTL_ACCEPT_RADIUS:
            ap.rtl_phase = 2
        return target, None
    return np.array([ap.home[0], ap.home[1], pos[2]]), ap.params["MPC_LAND_SPEED"]
