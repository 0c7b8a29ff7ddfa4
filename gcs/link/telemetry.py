"""Telemetry decoded into the controller's quantities, each sample stamped on receipt.

Attitude and body rates come from ATTITUDE_QUATERNION or ODOMETRY, position and
velocity from LOCAL_POSITION_NED or ODOMETRY; the newest sample wins. PX4 sends
ODOMETRY with frame LOCAL_NED and child BODY_FRD, i.e. velocity in body axes,
rotated to NED here. ``t`` is the receive time on the link's clock (staleness);
``t_source`` the sender's own stamp (s since its boot, or its epoch).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .mav import MAVLinkMessage, mavlink

NED_FRAMES = (mavlink.MAV_FRAME_LOCAL_NED,)
BODY_FRAMES = (mavlink.MAV_FRAME_BODY_FRD,)


@dataclass(frozen=True)
class AttitudeSample:
    """quat (w, x, y, z) body FRD -> NED, unit; omega body FRD rad/s."""

    t: float
    t_source: float
    quat: np.ndarray
    omega: np.ndarray


@dataclass(frozen=True)
class PositionSample:
    """x (m), v (m/s) in the sender's LOCAL_NED frame; source: message name."""

    t: float
    t_source: float
    x: np.ndarray
    v: np.ndarray
    source: str


def quat_rotate(quat: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate v by the unit quaternion (w, x, y, z): body -> NED for PX4's attitude."""
    w, u = quat[0], quat[1:]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


# scalar math before building arrays: this runs for every telemetry frame
def _unit_quat(q: list[float] | tuple[float, ...]) -> np.ndarray | None:
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if not (math.isfinite(n) and n >= 0.5):  # PX4 marks "unknown" with NaN
        return None
    return np.array((w / n, x / n, y / n, z / n))


def _vec(*vals: float) -> np.ndarray | None:
    a, b, c = vals
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
        return None
    return np.array(vals, dtype=float)


def decode_attitude_quaternion(msg: MAVLinkMessage, t: float) -> AttitudeSample | None:
    quat = _unit_quat((msg.q1, msg.q2, msg.q3, msg.q4))
    omega = _vec(msg.rollspeed, msg.pitchspeed, msg.yawspeed)
    if quat is None or omega is None:
        return None
    return AttitudeSample(t, msg.time_boot_ms * 1e-3, quat, omega)


def decode_local_position(msg: MAVLinkMessage, t: float) -> PositionSample | None:
    x = _vec(msg.x, msg.y, msg.z)
    v = _vec(msg.vx, msg.vy, msg.vz)
    if x is None or v is None:
        return None
    return PositionSample(t, msg.time_boot_ms * 1e-3, x, v, "LOCAL_POSITION_NED")


@dataclass(frozen=True)
class OdometryDecoded:
    position: PositionSample | None
    attitude: AttitudeSample | None
    estimator_type: int
    problem: str = ""


def decode_odometry(msg: MAVLinkMessage, t: float) -> OdometryDecoded:
    """ODOMETRY -> position/velocity in NED and attitude; ``problem`` says why a part is
    missing (frame not LOCAL_NED, velocity frame unknown, NaN fields)."""
    ts = msg.time_usec * 1e-6
    est = int(msg.estimator_type)
    if msg.frame_id not in NED_FRAMES:
        return OdometryDecoded(None, None, est, f"frame_id {msg.frame_id} is not LOCAL_NED")
    quat = _unit_quat(msg.q)
    omega = _vec(msg.rollspeed, msg.pitchspeed, msg.yawspeed)
    att = AttitudeSample(t, ts, quat, omega) if quat is not None and omega is not None else None
    x = _vec(msg.x, msg.y, msg.z)
    v = _vec(msg.vx, msg.vy, msg.vz)
    problem = ""
    if v is not None:
        if msg.child_frame_id in BODY_FRAMES:
            if quat is None:
                v, problem = None, "body-frame velocity without an attitude"
            else:
                v = quat_rotate(quat, v)
        elif msg.child_frame_id not in NED_FRAMES:
            v, problem = None, f"child_frame_id {msg.child_frame_id} not supported"
    pos = PositionSample(t, ts, x, v, "ODOMETRY") if x is not None and v is not None else None
    if pos is None and not problem:
        problem = "position or velocity is NaN"
    return OdometryDecoded(pos, att, est, problem)


# a sample stamped this much before the newest kept one means the sender's clock
# restarted (a reboot), not a late datagram
CLOCK_RESET_S = 1.0
# reordering by jitter spans tens of ms: a sample received this long after the kept
# one is taken whatever its stamp, so that one frame stamped in the future (a sender's
# clock jump, a forged frame on an unsigned link) cannot freeze the telemetry
REORDER_WINDOW_S = 0.1


def _newer(s: AttitudeSample | PositionSample, kept: AttitudeSample | PositionSample) -> bool:
    """Newer by the sender's own stamp: a link with jitter reorders datagrams, and the
    one received last can be the older sample."""
    return (s.t_source >= kept.t_source or s.t_source < kept.t_source - CLOCK_RESET_S
            or s.t > kept.t + REORDER_WINDOW_S)


class VehicleTelemetry:
    """Latest decoded state of one vehicle, plus counters per message type."""

    def __init__(self) -> None:
        self.attitude: AttitudeSample | None = None
        self.position: PositionSample | None = None
        self.landed_state: int | None = None
        self.counts: dict[str, int] = {}
        self.rejected: dict[str, str] = {}

    def _keep_att(self, s: AttitudeSample | None) -> None:
        if s is not None and (self.attitude is None or _newer(s, self.attitude)):
            self.attitude = s

    def _keep_pos(self, s: PositionSample | None) -> None:
        if s is not None and (self.position is None or _newer(s, self.position)):
            self.position = s

    def update(self, msg: MAVLinkMessage, t: float) -> bool:
        """Take one message from the vehicle's autopilot; True if it was telemetry."""
        kind = msg.get_type()
        if kind == "ATTITUDE_QUATERNION":
            self._keep_att(decode_attitude_quaternion(msg, t))
        elif kind == "LOCAL_POSITION_NED":
            self._keep_pos(decode_local_position(msg, t))
        elif kind == "ODOMETRY":
            d = decode_odometry(msg, t)
            if d.problem:
                self.rejected[kind] = d.problem
            self._keep_att(d.attitude)
            self._keep_pos(d.position)
        elif kind == "EXTENDED_SYS_STATE":
            self.landed_state = int(msg.landed_state)
        else:
            return False
        self.counts[kind] = self.counts.get(kind, 0) + 1
        return True

    def attitude_age(self, now: float) -> float:
        return now - self.attitude.t if self.attitude is not None else math.inf

    def position_age(self, now: float) -> float:
        return now - self.position.t if self.position is not None else math.inf
