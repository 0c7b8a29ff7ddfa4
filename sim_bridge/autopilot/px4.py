"""The emulated PX4 autopilot: a state machine fed with decoded MAVLink messages
and the current (simulated) time, producing messages to send and the actuation
(body rates + normalized thrust, or motors off) for the plant's rate loop.

No sockets and no clock here: the runtime calls ``handle`` for each message,
``update`` at the control rate and ``telemetry`` when streams are due.
Behaviour follows PX4 v1.16.0 SITL as observed (``px4-sitl-1.16-behaviour.md``);
the choices made where it is silent are listed in ``docs/bridge.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..physics.rotations import quat_to_matrix
from . import commands, flight, messages
from .config import AutopilotConfig
from .landing import LandDetector
from .mavlink_io import MAVLinkMessage, mavlink
from .modes import Mode
from .params import ParamStore, default_definitions
from .position_control import PositionController, yaw_of
from .rate_loop import RateLoopParams
from .statustext import SEVERITY_CRITICAL, SEVERITY_INFO, StatusTexts
from .telemetry import NORMAL_RATES, ONBOARD_RATES, StreamSchedule
from .vehicle import VehicleModel, VehicleSample

M = mavlink
# SET_ATTITUDE_TARGET type_mask bits
ROLL_RATE_IGNORE, PITCH_RATE_IGNORE, YAW_RATE_IGNORE = 1, 2, 4
THROTTLE_IGNORE, ATTITUDE_IGNORE = 64, 128

# COM_OBL_RC_ACT -> the mode flown while the offboard stream is lost
OFFBOARD_LOSS_ACTIONS = {0: Mode.POSCTL, 1: Mode.ALTCTL, 2: Mode.STABILIZED, 3: Mode.AUTO_RTL,
                         4: Mode.AUTO_LAND, 5: Mode.AUTO_LOITER, 6: Mode.TERMINATION}
ACTION_DISARM = 7
POSITION_MODES = frozenset({Mode.AUTO_LOITER, Mode.AUTO_MISSION, Mode.POSCTL, Mode.ALTCTL,
                            Mode.STABILIZED, Mode.MANUAL, Mode.ACRO, Mode.AUTO_LAND,
                            Mode.AUTO_DESCEND, Mode.AUTO_RTL, Mode.AUTO_TAKEOFF})
SINK_MODES = flight.SINK_MODES
LAND_MODES = flight.LAND_MODES
IDENTITY_Q = np.array([1.0, 0.0, 0.0, 0.0])


@dataclass
class Actuation:
    """What the plant's rate loop is told: ``rates`` (FRD rad/s) + ``thrust`` 0..1, or off."""

    motors_on: bool = False
    rates: np.ndarray | None = None
    thrust: float = 0.0
    integrate: bool = True


@dataclass
class OffboardSetpoint:
    time: float
    type_mask: int
    q: np.ndarray
    rates: np.ndarray
    thrust: float


