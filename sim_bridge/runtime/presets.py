"""Ready-made plants for tests, benchmarks and demos (the mission layer builds the
real ones): PX4 SITL's SIH quadrotor on flat ground, and a hovering formation
carrying a load."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..autopilot.config import AutopilotConfig
from ..autopilot.modes import Mode
from ..autopilot.rate_loop import RateLoopParams
from ..physics import PhysicsParams, QuadrotorParams, hover_state
from ..physics.state import ground_state
from .config import BridgeConfig, MocapConfig


def sih_quad(cable_length: float | None = None) -> QuadrotorParams:
    """PX4 SIH quadx defaults: SIH_MASS 1 kg, SIH_T_MAX 5 N per rotor, SIH_KDV 1 N s/m."""
    return QuadrotorParams(mass=1.0, inertia=np.diag([0.025, 0.025, 0.03]), arm_length=0.2,
                           cable_length=cable_length, motor_thrust_max=5.0, drag_coeff=1.0)


@dataclass
class Setup:
    config: BridgeConfig
    physics: PhysicsParams
    rate_loops: list[RateLoopParams]
    state: object

    def args(self) -> tuple:
        return self.config, self.physics, self.rate_loops, self.state


def ground_vehicles(n: int, port_base: int = 14580, remote_base: int = 14540, sysid_start: int = 1,
                    spacing: float = 2.0, **autopilot_kw) -> Setup:
    """n load-free SIH quads, disarmed on the ground in AUTO.LOITER, as PX4 SITL boots."""
    physics = PhysicsParams(quads=tuple(sih_quad() for _ in range(n)), load_mass=None)
    x = np.array([[0.0, spacing * i, 0.0] for i in range(n)])
    aps = tuple(AutopilotConfig(sysid=sysid_start + i, instance=i, offboard_port=port_base + i,
                                offboard_remote_port=remote_base + i, initial_armed=False,
                                ground_start=True, initial_mode=Mode.AUTO_LOITER, **autopilot_kw)
                for i in range(n))
    return Setup(BridgeConfig(autopilots=aps, mocap=None), physics,
                 [RateLoopParams() for _ in range(n)], ground_state(physics, x))


def carrying_formation(n: int = 3, port_base: int = 14580, remote_base: int = 14540,
                       mocap_port: int = 14600, load_mass: float = 0.5,
                       cable_length: float = 1.0, tilt_deg: float = 30.0,
                       altitude: float = 5.0, **autopilot_kw) -> Setup:
    """n quads evenly around a hanging load, armed and holding in AUTO.LOITER."""
    quad = replace(sih_quad(cable_length), motor_thrust_max=8.0)
    physics = PhysicsParams(quads=tuple(quad for _ in range(n)), load_mass=load_mass)
    tilt = np.deg2rad(tilt_deg)
    az = 2 * np.pi * np.arange(n) / n
    q = np.column_stack([-np.sin(tilt) * np.cos(az), -np.sin(tilt) * np.sin(az),
                         np.full(n, np.cos(tilt))])
    state = hover_state(physics, np.array([0.0, 0.0, -altitude]), q)
    aps = tuple(AutopilotConfig(sysid=1 + i, instance=i, offboard_port=port_base + i,
                                offboard_remote_port=remote_base + i, **autopilot_kw)
                for i in range(n))
    mocap = MocapConfig(port=mocap_port, remote_port=remote_base)
    return Setup(BridgeConfig(autopilots=aps, mocap=mocap), physics,
                 [RateLoopParams() for _ in range(n)], state)
