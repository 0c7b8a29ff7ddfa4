"""Executing a sweep's runs on Dask (``dask`` + ``distributed``), or serially here.

- Default: an embedded ``distributed.LocalCluster``, one single-threaded worker
  process per core (the runs are compiled Numba loops holding the interpreter lock:
  processes, not threads), on loopback, without a dashboard.
- ``scheduler="tcp://host:8786"``: the same tasks submitted to a running cluster
  (``dask scheduler`` + ``dask worker``, each worker with cooplift installed).
- ``workers=0``: the runs one after the other in this process, without Dask (the
  reference the tests hold the cluster to; also for a debugger).

Each worker compiles or loads the kernels once, before its first run: a worker
plugin (``WarmKernels``) runs a 0.2 s simulation of the base mission when it is
registered and on every worker that joins later. Numba's on-disk cache lives beside
the package's sources, so the worker processes of one machine share it: on a cold
cache the embedded cluster's kernels are compiled once, in this process, before the
workers start, and they only load them.

Every task returns a row and never raises (``run_one.run_row``); a task that Dask
itself loses (a worker that died mid-run, three times) becomes an ``error`` row too.
"""

from __future__ import annotations

import asyncio
import hashlib
import logging
import os
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from distributed import WorkerPlugin

from .run_one import run_row, warm_kernels
from .sampling import Run, Sweep

Row = dict[str, Any]
INTERRUPTED = "interrupted"  # the abort reason of a run stopped by Ctrl-C


class EngineError(RuntimeError):
    """The engine could not start (no cluster at the address, workers not starting)."""


@dataclass(frozen=True)
class EngineOptions:
    """workers: processes of the embedded cluster (None: one per core; 0: serial, no
    Dask). scheduler: a running cluster's address (then ``workers`` is ignored).
    progress: show a progress bar (the caller decides: a TTY and not --quiet)."""

    workers: int | None = None
    scheduler: str | None = None
    progress: bool = False
    connect_timeout_s: float = 20.0


class WarmKernels(WorkerPlugin):
    """Dask worker plugin: the sweep's kernels compiled or loaded once per worker."""

    def __init__(self, base_data: dict[str, Any], mode: str) -> None:
        self.base_data = base_data
        self.mode = mode
        self.name = "cooplift-warm-" + _digest(repr(sorted(base_data.items())) + mode)

    async def setup(self, worker: Any) -> None:
        # off the worker's event loop: a cold compile takes tens of seconds
        seconds = await asyncio.get_running_loop().run_in_executor(
            None, warm_kernels, self.base_data, self.mode)
        logging.getLogger("distributed.worker").info("cooplift kernels ready in %.1f s",
                                                    seconds)


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def error_row(run: Run, reason: str) -> Row:
    """The row of a run whose task was lost by the engine itself."""
    return {"run_id": run.run_id, **run.params, "status": "error", "success": False,
            "error": " ".join(reason.split())}


def run_serial(sweep: Sweep, runs: Iterable[Run], on_row: Callable[[Row], None]) -> None:
    """The runs one after the other in this process (no Dask)."""
    spec = sweep.spec
    warm_kernels(sweep.base_data, spec.mode)
    for run in runs:
        row = run_row(sweep.base_data, run.run_id, run.params, spec.mode, spec.success)
        # Here, in the main thread, the run's loop takes the first Ctrl-C and stops with
        # this reason (gcs/runner/sim.py): the sweep stops, that run is not a result.
        if str(row.get("abort_reason") or "").startswith(INTERRUPTED):
            raise KeyboardInterrupt
        on_row(row)


# The embedded cluster's Dask settings: its event loops' blocked-loop tick (20 ms by
# default), the system monitor (500 ms) and the workers' statistical profiler (a
# stack sample of the running task every 10 ms) cost 6.6 % of a core in this process
# alone with 2 idle workers, on a machine whose cores are all running tasks; with
# these, 2 %. A cluster given by --scheduler keeps its own settings.
LOCAL_CLUSTER_CONFIG = {
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.profile.enabled": False,
}


def _local_cluster(workers: int) -> Any:
    import dask
    from distributed import LocalCluster

    with dask.config.set(LOCAL_CLUSTER_CONFIG):  # the nannies pass it to their workers
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            host="127.0.0.1", dashboard_address=None,
                            silence_logs=logging.ERROR)


def _warm_here_if_cold(sweep: Sweep) -> None:
    """On a cold Numba cache compile in this process, once, before the workers start."""
    from .run_one import kernel_cache_is_cold

    if kernel_cache_is_cold():
        warm_kernels(sweep.base_data, sweep.spec.mode)


def run_dask(sweep: Sweep, runs: list[Run], on_row: Callable[[Row], None],
             options: EngineOptions) -> int:
    """Submit the runs as Dask tasks and hand each row to ``on_row`` as it arrives.
    Returns the number of workers used. ``EngineError`` when no cluster can be had."""
    from distributed import Client, as_completed

    cluster = None
    try:
        if options.scheduler is not None:
            client = Client(options.scheduler, timeout=options.connect_timeout_s)
        else:
            _warm_here_if_cold(sweep)
            cluster = _local_cluster(options.workers or os.cpu_count() or 1)
            client = Client(cluster)
    except (OSError, TimeoutError) as exc:
        if cluster is not None:
            cluster.close()
        where = options.scheduler or "the embedded cluster"
        raise EngineError(f"{where}: cannot reach the Dask scheduler: {exc}") from None
    try:
        spec = sweep.spec
        client.register_plugin(WarmKernels(sweep.base_data, spec.mode))
        workers = len(client.scheduler_info(n_workers=-1)["workers"])
        if workers == 0:
            raise EngineError(f"{options.scheduler}: the Dask cluster has no workers")
        # one object on every worker (a bare dict would be scattered key by key)
        [base] = client.scatter([sweep.base_data], broadcast=True)
        tag = _digest(str(sweep.path) + repr(spec.model_dump()))
        by_key: dict[str, Run] = {}
        futures = []
        for run in runs:
            fut = client.submit(run_row, base, run.run_id, run.params, spec.mode,
                                spec.success, key=f"cooplift-{spec.name}-{tag}-{run.run_id}",
                                pure=False)
            by_key[fut.key] = run
            futures.append(fut)
        for fut in as_completed(futures):
            run = by_key[fut.key]
            try:
                row = fut.result()
            except Exception as exc:  # noqa: BLE001 - a lost task is a row, not a dead sweep
                row = error_row(run, f"{type(exc).__name__}: {exc}")
            fut.release()
            on_row(row)
        return workers
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def execute(sweep: Sweep, runs: list[Run], on_row: Callable[[Row], None],
            options: EngineOptions) -> int:
    """Run ``runs`` with the engine ``options`` chose (see the module doc), with a
    progress bar when asked; returns the number of workers (0: serial)."""
    from .progress import SweepProgress

    if not runs:  # a resumed sweep with nothing left: no cluster to start
        return 0
    with SweepProgress(len(runs), enabled=options.progress) as bar:
        def handle(row: Row) -> None:
            on_row(row)
            bar.advance(row)

        if options.workers == 0 and options.scheduler is None:
            run_serial(sweep, runs, handle)
            return 0
        return run_dask(sweep, runs, handle, options)


def progress_wanted(quiet: bool) -> bool:
    return not quiet and sys.stderr.isatty()
