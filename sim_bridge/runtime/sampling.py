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
        self._vel: np.ndarray | None = None  # the velocities sampled at step ``_k``

    def samples(self, k: int) -> list[VehicleSample]:
        """The samples at physics step ``k`` (the plant's current state; cached per k)."""
        if self._k == k and self._samples is not None:
            return self._samples
        n = self.physics.n
        blocks = self.plant.sim.state_vector[LOAD_WIDTH:].reshape(n, QUAD_WIDTH)
        motors = blocks[:, OFF_F:OFF_F + 4].copy()
        has_load = self.physics.has_load
        pos, vel, quat, omega, _, _ = self.plant.snapshot()  # whatever each cable's mode
        omega = omega + self.plant.gyro_error  # the gyro's reading (the true rates if ideal)
        free = ~(blocks[:, OFF_TAUT] > 0.5) if has_load else np.ones(n, dtype=bool)
        on_ground = [bool(free[i] and pos[i][2] > -GROUND_EPS) for i in range(n)]
        q_cable = blocks[:, OFF_Q:OFF_Q + 3].copy() if self.physics.has_load else None
        # the mean acceleration since the last sample, where there is one
        span = (k - self._k) * self.physics.dt
        mean_acc = ((vel - self._vel) / span if self._vel is not None and span > 0.0
                    else None)
        self._samples = [VehicleSample(pos[i], vel[i], quat[i], omega[i],
                                       lambda i=i: self._specific_force(
                                           i, vel[i], quat[i], motors[i], q_cable,
                                           on_ground[i],
                                           None if mean_acc is None else mean_acc[i]),
                                       motors[i], on_ground[i]) for i in range(n)]
        self._k, self._vel = k, vel
        return self._samples

    def _specific_force(self, i: int, vel: np.ndarray, quat: np.ndarray, motors: np.ndarray,
                        q_cable: np.ndarray | None, on_ground: bool,
                        mean_acc: np.ndarray | None = None) -> np.ndarray:
        """The accelerometer: the non-gravitational forces per unit mass, body FRD.

        As an IMU's delta-velocity gives it: the mean acceleration since the last sample
        less gravity, ``R^T (dv/dt - g e3)``, which takes in every force, the jerks of a
        cable snapping taut and the ground's reaction too. For the first sample (none
        before it): rotor thrust along -z body, the airframe's drag and the cable's pull
        ``T_i q_i`` (tension at the start of the last step); the ground's reaction for a
        vehicle resting on it.
        """
        R = quat_to_matrix(quat)
        if mean_acc is not None:
            return R.T @ (mean_acc - np.array([0.0, 0.0, self.physics.gravity]))
        quad = self.physics.quads[i]
        ext = -quad.drag_coeff * (vel - self.physics.wind_velocity)
        if q_cable is not None:
            ext = ext + self.plant.tensions[i] * q_cable[i]
        thrust = float(motors.sum())
        if on_ground and thrust < quad.mass * self.physics.gravity:
            # resting: thrust plus the ground's push hold the weight
            return R.T @ np.array([0.0, 0.0, -self.physics.gravity])
        return np.array([0.0, 0.0, -thrust / quad.mass]) + R.T @ ext / quad.mass
