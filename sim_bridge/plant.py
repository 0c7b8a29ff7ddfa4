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

from collections.abc import Sequence

import numpy as np
from numba import njit

from .autopilot.rate_loop import RateLoopParams, rate_loop_step
from .physics import CoupledSimulator, FreeState, PhysicsParams, SystemState
from .physics.kernel import LOAD_WIDTH, OFF_F, OFF_OMEGA, OFF_QUAT, QUAD_WIDTH, evaluate, rk4_step
from .physics.rotations import quat_from_matrix, quat_to_matrix, rotation_with_z_axis

MODE_OFF, MODE_RATES, MODE_DIRECT = 0, 1, 2


@njit(cache=True)
def _advance(s, scal, qp, dt, has_load, tensions, modes, rows, mem, rate_sp, thrust_sp,
             integrate, direct_cmd, steps):
    n = qp.shape[0]
    motor_cmd = np.zeros((n, 4))
    work = np.empty((7, s.shape[0]))
    omega = np.empty(3)
    for k in range(steps):
        for i in range(n):
            if modes[i] == MODE_RATES:
                b = LOAD_WIDTH + QUAD_WIDTH * i + OFF_OMEGA
                for a in range(3):
                    omega[a] = s[b + a]
                rate_loop_step(rows[i], mem[i], rate_sp[i], thrust_sp[i], omega, dt,
                               integrate[i], motor_cmd[i])
            elif modes[i] == MODE_DIRECT:
                for m in range(4):
                    motor_cmd[i, m] = direct_cmd[i, m]
            else:
                for m in range(4):
                    motor_cmd[i, m] = 0.0
        slack = rk4_step(s, motor_cmd, scal, qp, dt, has_load, tensions, work)
        if slack >= 0:
            return k, slack
    return steps, -1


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
        if F.shape != (3,) or not np.all(np.isfinite(F)):
            raise ValueError(f"vehicle {i}: thrust vector must be 3 finite components")
        T = float(np.linalg.norm(F))
        s = self.sim._s  # the plant owns its simulator; edit the state in place
        b = LOAD_WIDTH + QUAD_WIDTH * i
        if T > 0.0:
            R = quat_to_matrix(s[b + OFF_QUAT : b + OFF_QUAT + 4])
            yaw = np.arctan2(R[1, 0], R[0, 0])
            s[b + OFF_QUAT : b + OFF_QUAT + 4] = quat_from_matrix(rotation_with_z_axis(-F / T, yaw))
        s[b + OFF_OMEGA : b + OFF_OMEGA + 3] = 0.0
        s[b + OFF_F : b + OFF_F + 4] = T / 4.0
        self._modes[i] = MODE_DIRECT
        self._direct[i] = T / 4.0

    def set_motors_off(self, i: int) -> None:
        self._modes[i] = MODE_OFF

    # --- time -----------------------------------------------------------------------
    def advance(self, steps: int = 1) -> None:
        """Advance ``steps`` physics steps; raises SlackCableError / NonFiniteStateError."""
        sim = self.sim
        before = sim._s.copy()
        taken, slack = _advance(sim._s, sim._scal, sim._qp, self.physics.dt,
                                self.physics.has_load, sim._tensions, self._modes, self._rows,
                                self._mem, self._rate_sp, self._thrust_sp, self._integrate,
                                self._direct, steps)
        sim._finish_advance(before, taken, slack, steps)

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
                 np.empty((self.n, 3)))
        blocks = out[LOAD_WIDTH:].reshape(self.n, QUAD_WIDTH)
        if not self.physics.has_load:
            return blocks[:, 3:6].copy()
        L = self.physics.cable_lengths[:, None]
        return out[3:6][None, :] - L * blocks[:, 3:6]

    def specific_forces(self) -> np.ndarray:
        """What each vehicle's accelerometer reads (n, 3), body FRD: R^T (a - g e3)."""
        g = np.array([0.0, 0.0, self.physics.gravity])
        acc = self.accelerations()
        return np.array([quat_to_matrix(qt).T @ (a - g) for qt, a in zip(self.attitudes(), acc,
                                                                         strict=True)])

    def _pack(self, i: int) -> np.ndarray:
        quad = self.physics.quads[i]
        return self._rate_loops[i].packed(quad.allocation, quad.motor_thrust_max)
