"""The ground-station side of the bridge's lockstep protocol (docs/bridge.md, "Lockstep").

Simulated time advances one step only when every gated vehicle has been *ticked*
(a SET_ATTITUDE_TARGET, or COMMAND_LONG 31011 with param1 = 2). The bridge then
runs the step, sends its telemetry, and ends it with a *step marker* per vehicle:
COMMAND_ACK {command 31011, ACCEPTED, progress 100, result_param2 = time_boot_ms at
the end of the step}. One step per round trip:

    clock = LockstepClock()
    link = BlockingLink(cfg, clock=clock)
    lockstep = Lockstep(link, clock, LockstepSettings())
    link.connect(10.0); lockstep.enable()
    while flying:
        m = link.snapshot()                       # the state at clock.now()
        for i, (rates, thrust) in enumerate(controller(m)):
            link.send_rates_thrust(i, rates, thrust)   # these are the ticks
        lockstep.step()                           # steps the un-ticked, waits for markers

The clock is the simulated time the markers report; every link timer (command
retries, staleness, heartbeats) then runs on simulated time, as the bridge's own
timers do. A blocking command in lockstep needs steps to time out: pass
``while_waiting=lockstep.step``, or a function streaming setpoints to every gated
vehicle (those are ticks: the bridge steps on each round and the clock follows).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from gcs.clock import ManualClock
from gcs.link.commands import CommandResult
from gcs.link.discovery import DiscoveryReport
from gcs.link.ground_link import GroundLink
from gcs.link.mav import MAVLinkMessage, mavlink
from gcs.link.vehicle import VehicleLink
from gcs.runner.pacing import LOCKSTEP_COMMAND

STEP, GATE, UNGATE = 2.0, 1.0, 0.0
MARKER_PROGRESS = 100


# simulated time (s) from the bridge's step markers; moves only forward
LockstepClock = ManualClock


@dataclass(frozen=True)
class LockstepSettings:
    """marker_timeout_s: wall time to wait for a step's markers before reporting the
    missing vehicles (the bridge falls back to real time after its own client timeout)."""

    marker_timeout_s: float = 2.0
    wait_step_s: float = 0.002

    def __post_init__(self) -> None:
        if not self.marker_timeout_s > 0:
            raise ValueError(f"marker_timeout_s: must be > 0, got {self.marker_timeout_s!r}")
        if not self.wait_step_s > 0:
            raise ValueError(f"wait_step_s: must be > 0, got {self.wait_step_s!r}")


@dataclass(frozen=True)
class StepResult:
    """ok: every gated vehicle's marker came; t: simulated time at the end of the step
    (s); missing: names of vehicles whose marker did not come in time."""

    ok: bool
    t: float
    missing: tuple[str, ...] = ()


class Lockstep:
    """Drives the bridge's lockstep from the ground station: ticks, steps, markers."""

    def __init__(self, link: GroundLink, clock: LockstepClock,
                 settings: LockstepSettings | None = None) -> None:
        if link.clock is not clock:
            raise ValueError("clock: the GroundLink must have been built with this LockstepClock")
        self.link = link
        self.clock = clock
        self.settings = settings if settings is not None else LockstepSettings()
        n = len(link.vehicles) or len(link.config.vehicles)
        self.gated = set(range(n))  # the bridge gates every vehicle at start
        self._markers = [0] * n
        self._marker_t = [0.0] * n
        self._ticks_at_step = [0] * n
        self.steps = 0
        link.listeners.append(self._on_frame)

    def _on_frame(self, v: VehicleLink, msg: MAVLinkMessage, _now: float) -> bool:
        if (msg.get_type() == "COMMAND_ACK" and msg.command == LOCKSTEP_COMMAND
                and msg.progress == MARKER_PROGRESS
                and msg.result == mavlink.MAV_RESULT_ACCEPTED):
            self._markers[v.index] += 1
            self._marker_t[v.index] = msg.result_param2 / 1000.0
            # the bridge has run the step: the clock follows at once, also for steps the
            # ticks of a streaming ``while_waiting`` caused outside ``step()``
            self.clock.advance_to(self._marker_t[v.index])
            return True
        return False

    def connect(self, timeout_s: float) -> DiscoveryReport:
        """``GroundLink.connect`` for lockstep: the vehicles answer while time stands
        still, but the load tracker sends only as simulated time moves, so step (with
        step commands) until it is heard too or ``timeout_s`` of wall time passes."""
        link = self.link
        wall0 = link.wall.now()
        link.connect(timeout_s, wait_for_tracker=False)
        wall_end = wall0 + timeout_s
        while (link.load is not None and not link.load.found
               and link.wall.now() < wall_end):
            if not all(link.vehicles[i].found for i in self.gated):  # cannot step
                break
            self.step()
        return link.report(link.wall.now() - wall0)

    # -- gating ------------------------------------------------------------------
    def _gate_all(self, param1: float, indices: Sequence[int] | None) -> list[CommandResult]:
        idx = list(range(len(self.link.vehicles))) if indices is None else list(indices)
        pending = [self.link.command(i, LOCKSTEP_COMMAND, (param1,)) for i in idx]
        # the bridge answers at once without stepping; the wall guard bounds the wait
        results = self.link.wait(pending)
        for i, r in zip(idx, results, strict=True):
            if r.accepted:
                (self.gated.add if param1 == GATE else self.gated.discard)(i)
        return results

    def enable(self, indices: Sequence[int] | None = None) -> list[CommandResult]:
        """Gate the vehicles (all by default). A real PX4, or the bridge in real-time
        mode, answers UNSUPPORTED: check ``all(r.accepted for r in results)``."""
        return self._gate_all(GATE, indices)

    def disable(self, indices: Sequence[int] | None = None) -> list[CommandResult]:
        """Ungate: with no vehicle gated the bridge free-runs in real time."""
        return self._gate_all(UNGATE, indices)

    # -- stepping ----------------------------------------------------------------
    def _step_command(self, i: int) -> None:
        v = self.link.vehicles[i]
        if v.sysid is not None:
            v.send(mavlink.MAVLink_command_long_message(
                v.sysid, v.compid, LOCKSTEP_COMMAND, 0, STEP, 0, 0, 0, 0, 0, 0))

    def _wait_markers(self, before: list[int]) -> list[int]:
        link = self.link
        wall_end = link.wall.now() + self.settings.marker_timeout_s

        def waiting() -> list[int]:
            return [i for i in sorted(self.gated) if self._markers[i] == before[i]]

        while waiting():
            link.poll()
            if not waiting() or link.wall.now() >= wall_end:
                break
            link.wait_readable(self.settings.wait_step_s)
        return waiting()

    def step(self) -> StepResult:
        """Tick every gated vehicle not ticked by a setpoint since the last step, then
        pump until each gated vehicle's marker arrives (or ``marker_timeout_s`` of wall
        time passes: the result names who is missing); the clock moves to the step's end.
        After the bridge's client timeout (real-time fallback) the next tick resumes
        lockstep, so a paused ground station just carries on."""
        link = self.link
        before = list(self._markers)
        for i in sorted(self.gated):
            if link.vehicles[i].setpoints_sent == self._ticks_at_step[i]:
                self._step_command(i)
        missing = self._wait_markers(before)
        for i in range(len(self._ticks_at_step)):
            self._ticks_at_step[i] = link.vehicles[i].setpoints_sent
        done = [self._marker_t[i] for i in sorted(self.gated) if i not in missing]
        if done:
            self.clock.advance_to(max(done))
        # the tracker's frames for the step were sent before any marker, maybe on another
        # socket read before the markers' in this poll: drain once more at the new time
        link.poll()
        self.steps += 1
        return StepResult(not missing, self.clock.now(),
                          tuple(link.vehicles[i].name for i in missing))

    def close(self) -> None:
        if self._on_frame in self.link.listeners:
            self.link.listeners.remove(self._on_frame)
