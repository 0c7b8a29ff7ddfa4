"""Airframe profiles agree with the simulator: the rate-response time constant the
ground station compensates is what the emulated PX4 rate loop and motors give."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gcs.link.thrust_model import ThrustModel
from gcs.mission.airframe import AirframeSpec
from gcs.mission.loader import DEFAULT_PROFILES_DIR, read_mapping
from sim_bridge.autopilot.rate_loop import RateLoopParams
from sim_bridge.physics import FreeState, PhysicsParams, QuadrotorParams
from sim_bridge.plant import Plant

ROOT = Path(__file__).resolve().parents[2]

PROFILES = sorted((DEFAULT_PROFILES_DIR / "airframes").glob("*.yaml"))


@pytest.mark.parametrize("path", PROFILES, ids=lambda p: p.stem)
def test_rate_response_time_constant_matches_the_emulated_loop(path: Path) -> None:
    a = AirframeSpec.model_validate(read_mapping(path))
    quad = QuadrotorParams(mass=a.mass, inertia=np.diag(a.inertia), arm_length=a.arm_length,
                           cable_length=1.0, motor_thrust_max=a.motor.thrust_max_n,
                           motor_time_constant=a.motor.time_constant_s,
                           yaw_moment_coeff=a.motor.yaw_moment_coeff_m)
    physics = PhysicsParams(quads=(quad,), load_mass=None)
    loop = RateLoopParams().with_px4_param("THR_MDL_FAC", a.thrust_model.thr_mdl_fac)
    for name, value in a.rate_loop.overrides().items():
        loop = loop.with_px4_param(name, value)
    hover = a.mass * physics.gravity
    state = FreeState(x_quads=np.array([[0.0, 0.0, -10.0]]), v_quads=np.zeros((1, 3)),
                      quat=np.array([[1.0, 0, 0, 0]]), omega=np.zeros((1, 3)),
                      motor_thrust=np.full((1, 4), hover / 4))
    thrust = ThrustModel(a.max_thrust_n, a.thrust_model.thr_mdl_fac).normalized(hover)
    for axis in (0, 1):
        plant = Plant(physics, [loop], state)
        step = np.zeros(3)
        step[axis] = 0.3
        rates = []
        for _ in range(250):
            plant.set_rate_setpoint(0, step, thrust)
            plant.advance(1)
            rates.append(plant.body_rates()[0, axis])
        # first-order equivalent: the area between the step and the response
        tau = float(np.sum(1.0 - np.array(rates) / 0.3) * physics.dt)
        assert tau == pytest.approx(a.rate_response_time_constant_s, rel=0.25), (axis, tau)


def test_an_airframe_s_attitude_gains_reach_the_emulated_and_the_real_px4(tmp_path) -> None:
    """``attitude_loop`` (MC_ROLL_P ...) closes attitude mode on board: the embedded
    bridge's emulated PX4 takes it, and so do real PX4's parameters (``--px4``)."""
    import copy

    import yaml

    from gcs.app.fly_setup import bridge_setup, fly_views
    from gcs.mission import load_mission
    from sim_bridge.px4.sitl import airframe_params

    raw = yaml.safe_load((ROOT / "mission_configs" / "paper-circle.yaml").read_text())
    airframe = yaml.safe_load((ROOT / "mission_configs" / "profiles" / "airframes" /
                               "x500.yaml").read_text())
    airframe["attitude_loop"] = {"MC_ROLL_P": 12.0, "MC_PITCH_P": 11.0}
    raw["vehicles"] = [dict(v, airframe=copy.deepcopy(airframe)) for v in raw["vehicles"]]
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(raw))
    spec = load_mission(path)
    fv = fly_views(spec)
    config = bridge_setup(spec, fv)[0]
    pc = config.autopilots[1].position_control
    assert (pc.mc_roll_p, pc.mc_pitch_p, pc.mc_yaw_p) == (12.0, 11.0, 2.8)  # yaw: PX4's
    params = airframe_params(fv.physics.quads[0], fv.physics.gravity, fv.rate_loops[0])
    params.update(spec.vehicles[0].airframe.attitude_loop.overrides())
    assert params["MC_ROLL_P"] == 12.0 and params["MC_PITCH_P"] == 11.0
    assert "MC_YAW_P" not in params
