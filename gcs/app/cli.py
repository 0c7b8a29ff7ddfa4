"""The ``cooplift`` command line (also ``python -m gcs``).

The one place that reads a mission and builds both its views: the simulator's
(``PhysicsParams``, ``RateLoopParams``, initial ``SystemState``) and the
controller's (``ControllerConfig``, trajectory, thrust models, limits).

Subcommands are entries of ``COMMANDS``: a name, a help line, a function adding
its arguments and a function running it (``args -> exit code``). Later ones
(``bridge``, ``fly``, ``tui``) plug in there.
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

from gcs.app.fly_cli import configure_bridge, configure_fly, run_bridge, run_fly
from gcs.app.fly_cli import fail as _fail
from gcs.app.fly_cli import seconds_arg as _positive_float
from gcs.app.view_cli import (
    add_view_args,
    check_view_args,
    configure_export,
    open_run_views,
    run_export,
)
from gcs.exit_codes import HELP as EXIT_CODES_HELP
from gcs.exit_codes import ExitCode
from gcs.mission import CONTROLLER_KINDS, MissionError, MissionSpec, load_mission, with_overrides
from gcs.sweep.cli import configure_sweep, run_sweep

if TYPE_CHECKING:
    from gcs.mission.preflight import PreflightReport

_Built = TypeVar("_Built")




class OneLineParser(argparse.ArgumentParser):
    """argparse with its errors on one line (exit code 2, as argparse does)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(ExitCode.INVALID, f"{self.prog}: error: {' '.join(message.split())}\n")


@dataclass(frozen=True)
class Command:
    name: str
    help: str
    configure: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


def _load(args: argparse.Namespace) -> MissionSpec:
    spec = load_mission(args.mission)
    controller = getattr(args, "controller", None)
    duration = getattr(args, "duration", None)
    if controller is not None or duration is not None:
        spec = with_overrides(spec, controller=controller, duration_s=duration)
    return spec


def _load_feasible(
    args: argparse.Namespace, build: Callable[[MissionSpec], _Built],
) -> tuple[MissionSpec, PreflightReport, _Built] | int:
    """Load, preflight and ``build`` from the mission; an int is the exit code of a refusal
    (invalid mission: 2, infeasible: 1, its one line printed)."""
    from gcs.mission.preflight import preflight

    try:
        spec = _load(args)
        report = preflight(spec)
        built = build(spec)
    except MissionError as exc:
        return _fail(exc, ExitCode.INVALID)
    except ValueError as exc:  # a view refused a combination the schema let through
        return _fail(f"{args.mission}: {exc}", ExitCode.INVALID)
    if not report.feasible:
        return _fail(f"{args.mission}: infeasible: {report.first_violation}", ExitCode.FAILED)
    return spec, report, built


# --- check ---------------------------------------------------------------------------
def _configure_check(p: argparse.ArgumentParser) -> None:
    p.add_argument("mission", type=Path, help="mission file (YAML)")
    p.add_argument("--controller", choices=CONTROLLER_KINDS, help="override controller.kind")
    p.add_argument("--duration", type=_positive_float, metavar="S", help="override duration_s")


def _run_check(args: argparse.Namespace) -> int:
    loaded = _load_feasible(args, lambda spec: None)
    if isinstance(loaded, int):
        return loaded
    _, report, _ = loaded
    print(f"{args.mission}: feasible: {report.summary}")
    return ExitCode.OK


# --- sim -----------------------------------------------------------------------------
def _configure_sim(p: argparse.ArgumentParser) -> None:
    _configure_check(p)
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="output directory (default runs/<mission name>)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    add_view_args(p)


