"""Schema of the reusable profiles: airframes (vehicle + PX4 rate loop) and loads.

A mission names a profile (``airframe: x500``) or writes one inline; profiles live
in ``mission_configs/profiles/{airframes,loads}/<name>.yaml``.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from .types import (
    Fraction,
    Length,
    Mass,
    NonNegativeReal,
    PositiveReal,
    PositiveVec3,
    Seconds,
    Section,
)


class MotorSpec(Section):
    """One rotor: thrust limits (N), first-order lag (s), yaw moment per newton (m)."""

    thrust_max_n: PositiveReal
    thrust_min_n: NonNegativeReal = 0.0
    time_constant_s: Seconds = 0.03
    yaw_moment_coeff_m: NonNegativeReal = 0.016

    @model_validator(mode="after")
    def _limits_ordered(self) -> MotorSpec:
        if self.thrust_min_n >= self.thrust_max_n:
            raise ValueError("thrust_min_n must be below thrust_max_n")
        return self


class ThrustModelSpec(Section):
    """PX4's thrust curve: rotor thrust = thrust_max * (f u^2 + (1 - f) u), f = THR_MDL_FAC."""

    thr_mdl_fac: Fraction = 0.0


class RateLoopSpec(Section):
    """PX4 multicopter rate-controller parameters; unset ones keep PX4's defaults."""

    MC_ROLLRATE_P: NonNegativeReal | None = None
    MC_ROLLRATE_I: NonNegativeReal | None = None
    MC_ROLLRATE_D: NonNegativeReal | None = None
    MC_ROLLRATE_FF: NonNegativeReal | None = None
    MC_ROLLRATE_K: PositiveReal | None = None
    MC_PITCHRATE_P: NonNegativeReal | None = None
    MC_PITCHRATE_I: NonNegativeReal | None = None
    MC_PITCHRATE_D: NonNegativeReal | None = None
    MC_PITCHRATE_FF: NonNegativeReal | None = None
    MC_PITCHRATE_K: PositiveReal | None = None
    MC_YAWRATE_P: NonNegativeReal | None = None
    MC_YAWRATE_I: NonNegativeReal | None = None
    MC_YAWRATE_D: NonNegativeReal | None = None
    MC_YAWRATE_FF: NonNegativeReal | None = None
    MC_YAWRATE_K: PositiveReal | None = None
    MC_RR_INT_LIM: NonNegativeReal | None = None
    MC_PR_INT_LIM: NonNegativeReal | None = None
    MC_YR_INT_LIM: NonNegativeReal | None = None
    IMU_DGYRO_CUTOFF: PositiveReal | None = None

    def overrides(self) -> dict[str, float]:
        """Only the parameters the file sets (PX4 names)."""
        return {k: v for k, v in self.model_dump().items() if v is not None}


class AttitudeLoopSpec(Section):
    """PX4 multicopter attitude-controller gains (the P law on the attitude error that
    closes ``controller.setpoint_mode: attitude`` on board); unset ones keep PX4's
    defaults. The emulated PX4 and real PX4 (``--px4``) both take them."""

    MC_ROLL_P: NonNegativeReal | None = None
    MC_PITCH_P: NonNegativeReal | None = None
    MC_YAW_P: NonNegativeReal | None = None

    def overrides(self) -> dict[str, float]:
        """Only the parameters the file sets (PX4 names)."""
        return {k: v for k, v in self.model_dump().items() if v is not None}


class ImuSpec(Section):
    """The emulated autopilot's gyro (the embedded bridge): white noise of
    ``gyro_noise_std_rad_s`` per axis on each 4 ms sample, low-passed at
    ``gyro_cutoff_hz`` (PX4's IMU_GYRO_CUTOFF); its rate loop and the rates it reports
    see it. Rotors on a real frame shake its IMU (PX4 SIH models it by noise)."""

    gyro_noise_std_rad_s: tuple[NonNegativeReal, NonNegativeReal, NonNegativeReal] = (
        0.0, 0.0, 0.0)
    gyro_cutoff_hz: PositiveReal = 40.0


class EstimateErrorSpec(Section):
    """The emulated autopilot's state estimate errors (the embedded bridge): per axis a
    Gauss-Markov process of that standard deviation and correlation time, added to the
    truth it reports (``sim_bridge.autopilot.estimate``). Zero: it reports the truth."""

    position_std_m: tuple[NonNegativeReal, NonNegativeReal, NonNegativeReal] = (0.0, 0.0, 0.0)
    position_tau_s: PositiveReal = 2.0
    velocity_std_mps: tuple[NonNegativeReal, NonNegativeReal, NonNegativeReal] = (
        0.0, 0.0, 0.0)
    velocity_tau_s: PositiveReal = 2.0
    attitude_std_deg: tuple[NonNegativeReal, NonNegativeReal, NonNegativeReal] = (
        0.0, 0.0, 0.0)  # roll, pitch, yaw (body)
    attitude_tau_s: PositiveReal = 2.0


class AirframeSpec(Section):
    """A quad-X airframe: rigid body, rotors, thrust curve and its PX4 rate loop."""

    description: str = ""
    mass: Mass
    inertia: PositiveVec3  # diagonal of the body-FRD inertia, kg m^2
    arm_length: Length
    # propeller radius, m: a vehicle's footprint is arm_length + rotor_radius (the
    # separation preflight and monitor; 0: the arms alone)
    rotor_radius: NonNegativeReal = 0.0
    motor: MotorSpec
    thrust_model: ThrustModelSpec = Field(default_factory=ThrustModelSpec)
    drag_coeff: NonNegativeReal = 0.0  # N s/m, linear airframe drag
    rate_loop: RateLoopSpec = Field(default_factory=RateLoopSpec)
    attitude_loop: AttitudeLoopSpec = Field(default_factory=AttitudeLoopSpec)
    # First-order time constant (s) of the closed-loop body-rate response with this
    # rate loop (identified by a step, tests/mission/test_profiles.py); the ground
    # station's latency compensation uses it.
    rate_response_time_constant_s: Seconds = 0.03
    imu: ImuSpec = Field(default_factory=ImuSpec)
    estimate_error: EstimateErrorSpec = Field(default_factory=EstimateErrorSpec)

    @property
    def footprint_radius_m(self) -> float:
        """Centre to the outer edge of a rotor disc."""
        return self.arm_length + self.rotor_radius

    @property
    def max_thrust_n(self) -> float:
        """Collective thrust at full command (four rotors)."""
        return 4.0 * self.motor.thrust_max_n

    @property
    def min_thrust_n(self) -> float:
        return 4.0 * self.motor.thrust_min_n


class LoadSpec(Section):
    """A point-mass load (the paper's model)."""

    description: str = ""
    mass: Mass
    drag_coeff: NonNegativeReal = 0.0  # N s/m, linear drag on the load
