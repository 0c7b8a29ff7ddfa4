"""``cooplift sweep SWEEP.yaml [--workers N] [--scheduler URL] [--out DIR] [--resume]``.

Exit codes: 0 every run succeeded (or at least ``--min-success`` of them); 1 some
runs did not succeed, or the sweep was interrupted (the rows done are kept:
``--resume``); 2 invalid sweep file, mission or arguments; 3 no Dask cluster (the
scheduler cannot be reached, or has no workers). Every result file is written in
cases 0 and 1.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gcs.app.fly_cli import fail as _fail
from gcs.app.fly_cli import parsed_arg
from gcs.app.fly_cli import seconds_arg as _seconds
from gcs.exit_codes import ExitCode

if TYPE_CHECKING:  # the rest is imported when the command runs: `cooplift` starts fast
    from .sampling import Sweep


def _count(text: str) -> int:
    return parsed_arg(text, int, "a whole number in 0..4096", lambda v: 0 <= v <= 4096)


def _positive(text: str) -> int:
    return parsed_arg(text, int, "a whole number in 1..4096", lambda v: 1 <= v <= 4096)


def _rate(text: str) -> float:
    return parsed_arg(text, float, "a fraction in [0, 1]", lambda v: 0.0 <= v <= 1.0)


def _scheduler(text: str) -> str:
    if "://" not in text:
        raise argparse.ArgumentTypeError(f"expected a scheduler address such as "
                                         f"tcp://host:8786, got {text!r}")
    return text


def configure_sweep(p: argparse.ArgumentParser) -> None:
    """The ``sweep`` subcommand's arguments."""
    p.add_argument("sweep", type=Path, help="sweep file (YAML, docs/sweeps.md)")
    p.add_argument("--workers", type=_count, metavar="N",
                   help="worker processes of the embedded Dask cluster (default: one per "
                        "core; 0: the runs one by one in this process, without Dask)")
    p.add_argument("--scheduler", type=_scheduler, metavar="URL",
                   help="submit to a running Dask cluster (tcp://host:8786) instead")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="results folder (default runs/sweeps/<sweep name>)")
    p.add_argument("--connect-timeout", type=_seconds, default=20.0, metavar="S",
                   help="how long to try reaching --scheduler (default 20)")
    p.add_argument("--resume", action="store_true",
                   help="continue the sweep in DIR: skip the runs already there")
    p.add_argument("--samples", type=_positive, metavar="N",
                   help="override the sweep's samples (draws per grid point)")
    p.add_argument("--min-success", type=_rate, default=1.0, metavar="RATE",
                   help="exit 0 when at least this fraction of the runs succeeded (default 1)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")


def _load(args: argparse.Namespace) -> Sweep:
    from .sampling import Sweep, load_sweep, plan_runs

    sweep = load_sweep(args.sweep)
    if args.samples is not None and args.samples != sweep.spec.samples:
        spec = sweep.spec.model_copy(update={"samples": args.samples})
        sweep = Sweep(sweep.path, spec, sweep.mission_path, sweep.base, sweep.base_data,
                      plan_runs(spec))
    return sweep


def finish(sweep: Sweep, rows: list[dict[str, Any]], out: Path, plots: bool,
           extra: dict[str, Any]) -> dict[str, Any]:
    """Tables, summary and plots of the rows."""
    from .results import summarize, write_tables

    write_tables(rows, sweep.keys, out)
    summary = summarize(sweep, rows, out, extra)
    if plots:
        from .plots import write_plots

        try:
            write_plots(rows, sweep.spec.plot_axes(), out, sweep.spec.name)
        except (ValueError, OSError) as exc:  # the rows and summary are written already
            _fail(f"{out}: plots not written: {exc}", ExitCode.FAILED)
    return summary


def run_sweep(args: argparse.Namespace) -> int:
    """Run ``cooplift sweep``; returns the exit code (see the module doc)."""
    from .engine import EngineError, EngineOptions, execute, progress_wanted
    from .results import ResultsDir, ResultsError, pending
    from .schema import SweepError

    try:
        sweep = _load(args)
    except SweepError as exc:
        return _fail(exc, ExitCode.INVALID)
    if args.scheduler is not None and args.workers is not None:
        return _fail("--workers: not with --scheduler (the cluster has its own workers)",
                     ExitCode.INVALID)
    out = args.out if args.out is not None else Path("runs") / "sweeps" / sweep.spec.name
    results = ResultsDir(out, sweep)
    try:
        done = results.open(args.resume)
    except ResultsError as exc:
        return _fail(exc, ExitCode.INVALID)
    todo = pending(sweep.runs, done)
    rows = list(done.values())

    def on_row(row: dict[str, Any]) -> None:
        rows.append(results.append(row))

    options = EngineOptions(workers=args.workers, scheduler=args.scheduler,
                            progress=progress_wanted(args.quiet),
                            connect_timeout_s=args.connect_timeout)
    start = time.perf_counter()
    interrupted = False
    workers = None
    try:
        workers = execute(sweep, todo, on_row, options)
    except EngineError as exc:
        return _fail(exc, ExitCode.LINK)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        results.close()
    wall = time.perf_counter() - start
    summary = finish(sweep, rows, out, not args.no_plots,
                     {"wall_seconds": round(wall, 3), "runs_this_time": len(rows) - len(done),
                      "resumed": len(done), "workers": workers, "interrupted": interrupted,
                      "scheduler": args.scheduler})
    if not args.quiet:
        rate = summary["success_rate"]
        print(f"{sweep.spec.name}: {len(rows)}/{len(sweep.runs)} runs "
              f"({len(rows) - len(done)} now, {len(done)} resumed) in {wall:.1f} s; "
              f"{summary['succeeded']} succeeded ({0.0 if rate is None else rate:.1%}); "
              f"results in {out}")
    if interrupted:
        return _fail(f"interrupted after {len(rows)} of {len(sweep.runs)} runs "
                     f"(--resume continues)", ExitCode.FAILED)
    rate = summary["success_rate"] or 0.0
    if rate < args.min_success:
        failed = len(rows) - summary["succeeded"]
        return _fail(f"{args.sweep}: {failed} of {len(rows)} runs did not succeed "
                     f"(worst: {out / 'summary.json'})", ExitCode.FAILED)
    return ExitCode.OK
