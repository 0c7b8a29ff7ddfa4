"""The mission lifecycle of ``cooplift fly``: an explicit state machine, one cycle at a time.

    CONNECT -> PREFLIGHT -> STREAM -> OFFBOARD -> ARM -> [TAKEOFF] -> FLY -> END
            -> [DISARM] -> DONE;     any active phase -> ABORT -> DONE

Every cycle: poll the link, take a snapshot, run the monitors, let the current
phase act (commands are sent before the cycle's setpoints, so the setpoints of
the cycle that engages OFFBOARD are the first ones flown), send setpoints, and
let the pacer end the cycle (lockstep step or wall-clock period). Commands are
asynchronous: the loop never blocks on a vehicle, and setpoints keep streaming
while an ACK is awaited (PX4 needs the stream before and during OFFBOARD).

Mission time tau starts at the engaging cycle (the one whose setpoints take
effect: the OFFBOARD switch when every vehicle is armed, else the ARM). From
then on the control cycle is the one ``cooplift sim`` runs, fed from the wire.
Every transition is an event with its time and reason (``events.jsonl``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from gcs.exit_codes import ExitCode
from gcs.link import GroundLink, Measurements, PendingCommand
from gcs.link.mav import MAVLinkMessage

from .abort import AbortSequence
from .cycle import ControlCycle
from .events import EventLog
from .fly_monitors import FlyMonitor
from .lifecycle_types import MONITORED, FlyPlan, FlyResult, Phase
from .pacing import Pacer, tap_vehicle_frames
from .phases import HANDLERS

CycleFactory = Callable[[object, bool], ControlCycle]  # (trajectory, recording) -> cycle


class FlightRunner:
    """Runs one mission over ``link``; ``run() -> FlyResult``.

    make_cycle(trajectory, recording): a fresh ``ControlCycle`` (own controller); with
    recording, it writes the recorder and runs the safety monitor. on_cycle(runner):
    called after every cycle (tests inject faults there).
    """

    def __init__(self, link: GroundLink, pacer: Pacer, plan: FlyPlan, trajectory: object,
                 make_cycle: CycleFactory, monitor: FlyMonitor, events: EventLog,
                 progress: Callable[[float, float], None] | None = None,
                 on_cycle: Callable[[FlightRunner], None] | None = None) -> None:
        self.link, self.pacer, self.plan = link, pacer, plan
        self.clock = pacer.clock
        self.trajectory = trajectory
        self.make_cycle = make_cycle
        self.monitor, self.events = monitor, events
        self.progress, self.on_cycle = progress, on_cycle
        self.wall = getattr(pacer, "wall", None) or self.clock
        self.phase = Phase.CONNECT
        self.t0 = self.clock.now()
        self.w0 = self.wall.now()
        self.operator_abort = False
        self.tau = 0.0
        self.t_engage: float | None = None
        self.takeoff_s = 0.0
        self.battery: dict[int, float] = {}
        self.result: FlyResult | None = None
        self.hold_cycle: ControlCycle | None = None
        self.fly_cycle: ControlCycle | None = None
        self._phases_told = 0
        self.pending: list[tuple[int, PendingCommand]] = []
        self._entered = self.t0
        self.abort_seq: AbortSequence | None = None
        self.abort_reason: str | None = None
        self._last_phase = Phase.CONNECT
        self.offboard_since: float | None = None
        self.landed_since: dict[int, float] = {}
        self.still_since: dict[int, float] = {}  # vehicles on the ground at rest since
        self.arm_todo: list[int] | None = None
        self.rates_pending: list[tuple[int, list[PendingCommand]]] | None = None
        self.setpoints_sent = 0
        self.cycles = 0
        self._own_stalls_seen = 0
        self.standing_z: list[float] = []  # vehicles that take off from the ground
        self.bridge: object = None  # the embedded bridge, when there is one (hooks)

    # -- bookkeeping ------------------------------------------------------------------
    def now(self) -> float:
        return self.clock.now() - self.t0

    def enter(self, phase: Phase, reason: str, **fields: object) -> None:
        self.events.emit(self.now(), "phase", phase=phase.value, previous=self.phase.value,
                         reason=reason, wall_s=round(self.wall.now() - self.w0, 3), **fields)
        if phase is not Phase.DONE:
            self._last_phase = phase
        self.phase = phase
        self._entered = self.clock.now()

    def stopping(self) -> bool:
        return self.phase in (Phase.ABORT, Phase.DONE)

    def in_phase_s(self) -> float:
        return self.clock.now() - self._entered

    def finish(self, code: int, reason: str | None) -> None:
        self.monitor.finish(self.now())
        self.result = FlyResult(code, code == ExitCode.OK, reason, self._last_phase, self.tau,
                                self.takeoff_s, self.cycles, self.setpoints_sent,
                                self.monitor.gaps)
        self.enter(Phase.DONE, reason or "mission completed", exit_code=code)

    def _tap(self, i: int, msg: MAVLinkMessage, _t: float) -> bool:
        if msg.get_type() == "SYS_STATUS" and msg.battery_remaining >= 0:
            self.battery[i] = msg.battery_remaining / 100.0
        return False

    # -- the loop -------------------------------------------------------------------
    def run(self) -> FlyResult:
        self.link.open()
        tap_vehicle_frames(self.link, self._tap)
        self.pacer.attach(self.link)
        self.events.emit(self.now(), "phase", phase=Phase.CONNECT.value, previous=None,
                         reason="start", mission=self.plan.mission)
        try:
            report = self._discover()
            self.events.emit(self.now(), "discovery", ok=report.ok, report=str(report))
            if not report.ok:
                self.finish(ExitCode.LINK, "link: " + "; ".join(report.problems))
                self.result.link_problems = list(report.problems)
                return self.result
            self.enter(Phase.PREFLIGHT, "every vehicle found")
            while self.result is None:
                self._cycle()
        except KeyboardInterrupt:  # a second Ctrl-C: still tell every vehicle, wait for none
            if self.result is None:
                if self.phase not in (Phase.CONNECT, Phase.PREFLIGHT):
                    seq = AbortSequence(self.link, self.plan.abort, self.events, self.wall,
                                        self.t0)
                    seq.fire_only(self.clock.now())
                self.finish(ExitCode.FAILED, self.abort_reason or "operator abort (hard exit)")
        return self.result

    def _discover(self):  # -> gcs.link.DiscoveryReport
        """Wait for every vehicle (and read its AUTOPILOT_VERSION), then for the tracker
        while the pacer runs: a lockstep bridge's tracker speaks only as time moves."""
        link = self.link
        w0 = self.wall.now()
        self.pacer.prime(link)
        link.connect(self.plan.connect_timeout_s, wait_for_tracker=False)
        end = w0 + self.plan.connect_timeout_s
        while (link.load is not None and not link.load.found and self.wall.now() < end
               and all(v.found for v in link.vehicles)):
            self.pacer.end_cycle(link, set())
        return link.report(self.wall.now() - w0)

    def _cycle(self) -> None:
        link = self.link
        now = self.clock.now()
        m = link.snapshot(now)
        if self.phase in MONITORED:  # gaps count while flying, not at default rates
            self.monitor.observe(self.now(), m)
        if self.phase in MONITORED or self.phase is Phase.PREFLIGHT:
            reason = self._watch(m, now)
            if reason is not None and self.phase is Phase.PREFLIGHT:
                self.finish(ExitCode.FAILED, f"{reason} before any command"  # nothing to undo
                             f"{self._own_stall_note()}")
                return
            if reason is not None:
                self.start_abort(reason)
        ticked: set[int] = set()
        HANDLERS[self.phase](self, m, now, ticked)
        self.cycles += 1
        if self.result is None:
            self.pacer.end_cycle(link, ticked)
            self._note_own_stalls()
        if self.on_cycle is not None:
            self.on_cycle(self)

    def _watch(self, m: Measurements, now: float) -> str | None:
        if self.operator_abort:
            return "operator abort (Ctrl-C)"
        if self.plan.max_wall_s is not None and self.wall.now() - self.w0 > self.plan.max_wall_s:
            return f"wall-time guard: the run took more than {self.plan.max_wall_s:g} s"
        if self.phase is Phase.PREFLIGHT:
            return None  # missing data fails preflight below, without an abort
        reason = self.monitor.check_link(now, m, self.link, self.pacer.own.resumed_at)
        if reason is None and self.offboard_since is not None:
            reason = self.monitor.check_offboard(self.link, self.offboard_since)
        return reason

    # -- setpoints --------------------------------------------------------------------
    def stream_cycle(self, m: Measurements, cycle: ControlCycle, tau: float, ticked: set[int],
                check: bool) -> None:
        try:
            res = cycle.step(m.at(tau))
        except (ValueError, ArithmeticError) as exc:
            self.start_abort(f"controller failed at tau = {tau:.3f} s: {exc}")
            return
        reason = res.abort if check else None
        plan = getattr(cycle.controller, "plan", None)  # ground to ground
        if check and plan is not None:
            self._tell_phases(cycle.controller.phase_log)
        if check and reason is None and not (plan is not None and plan.slack_expected(tau)):
            reason = self.monitor.check_cables(
                tau, m, res.output.desired_tensions if self.plan.has_load else None,
                [v.name for v in self.link.vehicles])
        if reason is not None:
            self.start_abort(reason)
            return
        sp = res.setpoints
        for i in range(self.plan.n):
            attitude = None if sp.attitude is None else sp.attitude[i]
            if self.link.send_rates_thrust(i, sp.body_rates[i], float(sp.thrust_normalized[i]),
                                           attitude):
                ticked.add(i)
                self.setpoints_sent += 1

    def _tell_phases(self, log: list[tuple[float, str]]) -> None:
        """A ground-to-ground controller's phases, as events, once each."""
        for tau, phase in log[self._phases_told:]:
            self.events.emit(self.now(), "mission_phase", phase=phase, tau=round(tau, 6))
        self._phases_told = len(log)

    def stream_hold(self, m: Measurements, ticked: set[int]) -> None:
        if self.hold_cycle is None:
            self.hold_cycle = self.make_cycle(self.trajectory, False)
        self.stream_cycle(m, self.hold_cycle, 0.0, ticked, check=False)

    def engage(self, now: float, m: Measurements, ticked: set[int]) -> None:
        """This cycle's setpoints are the first flown: tau = 0, a fresh recording cycle."""
        self.t_engage = now
        self.tau = 0.0
        self.fly_cycle = self.make_cycle(self.trajectory, True)
        if self.fly_cycle.monitor is not None:
            self.fly_cycle.monitor.admit_ground(self.standing_z)
        self.events.emit(self.now(), "engaged", tau=0.0)
        self.stream_cycle(m, self.fly_cycle, 0.0, ticked, check=True)

    def stream_fly(self, m: Measurements, now: float, ticked: set[int]) -> None:
        self.tau = now - self.t_engage
        self.stream_cycle(m, self.fly_cycle, self.tau, ticked, check=True)
        if self.progress is not None:
            self.progress(self.tau, self.takeoff_s + self.plan.duration_s)

    def submit_all(self, fn: Callable[[int], Any], who: list[int]) -> None:
        self.pending = [(i, fn(i)) for i in who]

    def request_rates(self, i: int, stops: bool = False) -> list[PendingCommand]:
        """The controller's inputs (hz > 0), or the stops of unused streams (hz < 0): those
        go out once flying, so that no OFFBOARD or ARM waits behind them in the queue."""
        return [self.link.set_message_interval(i, name, hz)
                for name, hz in self.plan.telemetry_rates_hz.items() if (hz < 0) == stops]

    def pending_outcome(self) -> tuple[bool, str | None]:
        """(all done, first refusal as one line)."""
        if not all(p.done for _, p in self.pending):
            return False, None
        for _, p in self.pending:
            if not p.result.accepted:
                return True, str(p.result)
        return True, None

    # -- abort ----------------------------------------------------------------------
    def _note_own_stalls(self) -> None:
        stalls = self.pacer.stats.own_stalls
        for t, wall_s in stalls[self._own_stalls_seen:]:
            self.events.emit(self.now(), "ground_station_stall", resumed_t=round(t, 4),
                             wall_s=round(wall_s, 3))
        self._own_stalls_seen = len(stalls)

    def _own_stall_note(self) -> str:
        """Why an abort may be the ground station's own doing: a stall of its own within
        a heartbeat timeout before it (empty when there was none)."""
        stalls = self.pacer.stats.own_stalls
        if not stalls:
            return ""
        t, wall_s = stalls[-1]
        if self.clock.now() - t > self.monitor.s.heartbeat_timeout_s:
            return ""
        return (f" (the ground station itself did not look at its links for {wall_s:.2f} s "
                f"of wall time, until t = {t:.2f} s: its own stall, not the vehicles')")

    def start_abort(self, reason: str) -> None:
        if self.phase in (Phase.ABORT, Phase.DONE):
            return
        reason += self._own_stall_note()
        self.abort_reason = reason
        self.offboard_since = None
        self.enter(Phase.ABORT, reason, action=self.plan.abort.action)
        self.abort_seq = AbortSequence(self.link, self.plan.abort, self.events, self.wall, self.t0)
        self.abort_seq.start(self.clock.now())


__all__ = ["FlightRunner", "FlyPlan", "FlyResult", "Phase"]
