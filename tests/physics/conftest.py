import numpy as np
import pytest

from sim_bridge.physics import PhysicsParams, QuadrotorParams

GRAVITY = 9.80665


def make_quad(**overrides) -> QuadrotorParams:
    base = dict(mass=1.5, inertia=[0.02, 0.02, 0.04], arm_length=0.25, cable_length=1.0,
                motor_thrust_max=8.0)
    base.update(overrides)
    return QuadrotorParams(**base)


def two_quad_params(**overrides) -> PhysicsParams:
    return PhysicsParams(quads=(make_quad(), make_quad()), load_mass=0.5, **overrides)


def cone_directions(n: int, beta: float) -> np.ndarray:
    """n cable directions at angle beta from the vertical, evenly spread in azimuth."""
    az = 2 * np.pi * np.arange(n) / n
    return np.column_stack([np.sin(beta) * np.cos(az), np.sin(beta) * np.sin(az),
                            np.full(n, np.cos(beta))])


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
