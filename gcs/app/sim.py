"""The in-process closed loop of ``cooplift sim``: the control cycle on the plant.

The controller runs every ``control_period`` (held command), the plant (physics
plus the emulated PX4 rate loops) at its own step; the only transport is a
function call. Everything the cycle does is ``gcs.runner.cycle`` (shared with
``fly``); this file only gathers measurements from the plant and applies setpoints.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from gcs.clock import Clock
from gcs.control.output import fast_frozen
from gcs.link.snapshot import Measurements
from gcs.runner.cycle import ControlCycle, Setpoints
from gcs.runner.interrupts import CtrlC
from sim_bridge.physics import NonFiniteStateError


@dataclass(frozen=True)
class LoopSettings:
    """duration_s: s of simulated time. control_rate_hz: controller rate.
    ideal_thrust: apply thrust vectors directly (the paper's Fig. 3) instead of
    body rates + normalized thrust through the rate loop."""

    duration_s: float
    control_rate_hz: float
    ideal_thrust: bool = False


@dataclass(frozen=True)
class SimResult:
    completed: bool
    abort_reason: str | None
    sim_seconds: float
    wall_seconds: float
    cycles: int


_NO_AGES: Mapping[str, float] = MappingProxyType({})  # the plant has no link


def measure(plant: object) -> Measurements:
    """The plant's true state as the Measurements (perfect sensing in ``sim``)."""
    x_quads, v_quads, quat, omega, x_l, v_l = plant.snapshot()  # one compiled copy
    return fast_frozen(Measurements, t=plant.time, x_Q=x_quads, v_Q=v_quads, quat=quat,
                       omega=omega, x_l=x_l, v_l=v_l,
                       tensions=plant.tensions if plant.physics.has_load else None,
                       ages=_NO_AGES, stale=(), timing=None)


def apply(plant: object, sp: Setpoints, ideal_thrust: bool) -> None:
    if ideal_thrust:
        for i in range(plant.n):
            # the force on quad i is minus the commanded T_Qi r_Qi
            plant.set_thrust_vector(i, -sp.thrust_vectors[i])
    else:
        plant.set_rate_setpoints(sp.body_rates, sp.thrust_normalized)


def _one_cycle(plant: object, cycle: ControlCycle, ideal_thrust: bool, steps: int) -> str | None:
    """Measure, control, apply, advance; the abort reason or None."""
    try:
        result = cycle.step(measure(plant))
    except ValueError as exc:  # e.g. the reference left the flat map's domain
        return f"controller: {' '.join(str(exc).split())}"
    if result.abort is not None:
        return result.abort
    apply(plant, result.setpoints, ideal_thrust)
    try:
        plant.advance(steps)
    except NonFiniteStateError as exc:
        return f"simulation diverged: {exc}"
    return None


def run_closed_loop(plant: object, cycle: ControlCycle, settings: LoopSettings, clock: Clock,
                    progress: Callable[[float], None] | None = None) -> SimResult:
    """Run until ``duration_s`` or an abort (a broken limit, a slack cable, divergence, Ctrl-C)."""
    dt = plant.physics.dt
    steps = int(round(1.0 / (settings.control_rate_hz * dt)))
    if steps < 1 or abs(steps * dt * settings.control_rate_hz - 1.0) > 1e-9:
        raise ValueError("control_rate_hz: the physics step must divide the control period")
    n_cycles = int(round(settings.duration_s * settings.control_rate_hz))
    start = clock.now()
    abort: str | None = None
    done = 0
    with CtrlC() as ctrl_c:
        try:
            for _ in range(n_cycles):
                if ctrl_c.pressed:
                    raise KeyboardInterrupt
                abort = _one_cycle(plant, cycle, settings.ideal_thrust, steps)
                if abort is not None:
                    break
                done += 1
                if progress is not None:
                    progress(plant.time)
        except KeyboardInterrupt:  # keep what ran: the caller writes metrics and exits 1
            abort = f"interrupted at t = {plant.time:.2f} s"
    return SimResult(completed=abort is None, abort_reason=abort, sim_seconds=plant.time,
                     wall_seconds=clock.now() - start, cycles=done)