def _run_sim(args: argparse.Namespace) -> int:
    from gcs.app.simulate import build_sim_views, simulate

    bad_view = check_view_args(args)
    if bad_view is not None:
        return _fail(bad_view, ExitCode.INVALID)
    loaded = _load_feasible(args, build_sim_views)
    if isinstance(loaded, int):
        return loaded
    spec, _, sim_views = loaded
    out_dir = args.out if args.out is not None else Path("runs") / spec.name
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return _fail(f"{out_dir}: cannot create the output directory: "
                     f"{exc.strerror or exc}", ExitCode.INVALID)
    outcome = simulate(spec, sim_views, out_dir, plots=not args.no_plots,
                       show_progress=not args.quiet,
                       viewers=open_run_views(args, spec, out_dir))
    m = outcome.metrics
    if not args.quiet:
        conv = m["convergence_time_s"]
        print(f"{spec.name} ({m['controller']}): {m['sim_seconds']:.1f} s simulated in "
              f"{m['wall_seconds']:.2f} s; final load error {m['final_load_error_m']:.4f} m, "
              f"mean {m['mean_load_error_m']:.4f} m, converged "
              f"{'never' if conv is None else f'at {conv:.2f} s'}; results in {out_dir}")
    if not outcome.result.completed:
        return _fail(f"{args.mission}: aborted: {outcome.result.abort_reason}", ExitCode.FAILED)
    return ExitCode.OK


# --- tui -----------------------------------------------------------------------------
def _configure_tui(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="*", type=Path, metavar="PATH",
                   help="mission files or folders (default mission_configs/), or a run "
                        "directory to replay")
    p.add_argument("--connect", action="append", default=[], metavar="URL",
                   help="default connection string of a real vehicle (repeat per vehicle)")
    p.add_argument("--duration", type=_positive_float, metavar="S",
                   help="override every mission's duration_s")
    p.add_argument("--runs", type=Path, default=Path("runs"), metavar="DIR",
                   help="where runs are written and looked for (default runs/)")
    p.add_argument("--no-plots", action="store_true", help="runs skip the PNG plots")
    p.add_argument("--realtime", action="store_true",
                   help="fly the embedded bridge in real time instead of lockstep")


def _run_tui(args: argparse.Namespace) -> int:
    from gcs.tui import run_tui, settings_from

    return run_tui(settings_from(args.paths, runs_dir=args.runs, duration_s=args.duration,
                                 connect=tuple(args.connect), plots=not args.no_plots,
                                 fly_args=("--realtime",) if args.realtime else ()))


COMMANDS: list[Command] = [
    Command("check", "preflight feasibility of a mission from flatness", _configure_check,
            _run_check),
    Command("sim", "simulate a mission in-process (controller + emulated PX4 + physics)",
            _configure_sim, _run_sim),
    Command("tui", "terminal mission launcher: missions, preflight, live flight, replay",
            _configure_tui, _run_tui),
    Command("fly", "fly a mission over MAVLink (embedded bridge in lockstep, or --connect)",
            configure_fly, run_fly),
    Command("bridge", "the mission's simulator and emulated PX4 autopilots on UDP",
            configure_bridge, run_bridge),
    Command("sweep", "Monte Carlo and parameter sweeps of a mission on Dask",
            configure_sweep, run_sweep),
    Command("export", "a finished run as MCAP (Foxglove) or a Rerun recording",
            configure_export, run_export),
]


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="cooplift", description="Cooperative slung-load transport "
                           "with several PX4 quadrotors: check, simulate and fly missions.",
                           epilog=EXIT_CODES_HELP,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True
    for cmd in COMMANDS:
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help, epilog=EXIT_CODES_HELP,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        cmd.configure(p)
        p.set_defaults(_run=cmd.run)
    return parser


def restore_ctrl_c() -> None:
    """Ctrl-C (SIGINT) is how every command is stopped or aborted (docs, the TUI). A
    process started in the background by a non-interactive shell (``cmd &`` in a
    script, ``nohup``) inherits SIGINT ignored, and Python then installs no handler:
    such a ``cooplift fly`` could not be aborted by SIGINT at all. Restore it."""
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``cooplift``; returns the exit code."""
    restore_ctrl_c()
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a bad flag (2)
        return int(exc.code or 0)
    from gcs.app.kernels import announcing

    try:
        with announcing():
            return args._run(args)
    except KeyboardInterrupt:
        return _fail("interrupted", ExitCode.FAILED)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
