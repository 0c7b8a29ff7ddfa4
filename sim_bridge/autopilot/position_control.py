"""A simple PX4-like position controller for the emulated non-offboard modes.

LOITER, POSCTL (failsafe, no sticks), LAND, RTL and TAKEOFF all fly through it:
position P -> velocity PID (acceleration units, as PX4's ``PositionControl``)
-> normalized thrust vector with the hover thrust -> attitude P (reduced
geometric error) -> body-rate setpoint and collective thrust for the rate loop.
The velocity integrator starts "bumpless" from the thrust the vehicle is giving
when the mode engages, so a vehicle carrying a cable takes its share of the load
at once (PX4's hover-thrust estimator plays that part on a real vehicle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..physics.rotations import quat_to_matrix, rotation_with_z_axis

E3 = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class PositionControlParams:
    """Gains and limits with PX4's names (lower-cased) and defaults."""

    mpc_xy_p: float = 0.95
    mpc_z_p: float = 1.0
    mpc_xy_vel_p_acc: float = 1.8
    mpc_xy_vel_i_acc: float = 0.4
    mpc_xy_vel_d_acc: float = 0.2
    mpc_z_vel_p_acc: float = 4.0
    mpc_z_vel_i_acc: float = 2.0
    mpc_z_vel_d_acc: float = 0.0
    mpc_xy_vel_max: float = 5.0  # m/s (PX4 MPC_XY_CRUISE)
    mpc_z_vel_max_up: float = 3.0
    mpc_z_vel_max_dn: float = 1.5
    mpc_tiltmax_air: float = 45.0  # deg
    mc_roll_p: float = 6.5
    mc_pitch_p: float = 6.5
    mc_yaw_p: float = 2.8
    mc_rollrate_max: float = 220.0  # deg/s
    mc_yawrate_max: float = 200.0  # deg/s
    mpc_thr_max: float = 1.0

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not np.isfinite(value) or value < 0.0:
                raise ValueError(f"position_control.{name}: must be finite and >= 0, got {value!r}")


def yaw_of(quat: np.ndarray) -> float:
    w, x, y, z = quat
    return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


class PositionController:
    """State: the velocity integrator (m/s^2, NED) and the previous velocity."""

    def __init__(self, params: PositionControlParams, gravity: float) -> None:
        self.p = params
        self.g = gravity
        self.integral = np.zeros(3)
        self._prev_vel: np.ndarray | None = None

    def reset(self, thrust_now: np.ndarray, hover_thrust: float,
              accel_now: np.ndarray | None = None) -> None:
        """Bumpless start from the normalized thrust vector now applied (NED, up is -z)
        and the acceleration it gives: the integrator takes what holds the vehicle still."""
        self.integral = np.asarray(thrust_now, dtype=float) * (self.g / hover_thrust) + self.g * E3
        if accel_now is not None:
            self.integral -= accel_now
        self._prev_vel = None

    def thrust_vector(self, dt: float, pos: np.ndarray, vel: np.ndarray, pos_sp: np.ndarray,
                      vel_ff: np.ndarray, hover_thrust: float, vz_sp: float | None = None,
                      ) -> np.ndarray:
        """Normalized thrust vector (NED) for a position setpoint.

        ``vz_sp`` given: the vertical axis tracks that speed (down positive) and
        ignores ``pos_sp[2]`` (LAND, the no-stick POSCTL sink).
        """
        p = self.p
        v_sp = np.empty(3)
        v_sp[:2] = p.mpc_xy_p * (pos_sp[:2] - pos[:2]) + vel_ff[:2]
        speed = float(np.hypot(v_sp[0], v_sp[1]))
        if speed > p.mpc_xy_vel_max:
            v_sp[:2] *= p.mpc_xy_vel_max / speed
        v_sp[2] = (p.mpc_z_p * (pos_sp[2] - pos[2]) + vel_ff[2]) if vz_sp is None else vz_sp
        v_sp[2] = min(max(v_sp[2], -p.mpc_z_vel_max_up), p.mpc_z_vel_max_dn)
        err = v_sp - vel
        dv = np.zeros(3) if self._prev_vel is None else (vel - self._prev_vel) / dt
        self._prev_vel = vel.copy()
        kp = np.array([p.mpc_xy_vel_p_acc, p.mpc_xy_vel_p_acc, p.mpc_z_vel_p_acc])
        ki = np.array([p.mpc_xy_vel_i_acc, p.mpc_xy_vel_i_acc, p.mpc_z_vel_i_acc])
        kd = np.array([p.mpc_xy_vel_d_acc, p.mpc_xy_vel_d_acc, p.mpc_z_vel_d_acc])
        acc_sp = kp * err + self.integral - kd * dv
        thr = (acc_sp - self.g * E3) * (hover_thrust / self.g)
        # tilt limit, then magnitude limit (PX4 keeps the vertical part first)
        up = max(-thr[2], 1e-3)
        horiz = float(np.hypot(thr[0], thr[1]))
        max_h = up * np.tan(np.deg2rad(p.mpc_tiltmax_air))
        if horiz > max_h:
            thr[:2] *= max_h / horiz
        norm = float(np.linalg.norm(thr))
        saturated = norm > p.mpc_thr_max
        if saturated:
            thr *= p.mpc_thr_max / norm
        else:
            self.integral += ki * err * dt  # no wind-up while saturated
        return thr

    def attitude_rates(self, quat: np.ndarray, thr: np.ndarray, yaw_sp: float,
                       thr_min: float) -> tuple[np.ndarray, float]:
        """Body rates (FRD) and collective normalized thrust that realize ``thr``."""
        norm = float(np.linalg.norm(thr))
        b3_d = -thr / norm if norm > 1e-6 else np.array([0.0, 0.0, -1.0])
        # rotation_with_z_axis gives the body z axis: FRD z points along -thrust
        R_d = rotation_with_z_axis(b3_d, yaw_sp)
        return self.rates_towards(quat, R_d), self._collective(quat, thr, thr_min)

    def rates_towards(self, quat: np.ndarray, R_d: np.ndarray) -> np.ndarray:
        p = self.p
        R = quat_to_matrix(quat)
        E = R_d.T @ R - R.T @ R_d
        e_R = 0.5 * np.array([E[2, 1], E[0, 2], E[1, 0]])
        rates = -np.array([p.mc_roll_p, p.mc_pitch_p, p.mc_yaw_p]) * e_R
        lim = np.deg2rad([p.mc_rollrate_max, p.mc_rollrate_max, p.mc_yawrate_max])
        return np.clip(rates, -lim, lim)

    @staticmethod
    def _collective(quat: np.ndarray, thr: np.ndarray, thr_min: float) -> float:
        b3 = quat_to_matrix(quat)[:, 2]
        return float(min(max(-(thr @ b3), thr_min), 1.0))
