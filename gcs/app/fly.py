"""``cooplift fly`` end to end: link (+ embedded bridge) -> lifecycle -> outputs.

Writes into the output directory, each file flushed as it is written:
``flight.tlog`` (every MAVLink frame in and out), ``timeseries.csv`` (one row per
control cycle of the flown reference, as ``cooplift sim``), ``events.jsonl`` and,
at the end, ``metrics.json`` (the keys of ``sim`` plus ``abort_reason``,
``setpoints_sent``, ``telemetry_gaps``, ``exit_code``, ``phase``) and the plots.

With no connection strings the mission's embedded bridge is started in this
process (a thread), in lockstep by default: its simulated time is the run's clock.
``FlyOptions.link_faults`` puts fault proxies on its links (``gcs.app.fly_faults``;
their counters go to ``metrics.json`` under ``link_faults``).
"""

from __future__ import annotations

import select
import signal
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gcs.clock import WallClock
from gcs.exit_codes import ExitCode
from gcs.link import GroundLink, LinkError
from gcs.mission import MissionSpec, views, write_mission
from gcs.mission.preflight import flat_model
from gcs.runner.abort import AbortSettings
from gcs.runner.cycle import ControlCycle
from gcs.runner.events import EventLog
from gcs.runner.fly_monitors import FlyMonitor, FlyMonitorSettings
from gcs.runner.interrupts import CtrlC
from gcs.runner.latency import LatencyCompensator
from gcs.runner.lifecycle import FlightRunner, FlyPlan, FlyResult, Phase
from gcs.runner.metrics import compute_metrics, pickup_metrics, write_metrics
from gcs.runner.monitor import SafetyMonitor
from gcs.runner.pacing import LockstepPacer, WallPacer
from gcs.runner.recorder import Recorder
from gcs.view.views import open_views

from .fly_setup import (
    FlyViews,
    Ports,
    bridge_setup,
    embedded_urls,
    link_config,
    telemetry_rates,
)
from .kernels import prepare, warm_controller

if TYPE_CHECKING:  # the fault proxies are the simulator's: imported where used
    from .fly_faults import FaultRig, LinkPair


@dataclass
class FlyOptions:
    """connect: vehicle connection strings (None: start the embedded bridge).
    tracker: the load tracker's (None: vehicle 0's). realtime: pace on the wall clock
    (always so with ``connect``; for the embedded bridge, run it in real time too).
    ports: of the embedded bridge. on_cycle: per-cycle hook (tests inject faults).
    mission_path: the mission file, for an embedded bridge in a child process
    (``cooplift bridge``: two cores, no shared interpreter lock); None: a thread."""

    out_dir: Path
    connect: list[str] | None = None
    tracker: str | None = None
    realtime: bool = False
    ports: Ports = field(default_factory=Ports)
    plots: bool = True
    progress: Callable[[float, float], None] | None = None
    on_cycle: Callable[[FlightRunner], None] | None = None
    plan_overrides: dict[str, Any] = field(default_factory=dict)
    sysids: list[int | None] | None = None
    mission_path: Path | None = None  # given: the embedded bridge runs as a child process
    # (per vehicle (uplink, downlink) or None, the tracker's or None): embedded bridge only
    link_faults: tuple[list[LinkPair | None], LinkPair | None] | None = None
    view: str | None = None  # Rerun: "" spawns the viewer, else an .rrd path to write
    mcap: Path | None = None  # the flight as MCAP, written as it flies


@dataclass
class FlyOutcome:
    result: FlyResult
    metrics: dict[str, Any]
    events: EventLog
    recorder: Recorder
    out_dir: Path
    bridge: Any = None
    runner: FlightRunner | None = None


def make_plan(spec: MissionSpec, fv: FlyViews, **overrides: Any) -> FlyPlan:
    pickup = views.pickup_plan(spec)
    stands = (tuple(tuple(float(v) for v in x) for x in pickup.stands)
              if pickup is not None and spec.ground_to_ground.anchor_origins else None)
    kw: dict[str, Any] = dict(anchor_stands=stands,
        mission=spec.name, n=spec.n, has_load=spec.load is not None,
        duration_s=views.flight_duration(spec), ground_to_ground=spec.ground_to_ground is not None,
        control_period_s=1.0 / spec.simulation.control_rate_hz, end_action=spec.end.action,
        abort=AbortSettings(action=spec.abort.action),
        feasibility_problem=fv.feasibility_problem, telemetry_rates_hz=telemetry_rates(spec))
    kw.update(overrides)
    return FlyPlan(**kw)