class EmulatedPX4:
    """One emulated PX4 (see the module docstring). ``n_links``: 1 or 2 (GCS link)."""

    def __init__(self, cfg: AutopilotConfig, vehicle: VehicleModel, sample: VehicleSample,
                 rate_loop: RateLoopParams, n_links: int = 1, unix_epoch_us: int = 0) -> None:
        self.cfg = cfg
        self.vehicle = vehicle
        self.sample = sample
        self.unix_epoch_us = unix_epoch_us
        overrides = {"MAV_SYS_ID": cfg.sysid, "THR_MDL_FAC": rate_loop.thr_mdl_fac,
                     "SIH_MASS": vehicle.mass, "SIH_T_MAX": vehicle.motor_thrust_max}
        overrides.update({n: getattr(rate_loop, n.lower()) for n in RateLoopParams.px4_names()
                          if n != "IMU_DGYRO_CUTOFF"})
        overrides.update(cfg.params)
        defs = default_definitions()
        self.params = ParamStore(defs, {k: v for k, v in overrides.items()
                                        if any(d.name == k for d in defs)})
        self.params.on_change = self._param_changed
        self.rate_loop = rate_loop
        self.rate_loop_dirty = False
        self.sysid = int(self.params["MAV_SYS_ID"])
        self.compid = cfg.compid
        self.outbox: list[list[MAVLinkMessage]] = [[] for _ in range(n_links)]
        rates = dict(ONBOARD_RATES)
        rates.update(cfg.stream_rates or {})
        self.schedules = [StreamSchedule(rates)] + [StreamSchedule(NORMAL_RATES)
                                                    for _ in range(n_links - 1)]
        self.texts = StatusTexts()
        self.armed = cfg.initial_armed
        self.mode = cfg.initial_mode
        self.intended_mode = cfg.initial_mode
        self.failsafe_active = False
        self.terminated = False
        self.pre_land_mode: Mode | None = None
        self.arm_time = 0.0
        self.setpoint: OffboardSetpoint | None = None
        self.last_keepalive: float | None = None
        self.actuation = Actuation()
        self.actuation_version = 0
        self.home = sample.position.copy()
        self.land = LandDetector(landed=not cfg.initial_armed)
        self.pos_ctrl = PositionController(cfg.position_control, vehicle.gravity)
        self.hold_pos = sample.position.copy()
        self.hold_yaw = yaw_of(sample.quat)
        self.rtl_phase = 0
        self.battery_used_ah = 0.0
        self.last_update: float | None = None
        self._pending_takeoff_text: float | None = None
        if self.armed and self.mode in POSITION_MODES:
            self._engage_position_control()

    # ------------------------------------------------------------------ outputs
    def send(self, msg: MAVLinkMessage, link: int | None = None) -> None:
        """Queue ``msg`` on one link, or on every link when ``link`` is None."""
        for i, box in enumerate(self.outbox):
            if link is None or link == i:
                box.append(msg)

    def statustext(self, text: str, severity: int) -> None:
        for chunk in self.texts.make(text, severity):
            self.send(chunk)

    def take_outbox(self, link: int) -> list[MAVLinkMessage]:
        box = self.outbox[link]
        self.outbox[link] = []
        return box

    def _actuate(self, motors_on: bool, rates: np.ndarray | None = None, thrust: float = 0.0,
                 integrate: bool = True) -> None:
        self.actuation = Actuation(motors_on, rates, thrust, integrate)
        self.actuation_version += 1

    # ------------------------------------------------------------------ status
    def offboard_fresh(self, now: float) -> bool:
        return (self.last_keepalive is not None
                and now - self.last_keepalive < self.params["COM_OF_LOSS_T"])

    def checks_pass(self, now: float) -> bool:
        if now < self.cfg.ready_delay_s:
            return False
        return self.mode is not Mode.OFFBOARD or self.offboard_fresh(now)

    def system_status(self, now: float) -> int:
        if self.terminated:
            return M.MAV_STATE_FLIGHT_TERMINATION
        if self.armed:
            return M.MAV_STATE_CRITICAL if self.failsafe_active else M.MAV_STATE_ACTIVE
        return M.MAV_STATE_STANDBY if self.checks_pass(now) else M.MAV_STATE_UNINIT

    @property
    def landed_state(self) -> int:
        if self.land.landed:
            return M.MAV_LANDED_STATE_ON_GROUND
        if self.mode in LAND_MODES or (self.mode is Mode.AUTO_RTL and self.rtl_phase == 2):
            return M.MAV_LANDED_STATE_LANDING
        return M.MAV_LANDED_STATE_IN_AIR

    # ------------------------------------------------------------------ input
    def handle(self, msg: MAVLinkMessage, link: int, now: float) -> None:
        """Process one decoded message that arrived on ``link`` at time ``now``."""
        if msg.get_srcSystem() == self.sysid and msg.get_srcComponent() == self.compid:
            return  # our own echo
        handler = _HANDLERS.get(msg.get_type())
        if handler is not None:
            handler(self, msg, link, now)

    def _on_attitude_target(self, msg: MAVLinkMessage, _link: int, now: float) -> None:
        if msg.target_system not in (0, self.sysid) or msg.target_component not in (0, self.compid):
            return
        mask = int(msg.type_mask)
        rates_used = not (mask & ROLL_RATE_IGNORE and mask & PITCH_RATE_IGNORE)
        attitude_used = not mask & ATTITUDE_IGNORE
        if not (rates_used or attitude_used):
            return  # carries neither attitude nor rates: not a keep-alive
        r, p, y, t = msg.body_roll_rate, msg.body_pitch_rate, msg.body_yaw_rate, msg.thrust
        if not (math.isfinite(r) and math.isfinite(p) and math.isfinite(y) and math.isfinite(t)):
            return
        q0, q1, q2, q3 = msg.q
        qn2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3  # not finite if any component is not
        qn = math.sqrt(qn2) if math.isfinite(qn2) else 0.0
        if attitude_used and not qn > 0.5:
            return
        # PX4 v1.16 used the thrust field (thrust_body ignored) and gave zero thrust
        # with THROTTLE_IGNORE (the capture, case 10).
        thrust = 0.0 if mask & THROTTLE_IGNORE else min(max(t, 0.0), 1.0)
        if mask & YAW_RATE_IGNORE and not mask & ROLL_RATE_IGNORE:
            y = 0.0
        q = np.array((q0 / qn, q1 / qn, q2 / qn, q3 / qn)) if qn > 0.5 else IDENTITY_Q
        self.setpoint = OffboardSetpoint(now, mask, q, np.array([r, p, y]), thrust)
        self.last_keepalive = now
        if self.mode is Mode.OFFBOARD and self.armed:
            self._apply_offboard()

    def _apply_offboard(self) -> None:
        sp = self.setpoint
        if sp is None:
            self._actuate(True, np.zeros(3), 0.0)
            return
        if not sp.type_mask & ATTITUDE_IGNORE:
            rates = self.pos_ctrl.rates_towards(self.sample.quat, quat_to_matrix(sp.q))
        else:
            rates = sp.rates
        self._actuate(True, rates, sp.thrust, integrate=not self.land.landed)

    # ------------------------------------------------------------------ params
    def _param_changed(self, name: str, value: float) -> None:
        if name in RateLoopParams.px4_names():
            self.rate_loop = self.rate_loop.with_px4_param(name, value)  # ValueError refuses
            self.rate_loop_dirty = True
        elif name == "MAV_SYS_ID":
            self.sysid = int(value)  # PX4 applies it at reboot; the emulator at once

    # ------------------------------------------------------------------ modes
    def set_mode(self, mode: Mode, now: float, user: bool = True) -> None:
        previous = self.mode
        if user:
            self.intended_mode = mode
            self.failsafe_active = False
        if mode in LAND_MODES and previous not in LAND_MODES:
            self.pre_land_mode = previous
        self.mode = mode
        if mode is Mode.AUTO_RTL:
            self.rtl_phase = 0
        if self.armed and mode in POSITION_MODES and (previous not in POSITION_MODES
                                                       or mode is not previous):
            self._engage_position_control(reset=previous not in POSITION_MODES)
        if self.armed and mode is Mode.OFFBOARD:
            self._apply_offboard()

    def _engage_position_control(self, reset: bool = True) -> None:
        s = self.sample
        self.hold_pos = s.position.copy()
        self.hold_yaw = yaw_of(s.quat)
        if reset:
            t = self.vehicle.normalized_collective(s.motor_thrust, self.params["THR_MDL_FAC"])
            R = quat_to_matrix(s.quat)
            thr_now = -t * R[:, 2]
            # the thrust that would give zero acceleration now: minus what it accelerates
            accel = R @ s.specific_force + np.array([0.0, 0.0, self.vehicle.gravity])
            if self.land.landed:
                thr_now, accel = np.array([0.0, 0.0, -self.params["MPC_THR_HOVER"]]), np.zeros(3)
            self.pos_ctrl.reset(thr_now, self.params["MPC_THR_HOVER"], accel)

    def can_run(self, mode: Mode, now: float) -> bool:
        """Whether an armed vehicle may switch to ``mode`` (no RC is connected)."""
        if mode is Mode.OFFBOARD:
            return self.offboard_fresh(now)
        return mode not in (Mode.MANUAL, Mode.ACRO, Mode.STABILIZED, Mode.TERMINATION)

    # ------------------------------------------------------------------ arming
    def arm(self, now: float) -> None:
        self.armed = True
        self.arm_time = now
        self.land.on_arm()
        if self.land.landed:
            self.home = self.sample.position.copy()
        self.statustext("Armed by external command", SEVERITY_INFO)
        if self.mode in POSITION_MODES:
            self._engage_position_control()
        elif self.mode is Mode.OFFBOARD:
            self._apply_offboard()

    def disarm(self, reason: str, now: float) -> None:
        self.armed = False
        self.failsafe_active = False
        self.land.on_disarm()
        self.statustext(reason, SEVERITY_INFO)
        self._actuate(False)

    # ------------------------------------------------------------------ control tick
    def update(self, now: float, sample: VehicleSample) -> None:
        """Mode logic, failsafe, land detector, auto-disarm and the position controller."""
        dt = 0.0 if self.last_update is None else now - self.last_update
        self.last_update = now
        self.sample = sample
        self._battery(dt)
        if not self.armed:
            if self.actuation.motors_on:
                self._actuate(False)
            return
        self._offboard_failsafe(now)
        if not self.armed:
            return
        self._land_detector(now, sample)
        if not self.armed:
            return
        self._control(now, dt, sample)

    def _offboard_failsafe(self, now: float) -> None:
        fresh = self.offboard_fresh(now)
        if self.mode is Mode.OFFBOARD and not fresh:
            action = int(self.params["COM_OBL_RC_ACT"])
            self.statustext("Failsafe activated", SEVERITY_CRITICAL)
            self.failsafe_active = True
            if action == ACTION_DISARM:
                self.disarm("Disarmed by failsafe", now)
                return
            target = OFFBOARD_LOSS_ACTIONS.get(action, Mode.POSCTL)
            if target is Mode.TERMINATION:
                self.terminated = True
                self.mode = Mode.TERMINATION
                self.armed = False
                self._actuate(False)
                return
            self.set_mode(target, now, user=False)
        elif self.failsafe_active and fresh and self.intended_mode is Mode.OFFBOARD:
            # PX4 v1.16 SITL went back to OFFBOARD by itself when setpoints resumed
            self.failsafe_active = False
            self.set_mode(Mode.OFFBOARD, now, user=False)

    def _land_detector(self, now: float, s: VehicleSample) -> None:
        wants_down = self.mode in LAND_MODES or self.mode in SINK_MODES or (
            self.mode is Mode.AUTO_RTL and self.rtl_phase == 2)
        low_thr = self.params["MPC_THR_MIN"] + 0.3 * (self.params["MPC_THR_HOVER"]
                                                      - self.params["MPC_THR_MIN"])
        thrust_cmd = self.actuation.thrust if self.actuation.motors_on else 0.0
        event = self.land.update(now, s, self.mode is Mode.OFFBOARD, thrust_cmd, low_thr,
                                 wants_down, self.mode is Mode.AUTO_TAKEOFF,
                                 self.cfg.land_detect_time_s)
        if event == "takeoff":
            self.statustext("Takeoff detected", SEVERITY_INFO)
        elif event == "landed":
            self.statustext("Landing detected", SEVERITY_INFO)
        if self.land.landed:
            prflt = self.params["COM_DISARM_PRFLT"]
            dland = self.params["COM_DISARM_LAND"]
            if not self.land.flew_since_arm:
                if prflt > 0 and now - self.arm_time >= self.params["COM_SPOOLUP_TIME"] + prflt:
                    self.disarm("Disarmed by auto preflight disarming", now)
            elif dland > 0 and now - self.land.landed_since >= dland:
                self.disarm("Disarmed by landing", now)
                if self.mode in LAND_MODES and self.pre_land_mode is not None:
                    # PX4 v1.16 showed the mode in use before LAND once disarmed
                    self.mode = self.intended_mode = self.pre_land_mode

    def _control(self, now: float, dt: float, s: VehicleSample) -> None:
        if self.mode is Mode.OFFBOARD:
            if self.setpoint is not None and not self.setpoint.type_mask & ATTITUDE_IGNORE:
                self._apply_offboard()
            elif self.actuation.integrate == self.land.landed:
                self._apply_offboard()
            return
        if self.mode not in POSITION_MODES:
            self._actuate(False)
            return
        if self.land.landed and self.mode is not Mode.AUTO_TAKEOFF:
            self._actuate(True, np.zeros(3), 0.0, integrate=False)  # idle on the ground
            return
        target, vz_sp = flight.position_target(self)
        hover = self.params["MPC_THR_HOVER"]
        thr = self.pos_ctrl.thrust_vector(max(dt, 1e-4), s.position, s.velocity, target,
                                          np.zeros(3), hover, vz_sp)
        rates, collective = self.pos_ctrl.attitude_rates(s.quat, thr, self.hold_yaw,
                                                         self.params["MPC_THR_MIN"])
        self._actuate(True, rates, collective)

    def _battery(self, dt: float) -> None:
        b = self.cfg.battery
        thrust = float(self.sample.motor_thrust.sum())
        current = b.idle_current_a + b.current_per_newton_a * thrust
        self.battery_used_ah += current * dt / 3600.0
        self.battery_current = current

    # ------------------------------------------------------------------ telemetry
    def telemetry(self, link: int, now: float) -> None:
        """Queue the streams of ``link`` that are due at ``now``."""
        now_us = int(round(now * 1e6))
        for name in self.schedules[link].pop_due(now_us):
            msg = messages.build(self, name, now)
            if msg is not None:
                self.outbox[link].append(msg)

    def next_telemetry_us(self) -> int | None:
        due = [t for s in self.schedules if (t := s.earliest()) is not None]
        return min(due) if due else None


_HANDLERS = {
    "SET_ATTITUDE_TARGET": EmulatedPX4._on_attitude_target,
    "COMMAND_LONG": commands.on_command_long,
    "COMMAND_INT": commands.on_command_int,
    "PARAM_REQUEST_READ": commands.on_param_request_read,
    "PARAM_REQUEST_LIST": commands.on_param_request_list,
    "PARAM_SET": commands.on_param_set,
    "TIMESYNC": commands.on_timesync,
    "PING": commands.on_ping,
    "MISSION_REQUEST_LIST": commands.on_mission_request_list,
}
