"""``cooplift sim`` end to end: views -> plant + cycle -> closed loop -> outputs.

Writes ``timeseries.csv`` (flushed row by row), ``metrics.json`` and the plots
into the output directory. The views are built by the command line.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gcs.clock import Clock, WallClock
from gcs.flatness import FlatModel
from gcs.link.thrust_model import ThrustModel
from gcs.mission import views as mission_views
from gcs.mission import write_mission
from gcs.mission.preflight import flat_model
from gcs.runner.cycle import ControlCycle
from gcs.runner.latency import LatencyCompensator, ResponseModel
from gcs.runner.metrics import compute_metrics, pickup_metrics, write_metrics
from gcs.runner.monitor import SafetyLimits, SafetyMonitor
from gcs.runner.recorder import Recorder
from gcs.trajectory import Trajectory
from sim_bridge.autopilot.rate_loop import RateLoopParams
from sim_bridge.physics import FreeState, PhysicsParams, SystemState
from sim_bridge.plant import Plant

from . import sim_views
from . import views as run_views
from .kernels import prepare, warm_controller
from .sim import LoopSettings, SimResult, run_closed_loop

IDEAL_THRUST_KIND = "cooperative-ideal-thrust"
# Runs shorter than this (wall time) get no progress bar.
PROGRESS_AFTER_S = 1.0
PROGRESS_STEP_S = 0.25  # simulated seconds between progress updates


@dataclass(frozen=True)
class SimViews:
    """Both views of one mission: the simulator's and the controller's."""

    physics: PhysicsParams
    rate_loops: Sequence[RateLoopParams]
    initial_state: SystemState | FreeState
    controller: Any  # gcs.control controller: compute(ControllerState) -> ControlOutput
    trajectory: Trajectory
    thrust_models: Sequence[ThrustModel]
    limits: SafetyLimits | None
    response: ResponseModel | None = None  # latency compensation (None: off)
    flat_model: FlatModel | None = None  # the vehicles' nominal references (None: no load)


@dataclass(frozen=True)
class SimOutcome:
    result: SimResult
    metrics: dict[str, Any]
    recorder: Recorder
    out_dir: Path | None


def build_sim_views(spec: Any) -> SimViews:
    """Both views of a mission for an in-process run: the simulator's (physics, rate loops,
    initial state) and the controller's (controller, trajectory, thrust models, limits).
    ValueError (one line) for a mission only ``fly`` can run."""
    if spec.controller.setpoint_mode == "attitude":
        raise ValueError("controller.setpoint_mode: 'attitude' is closed by PX4's attitude "
                         "controller on board: cooplift fly (the in-process plant takes body "
                         "rates)")
    physics = sim_views.physics_params(spec)
    trajectory = mission_views.flown_reference(spec)
    ground = spec.ground_to_ground is not None
    return SimViews(
        physics=physics,
        rate_loops=sim_views.rate_loop_params(spec),
        initial_state=sim_views.initial_state(spec, physics),
        controller=mission_views.mission_controller(spec, mission_views.controller_config(spec),
                                                    trajectory),
        trajectory=trajectory,
        thrust_models=run_views.thrust_models(spec),
        limits=run_views.safety_limits(spec),
        response=run_views.response_model(spec),
        # ground to ground: each vehicle's logged reference is the controller's own
        flat_model=None if spec.load is None or ground else flat_model(spec, believed=True),
    )


def _progress_bar(duration_s: float, clock: Clock) -> tuple[Callable[[float], None],
                                                             Callable[[], None]]:
    """A rich progress bar that appears only once the run has taken a second."""
    import sys

    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    start = clock.now()
    state: dict[str, Any] = {"bar": None, "task": None}
    if not sys.stderr.isatty():
        return (lambda _t: None), (lambda: None)

    state["shown"] = -1.0

    def update(t: float) -> None:
        if t - state["shown"] < PROGRESS_STEP_S:
            return  # rich redraws are costly next to a 0.5 ms control cycle
        state["shown"] = t
        if state["bar"] is None:
            if clock.now() - start < PROGRESS_AFTER_S:
                return
            bar = Progress(TextColumn("sim"), BarColumn(), TextColumn("{task.completed:.1f} s"),
                           TimeRemainingColumn(), transient=True)
            bar.start()
            state["bar"], state["task"] = bar, bar.add_task("sim", total=duration_s)
        state["bar"].update(state["task"], completed=t)

    def close() -> None:
        if state["bar"] is not None:
            state["bar"].stop()

    return update, close


def prepare_sim_kernels(spec: Any, views: SimViews) -> Any:
    """Compile or load the run's kernels on throw-away copies of its controller and plant
    (``gcs.app.kernels``), so that none compiles inside the timed loop."""
    has_load = spec.load is not None
    nominal = views.flat_model if views.flat_model is not None or not has_load else \
        flat_model(spec, believed=True)  # ground to ground: the nominal states to warm on

    def make_cycle() -> ControlCycle:
        comp = LatencyCompensator(views.response) if views.response is not None else None
        return ControlCycle(copy.deepcopy(views.controller), views.trajectory,
                            views.thrust_models, None, None, comp, views.flat_model)

    return prepare(f"of {spec.name}", [
        lambda: warm_controller(make_cycle, views.trajectory, nominal, spec.n, has_load,
                                1.0 / spec.simulation.control_rate_hz)],
        plant_beside=(views.physics, tuple(views.rate_loops), views.initial_state,
                      spec.controller.kind == IDEAL_THRUST_KIND))


def simulate(spec: Any, views: SimViews, out_dir: Path | None, *, plots: bool = True,
             show_progress: bool = False, clock: Clock | None = None,
             viewers: Any = None) -> SimOutcome:
    """Run the mission's closed loop; ``spec`` is the validated ``MissionSpec``.
    ``viewers``: a ``gcs.view.views.RunViews`` shown every cycle (closed here)."""
    clock = clock or WallClock()
    kind = spec.controller.kind
    prepared = prepare_sim_kernels(spec, views)
    plant = Plant(views.physics, list(views.rate_loops), views.initial_state)
    csv_path = out_dir / "timeseries.csv" if out_dir is not None else None
    recorder = Recorder(plant.n, csv_path, viewers)
    if out_dir is not None:
        write_mission(spec, out_dir / "mission.yaml")
    plan = getattr(views.controller, "plan", None)
    monitor = (SafetyMonitor(views.limits, None if plan is None else plan.slack_expected)
               if views.limits is not None else None)
    compensator = LatencyCompensator(views.response) if views.response is not None else None
    cycle = ControlCycle(views.controller, views.trajectory, views.thrust_models, recorder,
                         monitor, compensator, views.flat_model)
    duration_s = spec.duration_s if plan is None else plan.duration
    settings = LoopSettings(duration_s=duration_s,
                            control_rate_hz=spec.simulation.control_rate_hz,
                            ideal_thrust=kind == IDEAL_THRUST_KIND)
    update, close = (_progress_bar(duration_s, clock) if show_progress
                     else ((lambda _t: None), (lambda: None)))
    try:
        result = run_closed_loop(plant, cycle, settings, clock, progress=update)
    finally:
        close()
        recorder.close()
        if viewers is not None:
            viewers.close()
    metrics = compute_metrics(recorder, controller=kind, mission=spec.name,
                              sim_seconds=result.sim_seconds, wall_seconds=result.wall_seconds)
    metrics["kernels_compiled"] = prepared.functions
    metrics["kernels_prepare_s"] = round(prepared.wall_s, 3)
    metrics["completed"] = result.completed
    metrics["abort_reason"] = result.abort_reason
    if plan is not None:
        metrics.update(pickup_metrics(plan, recorder, views.controller.phase_log))
    if out_dir is not None:
        write_metrics(out_dir / "metrics.json", metrics)
        if plots:
            from gcs.view.snapshot import write_scene_snapshot

            from .plots import write_plots

            write_plots(recorder, out_dir, f"{spec.name} ({kind})")
            write_scene_snapshot(spec, recorder.header, recorder.array(), out_dir,
                                 f"{spec.name} ({kind})")
    return SimOutcome(result=result, metrics=metrics, recorder=recorder, out_dir=out_dir)