def cycle_factory(fv: FlyViews, recorder: Recorder) -> Callable[[object, bool], ControlCycle]:
    """Fresh controller per call; the recording cycle also runs the safety monitor."""

    def make(trajectory: object, recording: bool) -> ControlCycle:
        controller = views.mission_controller(fv.spec, fv.controller_config, trajectory)
        comp = LatencyCompensator(fv.response) if fv.response is not None else None
        plan = getattr(controller, "plan", None)
        monitor = (SafetyMonitor(fv.limits, None if plan is None else plan.slack_expected)
                   if recording else None)
        return ControlCycle(controller, trajectory, fv.thrust_models,
                            recorder if recording else None, monitor, comp, fv.flat_model,
                            attitude_mode=fv.spec.controller.setpoint_mode == "attitude")

    return make


class BridgeProcess:
    """``cooplift bridge MISSION`` as a child process; ``stop`` sends it SIGINT. Its
    endpoints line comes after it compiled its kernels (a cold cache: tens of seconds)."""

    def __init__(self, mission: Path, bridge_args: list[str], log_path: Path,
                 ready_timeout_s: float = 180.0) -> None:
        argv = [sys.executable, "-m", "gcs", "bridge", str(mission), "--exit-with-parent",
                *bridge_args]
        self._log = log_path.open("w", encoding="utf-8")  # its stderr: never a full pipe
        self.proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=self._log, text=True)
        self.argv = argv
        # its ports are bound once it prints its endpoints: only then can it hear us
        ready, _, _ = select.select([self.proc.stdout], [], [], ready_timeout_s)
        line = self.proc.stdout.readline() if ready else ""
        if not line.startswith("cooplift bridge"):
            self.stop()
            raise OSError(f"bridge process not ready after {ready_timeout_s:g} s")

    def describe(self) -> str:
        return " ".join(self.argv[2:])

    def stop(self, timeout: float = 5.0) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout)
        self.proc.communicate()
        self._log.close()
        if self.proc.returncode not in (0, -signal.SIGINT):
            tail = Path(self._log.name).read_text(encoding="utf-8").strip().splitlines()[-1:]
            raise RuntimeError(f"bridge process exited {self.proc.returncode}: "
                               f"{tail[0] if tail else 'no message'}")


def _start_bridge(spec: MissionSpec, fv: FlyViews, options: FlyOptions, lockstep: bool,
                  rig: FaultRig | None = None) -> Any:
    if options.mission_path is not None:
        ports = options.ports
        return BridgeProcess(options.mission_path, [
            "--lockstep" if lockstep else "--realtime", "--port-base", str(ports.vehicle_base),
            "--gcs-port-base", str(ports.gcs_base), "--mocap-port", str(ports.mocap)],
            options.out_dir / "bridge.log")
    from sim_bridge.bridge import LOCKSTEP, REALTIME, Bridge

    setup = bridge_setup(spec, fv, options.ports)
    bridge = Bridge(*(rig.setup(setup) if rig is not None else setup),
                    clock_mode=LOCKSTEP if lockstep else REALTIME)
    return bridge.start()


def _fault_rig(options: FlyOptions, embedded: bool, lockstep: bool) -> FaultRig | None:
    """ValueError (one line) for faults fly cannot inject."""
    if options.link_faults is None:
        return None
    vehicles, tracker = options.link_faults
    if all(v is None for v in vehicles) and tracker is None:
        return None
    if not embedded:
        raise ValueError("faults: only on the embedded bridge's links (with --connect, put "
                         "python -m sim_bridge.faults in front of the vehicle)")
    if options.mission_path is not None:
        raise ValueError("faults: not with --bridge-process (the bridge runs in a thread)")
    from .fly_faults import FaultRig

    return FaultRig(list(vehicles), tracker, options.ports, lockstep)


def prepare_fly_kernels(spec: MissionSpec, fv: FlyViews, embedded_thread: bool) -> Any:
    """Compile or load the ground station's kernels (and the embedded bridge's, when it
    runs in this process) before any link opens: a ground station busy compiling does
    not look at its links while the vehicles' clocks run."""
    make = cycle_factory(fv, Recorder(spec.n, None))
    has_load = spec.load is not None
    nominal = fv.flat_model if fv.flat_model is not None or not has_load else \
        flat_model(spec, believed=True)  # ground to ground: the nominal states to warm on
    warmers = [lambda: warm_controller(lambda: make(fv.trajectory, False), fv.trajectory,
                                       nominal, spec.n, has_load,
                                       1.0 / spec.simulation.control_rate_hz)]
    plant = (fv.physics, fv.rate_loops, fv.initial_state) if embedded_thread else None
    return prepare(f"of {spec.name}", warmers, plant_beside=plant)


