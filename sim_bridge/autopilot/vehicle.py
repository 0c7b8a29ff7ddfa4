"""What an emulated autopilot knows of its vehicle: the thrust model and a state sample."""

from __future__ import annotations

from collections.abc import Callable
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


class VehicleSample:
    """One vehicle's state as its estimator would report it (NED, body FRD).

    ``specific_force`` (the accelerometer, body FRD, m/s^2) may be given as a
    zero-argument function: it costs a dynamics evaluation and few consumers need it.
    """

    __slots__ = ("position", "velocity", "quat", "omega", "motor_thrust", "on_ground", "_sf")

    def __init__(self, position: np.ndarray, velocity: np.ndarray, quat: np.ndarray,
                 omega: np.ndarray, specific_force: np.ndarray | Callable[[], np.ndarray],
                 motor_thrust: np.ndarray, on_ground: bool = False) -> None:
        self.position = position
        self.velocity = velocity
        self.quat = quat  # (w, x, y, z) body -> NED
        self.omega = omega  # body rates, rad/s
        self.motor_thrust = motor_thrust  # (4,) N
        self.on_ground = on_ground  # resting on the plant's ground (load-free plant)
        self._sf = specific_force

    @property
    def specific_force(self) -> np.ndarray:
        if callable(self._sf):
            self._sf = self._sf()
        return self._sf
