"""One run of a sweep, in the process that executes it (a Dask worker, or this one).

The only module of ``gcs.sweep`` that imports the ground station's assembly code
(``gcs.app``): the one place that follows the assembly.

A run never raises: it returns a row (``run_row``) with its parameters, every
``metrics.json`` key (nested ones flattened with dots, ``link_faults.sent``), and
``status``: ``ok`` (completed and the sweep's success criteria met), ``missed``
(completed, criteria not met), ``aborted`` (a monitor stopped it), ``infeasible``
(refused by the preflight, as ``cooplift sim`` refuses it), ``invalid`` (the drawn
values do not fit the mission schema or its views), ``error`` (it raised); ``error``
holds the reason.
"""

from __future__ import annotations

import json
import os
import socket
import tempfile
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from gcs.mission import MissionError, MissionSpec
from gcs.mission.preflight import PreflightReport, preflight

from .sampling import apply_overrides
from .schema import SuccessSpec

STATUSES = ("ok", "missed", "aborted", "infeasible", "invalid", "error")
# Sections the preflight does not read (gcs/mission/preflight.py: the reference, the
# schedule, masses, cables, thrust and safety limits, duration, control rate, gravity):
# runs differing only in these share one preflight report per process.
_NOT_PREFLIGHT = ("name", "description", "initial", "controller", "connections", "end",
                  "monitor", "abort", "bridge", "faults")
_NOT_PREFLIGHT_SIM = ("seed", "wind_velocity", "physics_rate_hz")
FLY_PORT_TRIES = 3
WORKER = f"{socket.gethostname()}:{os.getpid()}"  # the process that ran a row


def _preflight_key(spec: MissionSpec) -> str:
    data = spec.model_dump(mode="json", exclude=set(_NOT_PREFLIGHT))
    for key in _NOT_PREFLIGHT_SIM:
        data["simulation"].pop(key, None)
    return json.dumps(data, sort_keys=True)


_PREFLIGHTS: dict[str, PreflightReport] = {}
_PREFLIGHTS_MAX = 256


def cached_preflight(spec: MissionSpec) -> PreflightReport:
    """``preflight(spec)``, memoised per process on the sections it reads (it costs 0.2 s
    for the 30 s paper circle, a third of the run)."""
    key = _preflight_key(spec)
    report = _PREFLIGHTS.get(key)
    if report is None:
        if len(_PREFLIGHTS) >= _PREFLIGHTS_MAX:
            _PREFLIGHTS.clear()
        report = _PREFLIGHTS[key] = preflight(spec)
    return report


def flatten(metrics: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested metrics as dotted columns; lists become JSON text (one column each)."""
    out: dict[str, Any] = {}
    for key, value in metrics.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, f"{name}."))
        elif isinstance(value, list | tuple):
            out[name] = json.dumps(value)
        else:
            out[name] = value
    return out


def judge(metrics: dict[str, Any], completed: bool, success: SuccessSpec) -> tuple[str, str]:
    """Status and reason of a run that ran to its end or to an abort."""
    if not completed:
        return "aborted", str(metrics.get("abort_reason") or "aborted")
    final = metrics.get("final_load_error_m")
    limit = success.max_final_load_error_m
    if limit is not None and (final is None or not final <= limit):
        return "missed", f"final load error {final} m above {limit:g} m"
    if success.require_convergence and metrics.get("convergence_time_s") is None:
        return "missed", "never converged"
    return "ok", ""


def _simulate(spec: MissionSpec) -> tuple[dict[str, Any], bool]:
    from gcs.app.simulate import build_sim_views, simulate

    outcome = simulate(spec, build_sim_views(spec), None, plots=False)
    return outcome.metrics, outcome.result.completed


def _fly(spec: MissionSpec) -> tuple[dict[str, Any], bool]:
    """``cooplift fly`` in lockstep over the embedded bridge (a thread), its link faults
    from the mission's ``faults`` section, on free loopback ports, files in a temporary
    folder (removed)."""
    from gcs.app import sim_views
    from gcs.app.fly import FlyOptions, fly
    from gcs.app.fly_setup import Ports, fly_views
    from gcs.exit_codes import ExitCode
    from gcs.link.connection import free_udp_port_bases

    fv = fly_views(spec)
    if fv.feasibility_problem is not None:
        raise _InfeasibleError(fv.feasibility_problem)
    faults = sim_views.link_faults(spec)
    metrics: dict[str, Any] = {}
    for _ in range(FLY_PORT_TRIES):  # another process may take a probed port first
        (base,) = free_udp_port_bases(1, span=2 * spec.n + 1)
        ports = Ports(vehicle_base=base, gcs_base=base + spec.n, mocap=base + 2 * spec.n)
        with tempfile.TemporaryDirectory(prefix="cooplift-sweep-") as out:
            outcome = fly(spec, fv, FlyOptions(out_dir=Path(out), ports=ports, plots=False,
                                               link_faults=faults))
        metrics = outcome.metrics
        if outcome.result.exit_code != ExitCode.LINK:
            break
    return metrics, bool(metrics.get("completed"))


class _InfeasibleError(Exception):
    pass


RUNNERS: dict[str, Callable[[MissionSpec], tuple[dict[str, Any], bool]]] = {
    "sim": _simulate, "fly": _fly}


def run_row(base_data: dict[str, Any], run_id: int, params: dict[str, Any], mode: str,
            success: SuccessSpec) -> dict[str, Any]:
    """Run one sweep point and return its row (never raises; see the module doc)."""
    start = time.perf_counter()
    row: dict[str, Any] = {"run_id": run_id, **params}
    metrics: dict[str, Any] = {}
    try:
        spec = apply_overrides(base_data, params, f"run {run_id}")
        report = cached_preflight(spec)
        if not report.feasible:
            raise _InfeasibleError(report.first_violation)
        metrics, completed = RUNNERS[mode](spec)
        status, error = judge(metrics, completed, success)
    except _InfeasibleError as exc:
        status, error = "infeasible", str(exc)
    except (MissionError, ValueError) as exc:
        status, error = "invalid", " ".join(str(exc).split())
    except Exception as exc:  # noqa: BLE001 - a run that raises is a row, never a dead sweep
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" at {Path(tb[-1].filename).name}:{tb[-1].lineno}" if tb else ""
        status, error = "error", f"{type(exc).__name__}: {' '.join(str(exc).split())}{where}"
    row.update(flatten(metrics))
    row.update(status=status, success=status == "ok", error=error,
               run_wall_s=time.perf_counter() - start, worker=WORKER)
    return row


def warm_kernels(base_data: dict[str, Any], mode: str) -> float:
    """Compile (first time) or load every kernel a run of this mission uses, once per
    process: a 0.2 s run of the base mission, no files; and the base mission's preflight
    into the memo (runs that share it then never pay it). Returns the seconds it took."""
    start = time.perf_counter()
    try:
        _simulate(apply_overrides(base_data, {"duration_s": 0.2}, "warm-up"))
        cached_preflight(apply_overrides(base_data, {}, "warm-up"))
    except Exception:  # noqa: BLE001 - warming is best effort; the runs report their errors
        pass
    return time.perf_counter() - start


def kernel_cache_is_cold() -> bool:
    """Whether Numba's on-disk cache has no plant kernel yet (a fresh clone)."""
    from gcs.app.kernels import plant_cache_is_cold

    return plant_cache_is_cold()
