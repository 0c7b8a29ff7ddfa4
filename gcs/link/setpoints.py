"""SET_ATTITUDE_TARGET with body rates and collective thrust, as PX4 offboard wants it.

type_mask 128 (ATTITUDE_IGNORE): rates and thrust are used, the quaternion is not
(px4-mavlink.md section 4; MAVSDK's set_attitude_rate does the same). In attitude
mode, type_mask 7 (rates ignored): the quaternion and thrust, closed by PX4's
attitude controller on board. The
thrust_body extension is not used: PX4 1.16 ignores it (behaviour doc 10b).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from .mav import MAVLinkMessage, mavlink

TYPE_MASK_RATES_THRUST = mavlink.ATTITUDE_TARGET_TYPEMASK_ATTITUDE_IGNORE  # 128
TYPE_MASK_ATTITUDE_THRUST = (mavlink.ATTITUDE_TARGET_TYPEMASK_BODY_ROLL_RATE_IGNORE
                             | mavlink.ATTITUDE_TARGET_TYPEMASK_BODY_PITCH_RATE_IGNORE
                             | mavlink.ATTITUDE_TARGET_TYPEMASK_BODY_YAW_RATE_IGNORE)  # 7
_IDENTITY_Q = (1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class RatesThrust:
    """A validated setpoint: body rates FRD rad/s, normalized thrust in [0, 1]."""

    rates: tuple[float, float, float]
    thrust: float
    attitude: tuple[float, float, float, float] | None = None  # (w, x, y, z) or rates


def make_rates_thrust(rates: Sequence[float], thrust: float,
                      attitude: Sequence[float] | None = None) -> RatesThrust:
    """Validate rates (3 finite) and thrust (in [0, 1]). Thrust is normalized and clipped
    in one place, the vehicle's ``ThrustModel``; a value outside [0, 1] here is a bug."""
    r = tuple(float(x) for x in rates)
    if len(r) != 3 or not all(math.isfinite(x) for x in r):
        raise ValueError(f"rates: expected 3 finite body rates (rad/s), got {rates!r}")
    th = float(thrust)
    if not 0.0 <= th <= 1.0:  # NaN fails too
        raise ValueError(f"thrust: normalized thrust must be in [0, 1], got {thrust!r}")
    if attitude is None:
        return RatesThrust((r[0], r[1], r[2]), th)
    q = tuple(float(x) for x in attitude)
    if len(q) != 4 or not all(math.isfinite(x) for x in q) or abs(
            math.sqrt(sum(x * x for x in q)) - 1.0) > 1e-6:
        raise ValueError(f"attitude: expected a unit quaternion (w, x, y, z), got {attitude!r}")
    return RatesThrust((r[0], r[1], r[2]), th, (q[0], q[1], q[2], q[3]))


def attitude_target_message(sp: RatesThrust, time_boot_ms: int, target_system: int,
                            target_component: int) -> MAVLinkMessage:
    if sp.attitude is None:
        mask, q = TYPE_MASK_RATES_THRUST, _IDENTITY_Q
    else:  # PX4 v1.16 flies the quaternion and takes no rate feed-forward with it
        mask, q = TYPE_MASK_ATTITUDE_THRUST, sp.attitude
    return mavlink.MAVLink_set_attitude_target_message(
        time_boot_ms & 0xFFFFFFFF, target_system, target_component, mask,
        q, sp.rates[0], sp.rates[1], sp.rates[2], sp.thrust)
