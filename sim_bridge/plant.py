"""The plant as an autopilot sees it: physics plus one emulated PX4 rate loop per
vehicle, advanced together at the physics rate in compiled code.

Each vehicle is in one of three input modes, held until changed:
- rate setpoint (body rates FRD rad/s + normalized collective thrust), through the
  PX4-like rate loop and mixer of ``autopilot.rate_loop`` (offboard rate mode, or
  an emulated position controller's output);
- thrust vector (the paper's "inner loop neglected" case, Fig. 3): the attitude is
  set so that the body z axis points along ``-F`` and the rotors give ``|F|`` at once;
- motors off (disarmed).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba import njit

from .autopilot.rate_loop import RateLoopParams, rate_loop_step
from .physics import CoupledSimulator, FreeState, PhysicsParams, SystemState
from .physics.hybrid import quad_kinematics
from .physics.kernel import (
    LOAD_WIDTH,
    OFF_DQ,
    OFF_F,
    OFF_OMEGA,
    OFF_QUAT,
    OFF_TAUT,
    QUAD_WIDTH,
    evaluate,
    rk4_step,
)
from .physics.params import S_WIND
from .physics.wind import Gusts

MODE_OFF, MODE_RATES, MODE_DIRECT = 0, 1, 2


@njit(cache=True)
def _advance(s, scal, qp, dt, has_load, tensions, modes, rows, mem, rate_sp, thrust_sp,
             integrate, direct_cmd, steps, gyro_white, gyro_err, gyro_alpha):
    """``steps`` physics steps with each vehicle's rate loop; with ``gyro_white`` (steps,
    n, 3) the loops see their gyro's error ``gyro_err`` (n, 3), that white noise low-passed
    (``gyro_alpha``), added to the true rates; an empty (0, n, 3) array: an ideal gyro."""
    n = qp.shape[0]
    motor_cmd = np.zeros((n, 4))
    work = np.empty((7, s.shape[0]))
    omega = np.empty(3)
    changes = 0
    noisy = gyro_white.shape[0] > 0
    for k in range(steps):
        for i in range(n):
            if noisy:
                for a in range(3):
                    gyro_err[i, a] += gyro_alpha * (gyro_white[k, i, a] - gyro_err[i, a])
            if modes[i] == MODE_RATES:
                b = LOAD_WIDTH + QUAD_WIDTH * i + OFF_OMEGA
                for a in range(3):
                    omega[a] = s[b + a] + gyro_err[i, a]
                rate_loop_step(rows[i], mem[i], rate_sp[i], thrust_sp[i], omega, dt,
                               integrate[i], motor_cmd[i])
            elif modes[i] == MODE_DIRECT:
                for m in range(4):
                    motor_cmd[i, m] = direct_cmd[i, m]
            else:
                for m in range(4):
                    motor_cmd[i, m] = 0.0
        changes += rk4_step(s, motor_cmd, scal, qp, dt, has_load, tensions, work)
    return changes


@njit(cache=True)
def _snapshot(s, n, has_load, lengths):
    """Copies of (x_quads, v_quads, quat, omega, x_l, v_l) from the flat state vector;
    a quad on a taut cable at x_Qi = x_l - l_i q_i (eq. 1), as ``SystemState.quad_positions``."""
    xq = np.empty((n, 3))
    vq = np.empty((n, 3))
    quad_kinematics(s, n, has_load, lengths, xq, vq)
    quat = np.empty((n, 4))
    omega = np.empty((n, 3))
    for i in range(n):
        b = LOAD_WIDTH + QUAD_WIDTH * i
        for m in range(3):
            omega[i, m] = s[b + OFF_OMEGA + m]
        for m in range(4):
            quat[i, m] = s[b + OFF_QUAT + m]
    return xq, vq, quat, omega, s[0:3].copy(), s[3:6].copy()


@njit(cache=True)
def _apply_thrust_vector(s, b, F):
    """Set quad block ``b`` so that its thrust force is ``F`` (N, NED): body z axis along
    -F, heading kept (``rotations.rotation_with_z_axis``: x_b is the heading projected
    normal to z_b), the quaternion by Shepperd's method (``quat_from_matrix``, w >= 0),
    rates zeroed, each rotor at |F| / 4. Returns |F|, or -1 (state untouched) if F is
    not finite."""
    for a in range(3):
        if not math.isfinite(F[a]):
            return -1.0
    T = math.sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2])
    if T > 0.0:
        w, x, y, z = s[b + OFF_QUAT], s[b + OFF_QUAT + 1], s[b + OFF_QUAT + 2], s[b + OFF_QUAT + 3]
        yaw = math.atan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z))
        r = -F / T
        r /= math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        h0, h1 = math.cos(yaw), math.sin(yaw)
        yb = np.array([-r[2] * h1, r[2] * h0, r[0] * h1 - r[1] * h0])  # r x heading
        yb /= math.sqrt(yb[0] * yb[0] + yb[1] * yb[1] + yb[2] * yb[2])
        xb = np.array([yb[1] * r[2] - yb[2] * r[1], yb[2] * r[0] - yb[0] * r[2],
                       yb[0] * r[1] - yb[1] * r[0]])
        R = np.empty((3, 3))
        R[:, 0] = xb
        R[:, 1] = yb
        R[:, 2] = r
        tr = R[0, 0] + R[1, 1] + R[2, 2]
        qt = np.empty(4)
        if tr > 0.0:
            sq = 2.0 * math.sqrt(1.0 + tr)
            qt[0] = 0.25 * sq
            qt[1] = (R[2, 1] - R[1, 2]) / sq
            qt[2] = (R[0, 2] - R[2, 0]) / sq
            qt[3] = (R[1, 0] - R[0, 1]) / sq
        else:
            k = 0
            if R[1, 1] > R[k, k]:
                k = 1
            if R[2, 2] > R[k, k]:
                k = 2
            i, j, m = k, (k + 1) % 3, (k + 2) % 3
            sq = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[m, m])
            qt[0] = (R[m, j] - R[j, m]) / sq
            qt[1 + i] = 0.25 * sq
            qt[1 + j] = (R[j, i] + R[i, j]) / sq
            qt[1 + m] = (R[m, i] + R[i, m]) / sq
        qt /= math.sqrt(qt[0] ** 2 + qt[1] ** 2 + qt[2] ** 2 + qt[3] ** 2)
        if qt[0] < 0.0:
            qt = -qt
        for a in range(4):
            s[b + OFF_QUAT + a] = qt[a]
    for a in range(3):
        s[b + OFF_OMEGA + a] = 0.0
    for a in range(4):
        s[b + OFF_F + a] = T / 4.0
    return T


@njit(cache=True)
def _hold_rates(modes, rate_sp, thrust_sp, integrate, rates, thrust):
    """Every vehicle already in rate mode and finite input: hold the setpoints (thrust
    clipped to [0, 1]) and return True; otherwise change nothing and return False."""
    n = modes.shape[0]
    for i in range(n):
        if modes[i] != MODE_RATES or not math.isfinite(thrust[i]):
            return False
        for a in range(3):
            if not math.isfinite(rates[i, a]):
                return False
    for i in range(n):
        for a in range(3):
            rate_sp[i, a] = rates[i, a]
        thrust_sp[i] = min(max(thrust[i], 0.0), 1.0)
        integrate[i] = True
    return True


class Plant:
    """Physics + per-vehicle PX4 rate loops (see the module docstring)."""

    def __init__(
        self,
        physics: PhysicsParams,
        rate_loops: Sequence[RateLoopParams],
        state: SystemState | FreeState,
    ) -> None:
        if len(rate_loops) != physics.n:
            raise ValueError(f"rate_loops: expected {physics.n}, got {len(rate_loops)}")
        self.sim = CoupledSimulator(physics, state)
        self.physics = physics
        n = physics.n
        self._rate_loops = list(rate_loops)
        self._rows = np.vstack([self._pack(i) for i in range(n)])
        self._mem = np.zeros((n, 9))
        self._modes = np.full(n, MODE_OFF, dtype=np.int64)
        self._rate_sp = np.zeros((n, 3))
        self._thrust_sp = np.zeros(n)
        self._integrate = np.ones(n, dtype=np.bool_)
        self._direct = np.zeros((n, 4))
        self._lengths = physics.cable_lengths  # the property builds a new array per call
        self._gusts = Gusts(physics.gusts) if physics.gusts.active else None
        # the emulated gyro: white noise per step (std), low-passed into its error
        self._gyro_std: np.ndarray | None = None
        self._gyro_err = np.zeros((n, 3))
        self._gyro_alpha = 0.0
        self._no_white = np.zeros((0, n, 3))

    def set_gyro_noise(self, std: np.ndarray, cutoff_hz: float,
                       sample_period_s: float = 0.004) -> None:
        """The emulated autopilots' gyros: white noise of ``std`` (n, 3) rad/s on each
        ``sample_period_s`` sample (PX4 SIH's model: its IMU at 250 Hz), low-passed at
        ``cutoff_hz`` (IMU_GYRO_CUTOFF); the rate loops and the reported body rates see
        it. All zero: an ideal gyro."""
        std = np.asarray(std, dtype=float).reshape(self.n, 3)
        if not (np.all(np.isfinite(std)) and np.all(std >= 0.0) and cutoff_hz > 0.0):
            raise ValueError("gyro noise: std >= 0 and cutoff_hz > 0")
        dt = self.physics.dt
        # the same noise density on the physics steps as on the IMU's samples
        self._gyro_std = std * math.sqrt(sample_period_s / dt) if np.any(std > 0) else None
        self._gyro_alpha = dt / (dt + 1.0 / (2.0 * math.pi * cutoff_hz))

    @property
    def gyro_error(self) -> np.ndarray:
        """(n, 3) rad/s: what each emulated gyro reads on top of the true body rates."""
        return self._gyro_err.copy()

    # --- inputs -------------------------------------------------------------------
    @property
    def rate_loops(self) -> tuple[RateLoopParams, ...]:
        return tuple(self._rate_loops)

    def set_rate_loop(self, i: int, params: RateLoopParams) -> None:
        """Replace vehicle i's rate-loop parameters (a PARAM_SET of a gain)."""
        self._rate_loops[i] = params
        self._rows[i] = self._pack(i)

    def set_rate_setpoint(self, i: int, body_rates: np.ndarray, thrust: float,
                          integrate: bool = True) -> None:
        """Hold body rates (FRD, rad/s) and normalized collective thrust (0..1) for vehicle i.

        ``integrate=False`` freezes the rate integrators (PX4 does while landed).
        """
        rates = np.asarray(body_rates, dtype=float)
        if rates.shape != (3,) or not np.all(np.isfinite(rates)) or not np.isfinite(thrust):
            raise ValueError(f"vehicle {i}: rate setpoint needs 3 finite rates and a finite thrust")
        if self._modes[i] != MODE_RATES:
            self._mem[i] = 0.0
            self._mem[i, 3:6] = self.body_rates()[i]
        self._modes[i] = MODE_RATES
        self._rate_sp[i] = rates
        self._thrust_sp[i] = min(max(float(thrust), 0.0), 1.0)
        self._integrate[i] = integrate
        if not integrate:
            self._mem[i, 0:3] = 0.0

    def set_thrust_vector(self, i: int, force_ned: np.ndarray) -> None:
        """Apply the thrust force ``-T r`` (N, NED) to vehicle i at once, keeping its heading."""
        F = np.asarray(force_ned, dtype=float)
        b = LOAD_WIDTH + QUAD_WIDTH * i
        # the plant owns its simulator: the state is edited in place (compiled: this
        # runs for every vehicle every cycle of the ideal-thrust mission)
        T = _apply_thrust_vector(self.sim._s, b, F) if F.shape == (3,) else -1.0
        if T < 0.0:
            raise ValueError(f"vehicle {i}: thrust vector must be 3 finite components")
        self._modes[i] = MODE_DIRECT
        self._direct[i] = T / 4.0

    def set_rate_setpoints(self, body_rates: np.ndarray, thrust: np.ndarray) -> None:
        """``set_rate_setpoint`` for every vehicle at once: body_rates (n, 3) FRD rad/s,
        thrust (n,) normalized; integrators running."""
        rates = np.asarray(body_rates, dtype=float)
        thr = np.asarray(thrust, dtype=float)
        n = self.n
        # compiled fast path once every vehicle is in rate mode; otherwise (mode switch,
        # bad input: the per-vehicle call names the vehicle) one call per vehicle
        if rates.shape == (n, 3) and thr.shape == (n,) and _hold_rates(
                self._modes, self._rate_sp, self._thrust_sp, self._integrate, rates, thr):
            return
        for i in range(n):
            self.set_rate_setpoint(i, rates[i], float(thr[i]))

    def set_motor_thrusts(self, i: int, thrusts: np.ndarray) -> None:
        """Hold vehicle i's four rotor thrust commands (N, PX4 motor order), each
        reached through the rotor's lag: an autopilot outside the plant (real PX4 in
        the loop) runs the rate loop and the mixer."""
        cmd = np.asarray(thrusts, dtype=float)
        if cmd.shape != (4,) or not np.all(np.isfinite(cmd)):
            raise ValueError(f"vehicle {i}: motor thrusts must be 4 finite values")
        self._modes[i] = MODE_DIRECT
        self._direct[i] = cmd

    def set_motor_failure(self, i: int, rotor: int, thrust_scale: float = 0.0) -> None:
        """Rotor ``rotor`` of vehicle i keeps ``thrust_scale`` of its thrust (0: dead)."""
        self.sim.degrade_rotor(i, rotor, thrust_scale)

    def set_motors_off(self, i: int) -> None:
        self._modes[i] = MODE_OFF

    # --- time -----------------------------------------------------------------------
    def advance(self, steps: int = 1) -> None:
        """Advance ``steps`` physics steps; raises NonFiniteStateError."""
        sim = self.sim
        if self._gusts is not None:  # held over this advance (a control step, typically)
            sim._scal[S_WIND] = self.physics.wind_velocity + self._gusts.advance(
                steps * self.physics.dt)
        before = sim._s.copy()
        white = (self._no_white if self._gyro_std is None
                 else sim.noise.normal(size=(steps, self.n, 3)) * self._gyro_std)
        changes = _advance(sim._s, sim._scal, sim._qp, self.physics.dt, self.physics.has_load,
                           sim._tensions, self._modes, self._rows, self._mem, self._rate_sp,
                           self._thrust_sp, self._integrate, self._direct, steps, white,
                           self._gyro_err, self._gyro_alpha)
        sim._finish_advance(before, changes, steps)

    # --- outputs --------------------------------------------------------------------
    @property
    def n(self) -> int:
        return self.physics.n

    @property
    def time(self) -> float:
        return self.sim.time

    @property
    def state(self) -> SystemState | FreeState:
        return self.sim.state

    @property
    def tensions(self) -> np.ndarray:
        return self.sim.tensions

    def snapshot(self) -> tuple[np.ndarray, ...]:
        """Copies of (x_quads (n, 3), v_quads (n, 3), quat (n, 4), omega (n, 3), x_l (3,),
        v_l (3,)) in one compiled pass; x_l, v_l are None without a load."""
        has_load = self.physics.has_load
        xq, vq, quat, omega, xl, vl = _snapshot(self.sim._s, self.n, has_load, self._lengths)
        return (xq, vq, quat, omega, xl, vl) if has_load else (xq, vq, quat, omega, None, None)

    def quad_positions(self) -> np.ndarray:
        return self.state.quad_positions(self.physics.cable_lengths)

    def quad_velocities(self) -> np.ndarray:
        return self.state.quad_velocities(self.physics.cable_lengths)

    def body_rates(self) -> np.ndarray:
        return self.state.omega

    def attitudes(self) -> np.ndarray:
        return self.state.quat

    def accelerations(self) -> np.ndarray:
        """Inertial accelerations of the vehicles (n, 3), NED, m/s^2 (for an IMU)."""
        sim = self.sim
        out = np.empty_like(sim._s)
        tensions = np.empty(self.n)
        cmd = np.array(self.state.motor_thrust)  # rotors hold their thrust this instant
        evaluate(sim._s, cmd, sim._scal, sim._qp, self.physics.has_load, out, tensions,
                 np.empty((self.n + 1, 3)))
        blocks = out[LOAD_WIDTH:].reshape(self.n, QUAD_WIDTH)
        free = blocks[:, OFF_DQ:OFF_DQ + 3].copy()  # a free body's own acceleration
        if not self.physics.has_load:
            return free
        L = self.physics.cable_lengths[:, None]
        taut = sim._s[LOAD_WIDTH + OFF_TAUT::QUAD_WIDTH][:, None] > 0.5
        return np.where(taut, out[3:6][None, :] - L * free, free)

    def _pack(self, i: int) -> np.ndarray:
        quad = self.physics.quads[i]
        return self._rate_loops[i].packed(quad.allocation, quad.motor_thrust_max)
