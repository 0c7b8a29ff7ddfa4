"""A PX4-like multicopter body-rate controller and quad-X mixer.

Mirrors PX4's ``RateControl`` (``src/lib/rate_control``) with the defaults of
``mc_rate_control_params.c``: torque = K (P e + I int(e) - D d(omega)/dt) + FF sp,
the integrator limited per axis and faded for large errors, the D term on the
low-passed measured angular acceleration (IMU_DGYRO_CUTOFF). Torques and thrust
are PX4-normalized: the mixer is the pseudo-inverse of the airframe's
effectiveness with PX4's column scaling (roll/pitch columns to RMS 1/sqrt(2),
yaw to max 1, collective 1 per rotor), then desaturated by shifting the
collective and limiting yaw, as PX4's sequential desaturation does.
Per-rotor normalized command u in [0, 1] gives thrust
``motor_thrust_max * (f u^2 + (1 - f) u)`` with ``f = THR_MDL_FAC``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np
from numba import njit

# Packed row layout (one row per vehicle).
R_P, R_I, R_D, R_FF, R_INT_LIM = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12), slice(12, 15)
R_THR_FAC, R_DGYRO_HZ, R_FMAX = 15, 16, 17
R_MIX = slice(18, 34)  # (4 rotors x 4: collective, roll, pitch, yaw), row-major
R_WIDTH = 34

_P0, _I0, _D0, _FF0, _LIM0, _MIX0 = 0, 3, 6, 9, 12, 18  # starts of the slices, for Numba
_I_FADE_RATE = np.deg2rad(400.0)  # PX4: integrator fades to zero at 400 deg/s error


@dataclass(frozen=True)
class RateLoopParams:
    """PX4 rate-controller parameters (the names are PX4's, lower-cased)."""

    mc_rollrate_p: float = 0.15
    mc_rollrate_i: float = 0.2
    mc_rollrate_d: float = 0.003
    mc_rollrate_ff: float = 0.0
    mc_rollrate_k: float = 1.0
    mc_pitchrate_p: float = 0.15
    mc_pitchrate_i: float = 0.2
    mc_pitchrate_d: float = 0.003
    mc_pitchrate_ff: float = 0.0
    mc_pitchrate_k: float = 1.0
    mc_yawrate_p: float = 0.2
    mc_yawrate_i: float = 0.1
    mc_yawrate_d: float = 0.0
    mc_yawrate_ff: float = 0.0
    mc_yawrate_k: float = 1.0
    mc_rr_int_lim: float = 0.3
    mc_pr_int_lim: float = 0.3
    mc_yr_int_lim: float = 0.3
    thr_mdl_fac: float = 0.0
    imu_dgyro_cutoff: float = 30.0  # Hz

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not np.isfinite(value):
                raise ValueError(f"{f.name.upper()}: must be finite, got {value!r}")
            if value < 0.0:
                raise ValueError(f"{f.name.upper()}: must be >= 0, got {value!r}")
        if self.thr_mdl_fac > 1.0:
            raise ValueError(f"THR_MDL_FAC: must be in [0, 1], got {self.thr_mdl_fac!r}")
        if self.imu_dgyro_cutoff <= 0.0:
            raise ValueError("IMU_DGYRO_CUTOFF: must be > 0")

    @classmethod
    def px4_names(cls) -> tuple[str, ...]:
        return tuple(f.name.upper() for f in fields(cls))

    def with_px4_param(self, name: str, value: float) -> RateLoopParams:
        """A copy with the PX4 parameter ``name`` (e.g. ``MC_ROLLRATE_P``) set."""
        key = name.lower()
        if key not in {f.name for f in fields(self)}:
            raise ValueError(f"{name}: not a rate-loop parameter")
        return replace(self, **{key: float(value)})

    def packed(self, allocation: np.ndarray, motor_thrust_max: float) -> np.ndarray:
        row = np.zeros(R_WIDTH)
        k = np.array([self.mc_rollrate_k, self.mc_pitchrate_k, self.mc_yawrate_k])
        row[R_P] = k * [self.mc_rollrate_p, self.mc_pitchrate_p, self.mc_yawrate_p]
        row[R_I] = k * [self.mc_rollrate_i, self.mc_pitchrate_i, self.mc_yawrate_i]
        row[R_D] = k * [self.mc_rollrate_d, self.mc_pitchrate_d, self.mc_yawrate_d]
        row[R_FF] = [self.mc_rollrate_ff, self.mc_pitchrate_ff, self.mc_yawrate_ff]
        row[R_INT_LIM] = [self.mc_rr_int_lim, self.mc_pr_int_lim, self.mc_yr_int_lim]
        row[R_THR_FAC] = self.thr_mdl_fac
        row[R_DGYRO_HZ] = self.imu_dgyro_cutoff
        row[R_FMAX] = motor_thrust_max
        row[R_MIX] = px4_normalized_mixer(allocation).ravel()
        return row


def px4_normalized_mixer(allocation: np.ndarray) -> np.ndarray:
    """(4 rotors, 4) mixer: columns collective, roll, pitch, yaw, PX4-scaled.

    ``allocation`` maps rotor thrusts to [T, tau_x, tau_y, tau_z] (physics).
    """
    mix = np.linalg.pinv(allocation)
    out = np.empty_like(mix)
    out[:, 0] = mix[:, 0] / np.max(np.abs(mix[:, 0]))

    def rms_scale(col: np.ndarray) -> float:
        nonzero = np.count_nonzero(np.abs(col) > 1e-9)
        return float(np.sqrt(np.sum(col**2) / (nonzero / 2.0))) if nonzero else 1.0

    rp = max(rms_scale(mix[:, 1]), rms_scale(mix[:, 2]))
    out[:, 1] = mix[:, 1] / rp
    out[:, 2] = mix[:, 2] / rp
    yaw_max = np.max(np.abs(mix[:, 3]))
    out[:, 3] = mix[:, 3] / yaw_max if yaw_max > 0 else 0.0
    return out


@njit(cache=True)
def rate_loop_step(row, mem, rate_sp, thrust_sp, omega, dt, integrate, motor_cmd):
    """One rate-controller + mixer update; writes rotor thrust commands (N) to motor_cmd.

    ``mem`` (9,) holds the integrator (3), previous rates (3), filtered angular
    acceleration (3), updated in place.
    """
    alpha = dt / (dt + 1.0 / (2.0 * np.pi * row[R_DGYRO_HZ]))
    torque = np.empty(3)
    for a in range(3):
        err = rate_sp[a] - omega[a]
        accel = (omega[a] - mem[3 + a]) / dt
        mem[6 + a] += alpha * (accel - mem[6 + a])
        mem[3 + a] = omega[a]
        torque[a] = (row[_P0 + a] * err + mem[a] - row[_D0 + a] * mem[6 + a]
                     + row[_FF0 + a] * rate_sp[a])
        if integrate:
            fade = 1.0 - (err / _I_FADE_RATE) ** 2
            if fade < 0.0:
                fade = 0.0
            lim = row[_LIM0 + a]
            mem[a] = min(max(mem[a] + fade * row[_I0 + a] * err * dt, -lim), lim)
    u = np.empty(4)
    # Roll/pitch first; if they span more than the range, scale them down.
    hi, lo = -1e9, 1e9
    for k in range(4):
        u[k] = row[_MIX0 + 4 * k + 1] * torque[0] + row[_MIX0 + 4 * k + 2] * torque[1]
        hi = max(hi, u[k])
        lo = min(lo, u[k])
    if hi - lo > 1.0:
        for k in range(4):
            u[k] /= hi - lo
        hi, lo = hi / (hi - lo), lo / (hi - lo)
    # Collective, shifted so that the roll/pitch part fits in [0, 1].
    t = min(max(thrust_sp, -lo), 1.0 - hi)
    for k in range(4):
        u[k] += row[_MIX0 + 4 * k] * t
    # Yaw last, with the largest gain (<= 1) that keeps every rotor in range.
    gain = 1.0
    for k in range(4):
        y = row[_MIX0 + 4 * k + 3] * torque[2]
        if y > 0.0 and u[k] + y > 1.0:
            gain = min(gain, (1.0 - u[k]) / y)
        elif y < 0.0 and u[k] + y < 0.0:
            gain = min(gain, -u[k] / y)
    fac = row[R_THR_FAC]
    for k in range(4):
        uk = min(max(u[k] + max(gain, 0.0) * row[_MIX0 + 4 * k + 3] * torque[2], 0.0), 1.0)
        motor_cmd[k] = row[R_FMAX] * (fac * uk * uk + (1.0 - fac) * uk)
