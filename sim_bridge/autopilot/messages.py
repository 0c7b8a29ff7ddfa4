"""Builders of the telemetry messages from the autopilot's current sample.

Every timestamp is the autopilot's boot time (simulated time), so in lockstep
the ground station sees simulated time.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .mavlink_io import MAVLinkMessage, mavlink

if TYPE_CHECKING:
    from .px4 import EmulatedPX4

M = mavlink
EARTH_RADIUS = 6371000.0  # m, flat-earth conversion around home
SEA_LEVEL_PA, TEMP_K, LAPSE = 101325.0, 288.15, 0.0065  # ISA, for the barometer field

# AUTOPILOT_VERSION as PX4 v1.16.0 SITL reported it (the capture)
CAPABILITIES = 0xE8FF
PX4_VERSION = 0x011000FF
OS_VERSION = 0x06122CFF
SENSORS = (M.MAV_SYS_STATUS_SENSOR_3D_GYRO | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
           | M.MAV_SYS_STATUS_SENSOR_3D_MAG | M.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
           | M.MAV_SYS_STATUS_SENSOR_GPS | M.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
           | M.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION | M.MAV_SYS_STATUS_SENSOR_YAW_POSITION
           | M.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
           | M.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
           | M.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS | M.MAV_SYS_STATUS_AHRS
           | M.MAV_SYS_STATUS_SENSOR_BATTERY)
NAN21 = [math.nan] * 21


def _ms(now: float) -> int:
    return int(now * 1000.0) & 0xFFFFFFFF


def _us(now: float) -> int:
    return int(now * 1e6)


def euler(q: np.ndarray) -> tuple[float, float, float]:
    w, x, y, z = q.tolist()
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def geodetic(ap: EmulatedPX4, pos: np.ndarray) -> tuple[int, int, int]:
    """(lat 1e-7 deg, lon 1e-7 deg, alt mm AMSL) of a NED position relative to home."""
    cfg = ap.cfg
    home = ap.home
    lat = cfg.home_lat_deg + math.degrees((float(pos[0]) - float(home[0])) / EARTH_RADIUS)
    lon = cfg.home_lon_deg + math.degrees((float(pos[1]) - float(home[1]))
                                          / (EARTH_RADIUS * math.cos(math.radians(lat))))
    alt = cfg.home_alt_m - float(pos[2])
    return int(lat * 1e7), int(lon * 1e7), int(alt * 1000)


def heartbeat(ap: EmulatedPX4, now: float) -> MAVLinkMessage:
    return M.MAVLink_heartbeat_message(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4,
                                       ap.mode.base_mode(ap.armed), ap.mode.custom_mode,
                                       ap.system_status(now), 3)


def autopilot_version(ap: EmulatedPX4) -> MAVLinkMessage:
    return M.MAVLink_autopilot_version_message(
        CAPABILITIES, PX4_VERSION, PX4_VERSION, OS_VERSION, 1,
        [0, 0, 0, 0x57, 0x91, 0x53, 0xA3, 0x6E],
        [0] * 8, [0] * 8, 0, 0, 0x4955_0000_0000_0000 | ap.sysid)


def _battery_state(ap: EmulatedPX4) -> tuple[float, float, int]:
    b = ap.cfg.battery
    charge = max(b.initial_charge - ap.battery_used_ah / b.capacity_ah, 0.0)
    volts = b.cell_count * (b.cell_empty_v + (b.cell_full_v - b.cell_empty_v) * charge)
    return volts, getattr(ap, "battery_current", b.idle_current_a), int(round(100 * charge))


def build(ap: EmulatedPX4, name: str, now: float) -> MAVLinkMessage | None:
    fn = _BUILDERS.get(name)
    return None if fn is None else fn(ap, now)


def _attitude(ap, now):
    s = ap.sample
    r, p, y = euler(s.quat)
    return M.MAVLink_attitude_message(_ms(now), r, p, y, *s.omega.tolist())


def _attitude_quaternion(ap, now):
    s = ap.sample
    return M.MAVLink_attitude_quaternion_message(_ms(now), *s.quat, *s.omega, [0.0] * 4)


def _local_position(ap, now):
    s = ap.sample
    return M.MAVLink_local_position_ned_message(_ms(now), *s.position, *s.velocity)


def _odometry(ap, now):
    s = ap.sample
    return M.MAVLink_odometry_message(_us(now), M.MAV_FRAME_LOCAL_NED, M.MAV_FRAME_LOCAL_NED,
                                      *s.position, s.quat, *s.velocity, *s.omega, NAN21, NAN21,
                                      0, M.MAV_ESTIMATOR_TYPE_AUTOPILOT, 100)


def _highres_imu(ap, now):
    s = ap.sample
    alt = ap.cfg.home_alt_m - s.position[2]
    pressure = SEA_LEVEL_PA * (1.0 - LAPSE * alt / TEMP_K) ** 5.2559
    return M.MAVLink_highres_imu_message(_us(now), *s.specific_force, *s.omega, 0.0, 0.0, 0.0,
                                         pressure / 100.0, 0.0, alt, 15.0, 0x1FFF, 0)


def _global_position(ap, now):
    s = ap.sample
    lat, lon, alt = geodetic(ap, s.position)
    rel = int((float(ap.home[2]) - float(s.position[2])) * 1000)
    vx, vy, vz = (max(-32767, min(32767, int(c * 100.0))) for c in s.velocity.tolist())
    w, x, y, z = s.quat.tolist()
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    hdg = int(math.degrees(yaw) * 100) % 36000
    return M.MAVLink_global_position_int_message(_ms(now), lat, lon, alt, rel, vx, vy, vz, hdg)


def _attitude_target(ap, now):
    a = ap.actuation
    sp = ap.setpoint
    q = sp.q if sp is not None else ap.sample.quat
    rates = a.rates if a.rates is not None else np.zeros(3)
    mask = sp.type_mask if sp is not None and ap.mode.name == "OFFBOARD" else 0
    return M.MAVLink_attitude_target_message(_ms(now), mask, q, *rates,
                                             a.thrust if a.motors_on else 0.0)


def _sys_status(ap, now):
    volts, amps, pct = _battery_state(ap)
    health = SENSORS | (M.MAV_SYS_STATUS_PREARM_CHECK if ap.checks_pass(now) else 0)
    return M.MAVLink_sys_status_message(SENSORS | M.MAV_SYS_STATUS_PREARM_CHECK, SENSORS,
                                        health, 0, int(volts * 1000), int(amps * 100), pct,
                                        0, 0, 0, 0, 0, 0)


def _extended_sys_state(ap, now):
    return M.MAVLink_extended_sys_state_message(M.MAV_VTOL_STATE_UNDEFINED, ap.landed_state)


def _battery_status(ap, now):
    b = ap.cfg.battery
    volts, amps, pct = _battery_state(ap)
    cells = [int(volts / b.cell_count * 1000)] * min(b.cell_count, 10)
    cells += [65535] * (10 - len(cells))
    return M.MAVLink_battery_status_message(0, M.MAV_BATTERY_FUNCTION_ALL, M.MAV_BATTERY_TYPE_LIPO,
                                            32767, cells, int(amps * 100),
                                            int(ap.battery_used_ah * 1000), -1, pct)


def _system_time(ap, now):
    return M.MAVLink_system_time_message(ap.unix_epoch_us + _us(now), _ms(now))


def _home_position(ap, now):
    lat, lon, alt = geodetic(ap, ap.home)
    return M.MAVLink_home_position_message(lat, lon, alt, *ap.home, [1.0, 0.0, 0.0, 0.0],
                                           0.0, 0.0, 0.0, _us(now))


def _timesync(ap, now):
    return M.MAVLink_timesync_message(0, int(now * 1e9))


_BUILDERS = {
    "HEARTBEAT": heartbeat,
    "ATTITUDE": _attitude,
    "ATTITUDE_QUATERNION": _attitude_quaternion,
    "LOCAL_POSITION_NED": _local_position,
    "ODOMETRY": _odometry,
    "HIGHRES_IMU": _highres_imu,
    "GLOBAL_POSITION_INT": _global_position,
    "ATTITUDE_TARGET": _attitude_target,
    "SYS_STATUS": _sys_status,
    "EXTENDED_SYS_STATE": _extended_sys_state,
    "BATTERY_STATUS": _battery_status,
    "SYSTEM_TIME": _system_time,
    "HOME_POSITION": _home_position,
    "TIMESYNC": _timesync,
}
