"""SET_ATTITUDE_TARGET with body rates and collective thrust, as PX4 offboard wants it.

type_mask 128 (ATTITUDE_IGNORE): rates and thrust are used, the quaternion is not
(px4-mavlink.md section 4; MAVSDK's set_attitude_rate does the same). The
thrust_body extension is not used: PX4 1.16 ignores it (behaviour doc 10b).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from .mav import MAVLinkMessage, mavlink

TYPE_MASK_RATES_THRUST = mavlink.ATTITUDE_TARGET_TYPEMASK_ATTITUDE_IGNORE  # 128
_IDENTITY_Q = (1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class RatesThrust:
    """A validated setpoint: body rates FRD rad/s, normalized thrust in [0, 1]."""

    rates: tuple[float, float, float]
    thrust: float


def make_rates_thrust(rates: Sequence[float], thrust: float) -> RatesThrust:
    """Validate rates (3 finite) and thrust (in [0, 1]). Thrust is normalized and clipped
    in one place, the vehicle's ``ThrustModel``; a value outside [0, 1] here is a bug."""
    r = tuple(float(x) for x in rates)
    if len(r) != 3 or not all(math.isfinite(x) for x in r):
        raise ValueError(f"rates: expected 3 finite body rates (rad/s), got {rates!r}")
    th = float(thrust)
    if not 0.0 <= th <= 1.0:  # NaN fails too
        raise ValueError(f"thrust: normalized thrust must be in [0, 1], got {thrust!r}")
    return RatesThrust((r[0], r[1], r[2]), th)


def attitude_target_message(sp: RatesThrust, time_boot_ms: int, target_system: int,
                            target_component: int) -> MAVLinkMessage:
    return mavlink.MAVLink_set_attitude_target_message(
        time_boot_ms & 0xFFFFFFFF, target_system, target_component, TYPE_MASK_RATES_THRUST,
        _IDENTITY_Q, sp.rates[0], sp.rates[1], sp.rates[2], sp.thrust)
