"""Every vehicle's state as sensors and estimators see it, read off the plant once per
physics step: position, velocity, attitude, body rates, rotor thrusts, whether it
rests on the ground (a free body: no load, or its cable slack), and the
accelerometer's specific force (computed on demand). The emulated autopilots and the
PX4-in-the-loop sensors both read it.
"""

from __future__ import annotations

import numpy as np

from ..autopilot.vehicle import VehicleSample
from ..physics.kernel import LOAD_WIDTH, OFF_F, OFF_Q, OFF_TAUT, QUAD_WIDTH
from ..physics.rotations import quat_to_matrix
from ..plant import Plant

GROUND_EPS = 0.02  # m: a free vehicle this close to z = 0 rests on the ground


class PlantSampler:
    def __init__(self, plant: Plant) -> None:
        self.plant = plant
        self.physics = plant.physics
        self._samples: list[VehicleSample] | None = None
        self._k = -1

    def samples(self, k: int) -> list[VehicleSample]:
        """The samples at physics step ``k`` (the plant's current state; cached per k)."""
        if self._k == k and self._samples is not None:
            return self._samples
        n = self.physics.n
        blocks = self.plant.sim.state_vector[LOAD_WIDTH:].reshape(n, QUAD_WIDTH)
        motors = blocks[:, OFF_F:OFF_F + 4].copy()
        has_load = self.physics.has_load
        pos, vel, quat, omega, _, _ = self.plant.snapshot()  # whatever each cable's mode
        free = ~(blocks[:, OFF_TAUT] > 0.5) if has_load else np.ones(n, dtype=bool)
        on_ground = [bool(free[i] and pos[i][2] > -GROUND_EPS) for i in range(n)]
        q_cable = blocks[:, OFF_Q:OFF_Q + 3].copy() if self.physics.has_load else None
        self._samples = [VehicleSample(pos[i], vel[i], quat[i], omega[i],
                                       lambda i=i: self._specific_force(i, vel[i], quat[i],
                                                                        motors[i], q_cable,
                                                                        on_ground[i]),
                                       motors[i], on_ground[i]) for i in range(n)]
        self._k = k
        return self._samples

    def _specific_force(self, i: int, vel: np.ndarray, quat: np.ndarray, motors: np.ndarray,
                        q_cable: np.ndarray | None, on_ground: bool) -> np.ndarray:
        """The accelerometer: the non-gravitational forces per unit mass, body FRD.

        Rotor thrust along -z body, the airframe's drag and the cable's pull
        ``T_i q_i`` (tension at the start of the last step); the ground's reaction
        for a vehicle resting on it.
        """
        quad = self.physics.quads[i]
        R = quat_to_matrix(quat)
        ext = -quad.drag_coeff * (vel - self.physics.wind_velocity)
        if q_cable is not None:
            ext = ext + self.plant.tensions[i] * q_cable[i]
        thrust = float(motors.sum())
        if on_ground and thrust < quad.mass * self.physics.gravity:
            # resting: thrust plus the ground's push hold the weight
            return R.T @ np.array([0.0, 0.0, -self.physics.gravity])
        return np.array([0.0, 0.0, -thrust / quad.mass]) + R.T @ ext / quad.mass
