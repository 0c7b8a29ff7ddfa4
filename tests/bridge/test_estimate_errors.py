"""The emulated autopilot's estimate errors and gyro noise (identified against real PX4
in the loop, docs/px4.md): their statistics against the closed forms of the models."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from sim_bridge.autopilot.estimate import EstimateErrorParams, EstimateErrors, rotated
from sim_bridge.autopilot.rate_loop import RateLoopParams
from sim_bridge.physics import FreeState, PhysicsParams, QuadrotorParams
from sim_bridge.plant import Plant


def test_each_error_is_a_gauss_markov_process_of_its_std_and_time_constant() -> None:
    p = EstimateErrorParams(position_std_m=(0.07, 0.09, 0.05), position_tau_s=1.9,
                            attitude_std_rad=(0.017, 0.008, 0.09), attitude_tau_s=2.4)
    errors = EstimateErrors([p], seed=3)
    dt, n = 0.01, 200_000  # 2000 s, about a thousand correlation times
    pos = np.empty((n, 3))
    for k in range(n):
        errors.at(k * dt)
        pos[k] = errors.position[0]
    np.testing.assert_allclose(pos.std(axis=0), p.position_std_m, rtol=0.1)
    lag = int(round(1.9 / dt))  # the autocorrelation at one time constant: 1/e
    rho = [np.corrcoef(pos[:-lag, a], pos[lag:, a])[0, 1] for a in range(3)]
    np.testing.assert_allclose(rho, math.exp(-1.0), atol=0.06)
    # smooth, as EKF2's position error is: its 20 ms increments are 2-3 % of its std
    # (a first-order process of the same tau: sqrt(2 (1 - exp(-0.02 / 1.9))) = 14.5 %)
    step = pos[2:] - pos[:-2]
    assert np.all(step.std(axis=0) / pos.std(axis=0) < 0.05)
    assert np.all(errors.velocity == 0.0)  # zero std: no error


def test_an_attitude_error_is_a_small_rotation_in_the_body_frame() -> None:
    q = Rotation.from_euler("xyz", [0.2, -0.3, 1.0])
    quat = q.as_quat()[[3, 0, 1, 2]]
    err = np.array([0.01, -0.02, 0.05])
    expected = (q * Rotation.from_rotvec(err)).as_quat()[[3, 0, 1, 2]]
    expected *= np.sign(expected[0])
    np.testing.assert_allclose(rotated(quat, err), expected, atol=1e-12)


def test_the_emulated_gyro_reads_low_passed_white_noise_of_the_given_density() -> None:
    quad = QuadrotorParams(mass=1.0, inertia=[0.025, 0.025, 0.03], arm_length=0.28,
                           cable_length=None, motor_thrust_max=5.0)
    physics = PhysicsParams(quads=(quad,), load_mass=None, ground=False)
    free = FreeState(x_quads=np.array([[0.0, 0.0, -5.0]]), v_quads=np.zeros((1, 3)),
                     quat=np.array([[1.0, 0, 0, 0]]), omega=np.zeros((1, 3)),
                     motor_thrust=np.full((1, 4), 9.80665 / 4))
    plant = Plant(physics, [RateLoopParams()], free)
    std, cutoff = np.array([[0.14, 0.07, 0.03]]), 40.0
    plant.set_gyro_noise(std, cutoff)
    reads = []
    for _ in range(20_000):
        plant.advance(1)
        reads.append(plant.gyro_error[0])
    reads = np.array(reads)
    dt = physics.dt
    alpha = dt / (dt + 1.0 / (2 * math.pi * cutoff))
    # white noise of std * sqrt(0.004 / dt) per step, through e += alpha (w - e)
    expected = std[0] * math.sqrt(0.004 / dt) * math.sqrt(alpha / (2.0 - alpha))
    np.testing.assert_allclose(reads.std(axis=0), expected, rtol=0.08)
