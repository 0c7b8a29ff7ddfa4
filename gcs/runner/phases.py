"""The per-phase logic of the lifecycle (``lifecycle.FlightRunner`` mixes it in).

Each ``_phase_<name>(m, now, ticked)`` acts for one cycle in that phase: it may
send commands (before the cycle's setpoints), stream setpoints (adding the
vehicles it ticked to ``ticked``) and move to the next phase with ``_enter``.
"""

from __future__ import annotations

from gcs.link import Measurements
from gcs.link.mav import mavlink

from .lifecycle_types import BAD_STATES, EXIT_ABORTED, EXIT_COMPLETED, Phase
from .takeoff import AnchoredTrajectory


class PhaseLogic:
    """Mixin of ``FlightRunner``: the phases from PREFLIGHT to DISARM."""

    def _phase_preflight(self, m: Measurements, now: float, ticked: set[int]) -> None:
        plan = self.plan
        if plan.feasibility_problem is not None:
            self._finish(EXIT_ABORTED, f"preflight: infeasible: {plan.feasibility_problem}")
            return
        vehicles = self.link.vehicles
        ready = m.ok and all(v.heartbeat is not None for v in vehicles)
        waited = self._in_phase_s()
        if not ready:
            if waited >= plan.preflight_timeout_s:
                self._finish(EXIT_ABORTED, "preflight: no fresh telemetry from "
                             + ", ".join(m.stale or ["every vehicle"]))
            return
        if self._rates is None:
            # asked here, not in connect(): in lockstep the clock moves only while stepping
            self._submit_all(self._request_rates, list(range(plan.n)))
            self._rates = self._pending
        rates_done = all(p.done for _, ps in self._rates for p in ps)
        if (len(self.battery) < plan.n or not rates_done) and waited < plan.preflight_timeout_s:
            return  # give SYS_STATUS a chance; without it the battery is not checked
        for _, ps in self._rates:
            for p in ps:
                if p.done and not p.result.accepted:
                    self.events.emit(self.now(), "warning", what=str(p.result))
        self._rates = []
        for v in vehicles:
            if v.heartbeat.system_status in BAD_STATES:
                self._finish(EXIT_ABORTED, f"preflight: {v.name} reports system status "
                             f"{v.heartbeat.system_status} (critical)")
                return
            b = self.battery.get(v.index)
            if b is not None and b < plan.min_battery:
                self._finish(EXIT_ABORTED, f"preflight: {v.name} battery at {b:.0%}, "
                             f"below {plan.min_battery:.0%}")
                return
        grounded = [v.index for v in vehicles if not v.armed]
        if grounded:
            if plan.has_load:
                self._finish(EXIT_ABORTED, "preflight: vehicles "
                             f"{grounded} are disarmed; a load mission starts airborne")
                return
            if plan.n != 1:
                self._finish(EXIT_ABORTED, "preflight: a take-off from the ground is "
                             "supported for one vehicle only")
                return
            self.trajectory = AnchoredTrajectory(self.trajectory, m.x_Q[0], plan.takeoff)
            self.standing_z = [float(m.x_Q[0][2])]  # the fence takes it in (admit_ground)
            self.takeoff_s = self.trajectory.takeoff_s
            self.events.emit(self.now(), "anchored", standing=m.x_Q[0],
                             takeoff_s=self.takeoff_s)
        self._enter(Phase.STREAM, "preflight passed", battery=self.battery,
                    on_ground=grounded)
        self._phase_stream(m, now, ticked)

    def _phase_stream(self, m: Measurements, now: float, ticked: set[int]) -> None:
        if self._in_phase_s() < self.plan.stream_s:
            self._stream_hold(m, ticked)
            return
        self._enter(Phase.OFFBOARD, f"setpoints streamed for {self.plan.stream_s:g} s")
        self._submit_all(lambda i: self.link.set_mode_async(i, "OFFBOARD"),
                         list(range(self.plan.n)))
        if all(v.armed for v in self.link.vehicles):
            self._engage(now, m, ticked)
        else:
            self._stream_hold(m, ticked)

    def _phase_offboard(self, m: Measurements, now: float, ticked: set[int]) -> None:
        self._keep_streaming(m, now, ticked)
        if self._stopping():
            return
        done, refusal = self._pending_outcome()
        if refusal is not None:
            self._start_abort(f"OFFBOARD refused: {refusal}")
        elif done:
            self._offboard_since = now
            self._enter(Phase.ARM, "every vehicle accepted OFFBOARD")
            disarmed = [v.index for v in self.link.vehicles if not v.armed]
            self._pending = []
            self._arm_todo = disarmed if disarmed and self.t_engage is None else None

    def _keep_streaming(self, m: Measurements, now: float, ticked: set[int]) -> None:
        if self.t_engage is None:
            self._stream_hold(m, ticked)
        else:
            self._stream_fly(m, now, ticked)

    def _phase_arm(self, m: Measurements, now: float, ticked: set[int]) -> None:
        if self._arm_todo:
            self._submit_all(lambda i: self.link.arm_async(i), self._arm_todo)
            self.events.emit(self.now(), "arming", vehicles=self._arm_todo)
            self._arm_todo = None
            self._engage(now, m, ticked)  # the ARM went out before this cycle's setpoints
            return
        self._keep_streaming(m, now, ticked)
        if self._stopping():
            return
        done, refusal = self._pending_outcome()
        if refusal is not None:
            self._start_abort(f"ARM refused: {refusal}")
        elif done:
            nxt = Phase.TAKEOFF if self.takeoff_s > 0 else Phase.FLY
            self._enter(nxt, "every vehicle armed" if self._pending else "all armed already")
            self._pending = []
            for i in range(self.plan.n):
                self._request_rates(i, stops=True)

    def _phase_takeoff(self, m: Measurements, now: float, ticked: set[int]) -> None:
        self._stream_fly(m, now, ticked)
        if not self._stopping() and self.tau >= self.takeoff_s:
            self._enter(Phase.FLY, "take-off segment done", tau=self.tau)

    def _phase_fly(self, m: Measurements, now: float, ticked: set[int]) -> None:
        # as ``sim``: cycles at tau = 0, dt, ..., duration - dt (takeoff first, if any)
        end = self.takeoff_s + self.plan.duration_s - 0.5 * self.plan.control_period_s
        if now - self.t_engage >= end:
            self._begin_end(m, now, ticked)
            return
        self._stream_fly(m, now, ticked)

    def _begin_end(self, m: Measurements, now: float, ticked: set[int]) -> None:
        mode = "AUTO.LOITER" if self.plan.end_action == "hold" else "AUTO.LAND"
        self._enter(Phase.END, f"reference done at tau = {self.tau:.3f} s", action=mode)
        self._fly.recorder = None  # the run's record ends with the reference
        self._offboard_since = None
        self._submit_all(lambda i: self.link.set_mode_async(i, mode), list(range(self.plan.n)))
        self._stream(m, self._fly, now - self.t_engage, ticked, check=False)

    def _phase_end(self, m: Measurements, now: float, ticked: set[int]) -> None:
        done, refusal = self._pending_outcome()
        if refusal is not None:
            self._start_abort(f"end: {refusal}")
            return
        if not done:
            self._stream(m, self._fly, now - self.t_engage, ticked, check=False)
            return
        if self.plan.end_action == "hold":
            self._finish(EXIT_COMPLETED, None)
        else:
            self._enter(Phase.DISARM, "every vehicle landing")

    def _phase_disarm(self, m: Measurements, now: float, ticked: set[int]) -> None:
        vehicles = self.link.vehicles
        if all(v.armed is False for v in vehicles):
            self._finish(EXIT_COMPLETED, None)
            return
        if self._in_phase_s() > self.plan.land_timeout_s:
            self._start_abort(f"landing not confirmed within {self.plan.land_timeout_s:g} s")
            return
        for v in vehicles:
            landed = v.telemetry.landed_state == mavlink.MAV_LANDED_STATE_ON_GROUND
            if not (landed and v.armed):
                self._landed_since.pop(v.index, None)
                continue
            since = self._landed_since.setdefault(v.index, now)
            if now - since >= self.plan.disarm_after_s and not v.commands.busy:
                self.link.disarm_async(v.index)
                self.events.emit(self.now(), "disarm_sent", vehicle=v.index)
                self._landed_since[v.index] = now