def fly(spec: MissionSpec, fv: FlyViews, options: FlyOptions) -> FlyOutcome:
    """Fly the mission; never raises for a link or vehicle problem (see the exit code)."""
    out = options.out_dir
    out.mkdir(parents=True, exist_ok=True)
    prepared = prepare_fly_kernels(spec, fv, embedded_thread=options.connect is None
                                   and options.mission_path is None)
    wall = WallClock()
    w0 = wall.now()
    write_mission(spec, out / "mission.yaml")
    viewers = open_views(spec, view=options.view, mcap=options.mcap, run_name=out.name,
                         tlog=out / "flight.tlog")
    events = EventLog(out / "events.jsonl", viewers)
    recorder = Recorder(spec.n, out / "timeseries.csv", viewers)
    embedded = options.connect is None
    lockstep = embedded and not options.realtime
    rate = spec.simulation.control_rate_hz
    rig = _fault_rig(options, embedded, lockstep)
    if rig is not None and lockstep:
        from .fly_faults import FaultedLockstepPacer

        pacer: Any = FaultedLockstepPacer(1.0 / rate, rig, wall=wall)
    else:
        pacer = LockstepPacer(1.0 / rate, wall=wall) if lockstep else WallPacer(rate)
    if embedded:
        urls, tracker = embedded_urls(spec, options.ports)
        urls = rig.urls(urls, options.ports) if rig is not None else urls
        sysids = [spec.bridge.sysid_start + i for i in range(spec.n)]
    else:
        urls, tracker, sysids = list(options.connect), options.tracker, options.sysids
    cfg = link_config(spec, fv, urls, tracker, out / "flight.tlog", sysids, lockstep)
    link = GroundLink(cfg, clock=pacer.clock, wall=wall)
    plan = make_plan(spec, fv, **options.plan_overrides)
    monitor = FlyMonitor(FlyMonitorSettings(
        telemetry_timeout_s=spec.monitor.telemetry_timeout_s,
        heartbeat_timeout_s=cfg.heartbeat_timeout_s,
        gap_s=3.0 / rate,
        min_tension_n=spec.safety.min_tension_n,
        cable_lengths=(tuple(v.cable_length for v in spec.vehicles)
                       if spec.load is not None else None)), events)
    runner = FlightRunner(link, pacer, plan, fv.trajectory, cycle_factory(fv, recorder), monitor,
                          events, progress=options.progress, on_cycle=options.on_cycle)
    bridge = None
    try:
        try:
            link.open()
            if rig is not None and not lockstep:
                rig.start_wall(wall)
            if embedded:
                bridge = _start_bridge(spec, fv, options, lockstep, rig)
                runner.bridge = bridge  # for per-cycle hooks (fault injection in tests)
                events.emit(0.0, "bridge", mode="lockstep" if lockstep else "realtime",
                            process=options.mission_path is not None,
                            endpoints=bridge.describe())
        except (LinkError, OSError) as exc:
            runner.finish(ExitCode.LINK, f"link: {exc}")
            result = runner.result
        else:
            with CtrlC(on_press=lambda: setattr(runner, "operator_abort", True)):
                result = runner.run()
    finally:
        link.close()
        if bridge is not None:
            try:
                bridge.stop()
            except RuntimeError as exc:
                events.emit(runner.now(), "bridge_error", error=str(exc))
        if rig is not None:
            rig.close()
        recorder.close()
    wall_s = wall.now() - w0
    metrics = compute_metrics(recorder, controller=spec.controller.kind, mission=spec.name,
                              sim_seconds=result.tau, wall_seconds=wall_s)
    metrics.update(completed=result.completed, abort_reason=result.abort_reason,
                   setpoints_sent=result.setpoints_sent, telemetry_gaps=result.telemetry_gaps,
                   exit_code=result.exit_code, phase=result.phase.value,
                   takeoff_s=result.takeoff_s, kernels_compiled=prepared.functions,
                   kernels_prepare_s=round(prepared.wall_s, 3),
                   pacing={"cycles": pacer.stats.cycles, "late": pacer.stats.late,
                           "stalls": pacer.stats.stalls, "partial": pacer.stats.partial})
    controller = None if runner.fly_cycle is None else runner.fly_cycle.controller
    if getattr(controller, "plan", None) is not None:
        metrics.update(pickup_metrics(controller.plan, recorder, controller.phase_log))
    if rig is not None:
        metrics["link_faults"] = rig.counters()
        events.emit(runner.now(), "link_faults", **metrics["link_faults"])
    write_metrics(out / "metrics.json", metrics)
    events.close()
    viewers.close()
    if options.plots and recorder.rows:
        from gcs.view.snapshot import write_scene_snapshot

        from .plots import write_plots

        write_plots(recorder, out, f"{spec.name} ({spec.controller.kind}, fly)")
        write_scene_snapshot(spec, recorder.header, recorder.array(), out,
                             f"{spec.name} ({spec.controller.kind}, fly)")
    return FlyOutcome(result, metrics, events, recorder, out, bridge, runner)


__all__ = ["FlyOptions", "FlyOutcome", "Phase", "fly", "make_plan"]
