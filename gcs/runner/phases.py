"""The lifecycle's phases, as a table from phase to handler (``HANDLERS``).

Each handler ``(run, m, now, ticked)`` acts for one cycle in its phase on the runner
``run`` (``lifecycle.FlightRunner``, its context: link, plan, events, cycles): it may
send commands (before the cycle's setpoints), stream setpoints (adding the vehicles
it ticked to ``ticked``) and move to the next phase with ``run.enter``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from gcs.exit_codes import ExitCode
from gcs.link import Measurements
from gcs.link.mav import mavlink

from .lifecycle_types import BAD_STATES, Phase
from .takeoff import AnchoredTrajectory

if TYPE_CHECKING:
    from .lifecycle import FlightRunner


def preflight(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    plan = run.plan
    if plan.feasibility_problem is not None:
        run.finish(ExitCode.FAILED, f"preflight: infeasible: {plan.feasibility_problem}")
        return
    vehicles = run.link.vehicles
    ready = m.ok and all(v.heartbeat is not None for v in vehicles)
    waited = run.in_phase_s()
    if not ready:
        if waited >= plan.preflight_timeout_s:
            run.finish(ExitCode.FAILED, "preflight: no fresh telemetry from "
                       + ", ".join(m.stale or ["every vehicle"]))
        return
    if run.rates_pending is None:
        # asked here, not in connect(): in lockstep the clock moves only while stepping
        run.submit_all(run.request_rates, list(range(plan.n)))
        run.rates_pending = run.pending
    rates_done = all(p.done for _, ps in run.rates_pending for p in ps)
    if (len(run.battery) < plan.n or not rates_done) and waited < plan.preflight_timeout_s:
        return  # give SYS_STATUS a chance; without it the battery is not checked
    for _, ps in run.rates_pending:
        for p in ps:
            if p.done and not p.result.accepted:
                run.events.emit(run.now(), "warning", what=str(p.result))
    run.rates_pending = []
    for v in vehicles:
        if v.heartbeat.system_status in BAD_STATES:
            run.finish(ExitCode.FAILED, f"preflight: {v.name} reports system status "
                       f"{v.heartbeat.system_status} (critical)")
            return
        b = run.battery.get(v.index)
        if b is not None and b < plan.min_battery:
            run.finish(ExitCode.FAILED, f"preflight: {v.name} battery at {b:.0%}, "
                       f"below {plan.min_battery:.0%}")
            return
    grounded = [v.index for v in vehicles if not v.armed]
    if grounded and plan.ground_to_ground:
        # every vehicle stands beside the load; the plan's own take-off lifts them
        still = [i for i in range(plan.n) if _standing_still(run, m, now, i)]
        if len(still) < plan.n:
            if waited >= plan.preflight_timeout_s:
                moving = [vehicles[i].name for i in range(plan.n) if i not in still]
                run.finish(ExitCode.FAILED, f"preflight: {', '.join(moving)} on the ground but "
                           "the position estimate still moves: the EKF has not settled")
            return
        if plan.anchor_stands is not None:
            shifts = [run.link.vehicles[i].anchor_origin(np.array(plan.anchor_stands[i]))
                      for i in range(plan.n)]
            run.events.emit(run.now(), "origins_anchored",
                            shifts=[None if s is None else [round(float(v), 4) for v in s]
                                    for s in shifts])
            run.standing_z = [float(x[2]) for x in plan.anchor_stands]
        else:
            run.standing_z = [float(z) for z in m.x_Q[:, 2]]  # the fence takes them in
    elif grounded:
        if plan.has_load:
            run.finish(ExitCode.FAILED, "preflight: vehicles "
                       f"{grounded} are disarmed; a load mission starts airborne (or from "
                       "the ground with a ground_to_ground section)")
            return
        if plan.n != 1:
            run.finish(ExitCode.FAILED, "preflight: a take-off from the ground is "
                       "supported for one vehicle only")
            return
        if not _standing_still(run, m, now, 0):
            if waited >= plan.preflight_timeout_s:
                speed = float(np.linalg.norm(m.v_Q[0]))
                run.finish(ExitCode.FAILED, f"preflight: {vehicles[0].name} is on the ground "
                           f"but its position estimate still moves ({speed:.2f} m/s): the "
                           "EKF has not settled")
            return
        run.trajectory = AnchoredTrajectory(run.trajectory, m.x_Q[0], plan.takeoff)
        run.standing_z = [float(m.x_Q[0][2])]  # the fence takes it in (admit_ground)
        run.takeoff_s = run.trajectory.takeoff_s
        run.events.emit(run.now(), "anchored", standing=m.x_Q[0],
                        takeoff_s=run.takeoff_s)
    run.enter(Phase.STREAM, "preflight passed", battery=run.battery,
              on_ground=grounded)
    stream(run, m, now, ticked)


def _standing_still(run: FlightRunner, m: Measurements, now: float, i: int) -> bool:
    """Whether vehicle i's estimate has been at rest for ``plan.ground_settle_s``: a real
    EKF just booted reports a vehicle on the ground rising at 1.5 m/s and a metre up
    for a second or two (PX4 SIH), and a take-off anchored there starts from nowhere."""
    plan = run.plan
    if float(np.linalg.norm(m.v_Q[i])) > plan.ground_still_mps:
        run.still_since.pop(i, None)
        return False
    return now - run.still_since.setdefault(i, now) >= plan.ground_settle_s


def stream(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    if run.in_phase_s() < run.plan.stream_s:
        run.stream_hold(m, ticked)
        return
    run.enter(Phase.OFFBOARD, f"setpoints streamed for {run.plan.stream_s:g} s")
    run.submit_all(lambda i: run.link.set_mode_async(i, "OFFBOARD"),
                   list(range(run.plan.n)))
    if all(v.armed for v in run.link.vehicles):
        run.engage(now, m, ticked)
    else:
        run.stream_hold(m, ticked)


def _answered(run: FlightRunner, m: Measurements, now: float, ticked: set[int],
              what: str) -> bool:
    """Keep streaming while the phase's commands are out; True once all were accepted
    (a refusal aborts, naming ``what`` was refused)."""
    keep_streaming(run, m, now, ticked)
    if run.stopping():
        return False
    done, refusal = run.pending_outcome()
    if refusal is not None:
        run.start_abort(f"{what} refused: {refusal}")
        return False
    return done


def offboard(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    if _answered(run, m, now, ticked, "OFFBOARD"):
        run.offboard_since = now
        run.enter(Phase.ARM, "every vehicle accepted OFFBOARD")
        disarmed = [v.index for v in run.link.vehicles if not v.armed]
        run.pending = []
        run.arm_todo = disarmed if disarmed and run.t_engage is None else None


def keep_streaming(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    if run.t_engage is None:
        run.stream_hold(m, ticked)
    else:
        run.stream_fly(m, now, ticked)


def arm(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    if run.arm_todo:
        run.submit_all(lambda i: run.link.arm_async(i), run.arm_todo)
        run.events.emit(run.now(), "arming", vehicles=run.arm_todo)
        run.arm_todo = None
        run.engage(now, m, ticked)  # the ARM went out before this cycle's setpoints
        return
    if _answered(run, m, now, ticked, "ARM"):
        nxt = Phase.TAKEOFF if run.takeoff_s > 0 else Phase.FLY
        run.enter(nxt, "every vehicle armed" if run.pending else "all armed already")
        run.pending = []
        for i in range(run.plan.n):
            run.request_rates(i, stops=True)


def takeoff(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    run.stream_fly(m, now, ticked)
    if not run.stopping() and run.tau >= run.takeoff_s:
        run.enter(Phase.FLY, "take-off segment done", tau=run.tau)


def fly(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    # as ``sim``: cycles at tau = 0, dt, ..., duration - dt (takeoff first, if any)
    end = run.takeoff_s + run.plan.duration_s - 0.5 * run.plan.control_period_s
    if now - run.t_engage >= end:
        begin_end(run, m, now, ticked)
        return
    run.stream_fly(m, now, ticked)


def begin_end(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    mode = "AUTO.LOITER" if run.plan.end_action == "hold" else "AUTO.LAND"
    run.enter(Phase.END, f"reference done at tau = {run.tau:.3f} s", action=mode)
    run.fly_cycle.recorder = None  # the run's record ends with the reference
    run.offboard_since = None
    run.submit_all(lambda i: run.link.set_mode_async(i, mode), list(range(run.plan.n)))
    run.stream_cycle(m, run.fly_cycle, now - run.t_engage, ticked, check=False)


def end(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    done, refusal = run.pending_outcome()
    if refusal is not None:
        run.start_abort(f"end: {refusal}")
        return
    if not done:
        run.stream_cycle(m, run.fly_cycle, now - run.t_engage, ticked, check=False)
        return
    if run.plan.end_action == "hold":
        run.finish(ExitCode.OK, None)
    else:
        run.enter(Phase.DISARM, "every vehicle landing")


def disarm(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    vehicles = run.link.vehicles
    if all(v.armed is False for v in vehicles):
        run.finish(ExitCode.OK, None)
        return
    if run.in_phase_s() > run.plan.land_timeout_s:
        run.start_abort(f"landing not confirmed within {run.plan.land_timeout_s:g} s")
        return
    for v in vehicles:
        landed = v.telemetry.landed_state == mavlink.MAV_LANDED_STATE_ON_GROUND
        if not (landed and v.armed):
            run.landed_since.pop(v.index, None)
            continue
        since = run.landed_since.setdefault(v.index, now)
        if now - since >= run.plan.disarm_after_s and not v.commands.busy:
            run.link.disarm_async(v.index)
            run.events.emit(run.now(), "disarm_sent", vehicle=v.index)
            run.landed_since[v.index] = now


def abort(run: FlightRunner, m: Measurements, now: float, ticked: set[int]) -> None:
    if run.abort_seq.step(now):
        run.finish(ExitCode.FAILED, run.abort_reason)


Handler = Callable[["FlightRunner", Measurements, float, set[int]], None]
# One cycle in each phase (CONNECT is the runner's discovery, DONE ends the loop).
HANDLERS: dict[Phase, Handler] = {
    Phase.PREFLIGHT: preflight, Phase.STREAM: stream, Phase.OFFBOARD: offboard,
    Phase.ARM: arm, Phase.TAKEOFF: takeoff, Phase.FLY: fly, Phase.END: end,
    Phase.DISARM: disarm, Phase.ABORT: abort,
}
