"""What an emulated autopilot knows of its vehicle: the thrust model and a state sample."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class VehicleModel:
    """Airframe facts the autopilot needs (from the physics parameters)."""

    mass: float
    motor_thrust_max: float  # N per rotor
    gravity: float

    def normalized_collective(self, motor_thrust: np.ndarray, thr_mdl_fac: float) -> float:
        """Invert ``F = F_max (f u^2 + (1 - f) u)`` for the mean rotor thrust."""
        rel = float(np.clip(np.mean(motor_thrust) / self.motor_thrust_max, 0.0, 1.0))
        f = thr_mdl_fac
        if f < 1e-9:
            return rel
        b = 1.0 - f
        return float((-b + np.sqrt(b * b + 4.0 * f * rel)) / (2.0 * f))


@dataclass
class VehicleSample:
    """One vehicle's state as its estimator would report it (NED, body FRD)."""

    position: np.ndarray
    velocity: np.ndarray
    quat: np.ndarray  # (w, x, y, z) body -> NED
    omega: np.ndarray  # body rates, rad/s
    specific_force: np.ndarray  # accelerometer, body FRD, m/s^2
    motor_thrust: np.ndarray  # (4,) N
    on_ground: bool = False  # resting on the plant's ground (load-free plant)
