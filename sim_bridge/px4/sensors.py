"""PX4's simulator sensors from the plant's state: HIL_SENSOR and HIL_GPS.

What PX4 v1.16 requires (``px4-sitl-1.16-hil-behaviour.md`` sections 3 and 6; PX4
``SimulatorMavlink.cpp``): accelerometer (specific force, m/s^2, body FRD), gyro
(rad/s, FRD), magnetometer (gauss, FRD) and barometer (hPa, with ``pressure_alt``
and ``temperature``: every bit of a group in ``fields_updated``), and a 3-D GPS fix
(10 Hz); without the magnetometer, the barometer or GPS it never arms.

The field and the place are those of the recorded session (lat 40.0, lon -74.3:
PX4's own magnetic model there, declination -11.95 deg, inclination 65.12 deg,
0.506 G), so PX4's check of the field against its model passes. Positions are
NED about the home point on a flat Earth (the missions span metres). Noise is
seeded, by default at the levels of a good IMU; ``SensorConfig.sih()`` gives PX4
SIH's far larger, vibration-like levels while the rotors turn (with them the real
firmware on our physics flies as it does on SIH: docs/px4.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..autopilot.mavlink_io import MAVLinkMessage, mavlink
from ..autopilot.vehicle import VehicleSample
from ..physics.rotations import quat_to_matrix

# HIL_SENSOR fields_updated: accel 0x007, gyro 0x038, mag 0x1C0, baro 0x1A00 (PX4 needs
# abs_pressure, pressure_alt and temperature together)
FIELDS_IMU_MAG_BARO = 0x0007 | 0x0038 | 0x01C0 | 0x1A00
EARTH_RADIUS_M = 6_378_137.0
GPS_COG_UNKNOWN = 65535


@dataclass(frozen=True)
class SensorConfig:
    """home: lat, lon (deg), altitude (m MSL) of NED's origin. mag_*: Earth's field
    there. *_noise: standard deviations (SIH's when the rotors turn). gps_rate_hz."""

    home_lat_deg: float = 40.0
    home_lon_deg: float = -74.3
    home_alt_m: float = 0.0
    mag_declination_deg: float = -11.95
    mag_inclination_deg: float = 65.12
    mag_strength_gauss: float = 0.506
    accel_noise: tuple[float, float, float] = (0.05, 0.05, 0.05)  # m/s^2
    gyro_noise: tuple[float, float, float] = (0.005, 0.005, 0.005)  # rad/s
    # while the rotors thrust (None: as at rest); PX4 SIH's vibration-like levels: sih()
    accel_noise_thrusting: tuple[float, float, float] | None = None
    gyro_noise_thrusting: tuple[float, float, float] | None = None
    mag_noise_gauss: float = 0.002
    baro_noise_hpa: float = 0.01
    gps_noise_m: float = 0.0
    gps_rate_hz: float = 10.0
    temperature_c: float = 15.0

    @classmethod
    def sih(cls) -> SensorConfig:
        """PX4 SIH's IMU noise (``simulator_sih/sih.cpp``): accelerometer 0.1 and gyro
        0.01 at rest, (0.5, 1.7, 1.4) m/s^2 and (0.14, 0.07, 0.03) rad/s while thrusting."""
        return cls(accel_noise=(0.1, 0.1, 0.1), gyro_noise=(0.01, 0.01, 0.01),
                   accel_noise_thrusting=(0.5, 1.7, 1.4),
                   gyro_noise_thrusting=(0.14, 0.07, 0.03))

    def field_ned(self) -> np.ndarray:
        d = math.radians(self.mag_declination_deg)
        i = math.radians(self.mag_inclination_deg)
        h = self.mag_strength_gauss * math.cos(i)
        return np.array([h * math.cos(d), h * math.sin(d),
                         self.mag_strength_gauss * math.sin(i)])


def isa_pressure_hpa(altitude_m: float) -> float:
    """The International Standard Atmosphere's pressure at an altitude (troposphere)."""
    return 1013.25 * (1.0 - 2.25577e-5 * altitude_m) ** 5.25588


class Sensors:
    """One vehicle's sensor messages (``rng``: seeded, one per vehicle)."""

    def __init__(self, cfg: SensorConfig, rng: np.random.Generator) -> None:
        self.cfg = cfg
        self.rng = rng
        self._field = cfg.field_ned()
        self._gps_period_us = int(round(1e6 / cfg.gps_rate_hz))
        self._next_gps_us = 0
        self._m_per_deg_lat = math.pi * EARTH_RADIUS_M / 180.0
        self._m_per_deg_lon = self._m_per_deg_lat * math.cos(math.radians(cfg.home_lat_deg))

    def hil_sensor(self, t_us: int, s: VehicleSample) -> MAVLinkMessage:
        cfg = self.cfg
        R = quat_to_matrix(s.quat)
        an, gn = cfg.accel_noise, cfg.gyro_noise
        if float(np.sum(s.motor_thrust)) > 0.0:
            an = cfg.accel_noise_thrusting or an
            gn = cfg.gyro_noise_thrusting or gn
        acc = s.specific_force + self.rng.normal(0.0, an)
        gyro = s.omega + self.rng.normal(0.0, gn)
        mag = R.T @ self._field + self.rng.normal(0.0, cfg.mag_noise_gauss, 3)
        alt = cfg.home_alt_m - float(s.position[2])
        pressure = isa_pressure_hpa(alt) + float(self.rng.normal(0.0, cfg.baro_noise_hpa))
        return mavlink.MAVLink_hil_sensor_message(
            t_us, float(acc[0]), float(acc[1]), float(acc[2]), float(gyro[0]), float(gyro[1]),
            float(gyro[2]), float(mag[0]), float(mag[1]), float(mag[2]), pressure, 0.0, alt,
            cfg.temperature_c, FIELDS_IMU_MAG_BARO, 0)

    def hil_gps(self, t_us: int, s: VehicleSample) -> MAVLinkMessage | None:
        """The GPS fix if one is due at ``t_us`` (``gps_rate_hz``), else None."""
        if t_us < self._next_gps_us:
            return None
        self._next_gps_us = max(self._next_gps_us + self._gps_period_us, t_us)
        cfg = self.cfg
        x = s.position + (self.rng.normal(0.0, cfg.gps_noise_m, 3) if cfg.gps_noise_m else 0.0)
        v = s.velocity
        lat = cfg.home_lat_deg + float(x[0]) / self._m_per_deg_lat
        lon = cfg.home_lon_deg + float(x[1]) / self._m_per_deg_lon
        ground = math.hypot(float(v[0]), float(v[1]))
        cog = (GPS_COG_UNKNOWN if ground < 0.1 else
               int(round(math.degrees(math.atan2(float(v[1]), float(v[0]))) % 360.0 * 100)))
        return mavlink.MAVLink_hil_gps_message(
            t_us, 3, int(round(lat * 1e7)), int(round(lon * 1e7)),
            int(round((cfg.home_alt_m - float(x[2])) * 1000.0)), 30, 40,
            int(round(ground * 100.0)), int(round(float(v[0]) * 100.0)),
            int(round(float(v[1]) * 100.0)), int(round(float(v[2]) * 100.0)), cog, 10, 0, 0)
