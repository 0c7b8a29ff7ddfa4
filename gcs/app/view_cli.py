"""The command line of the views: ``--view`` and ``--mcap`` on ``sim`` and ``fly``, and
``cooplift export RUN_DIR`` (``gcs.view``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from gcs.exit_codes import ExitCode
from gcs.mission import MissionSpec
from gcs.view.display import ViewError, check_target, output_file_problem
from gcs.view.views import RunViews, open_views

from .fly_cli import fail


def add_view_args(p: argparse.ArgumentParser, mcap: bool = True) -> None:
    g = p.add_argument_group("seeing the flight (docs/view.md)")
    g.add_argument("--view", nargs="?", const="", metavar="FILE.rrd",
                   help="a live 3-D view in the Rerun viewer (needs a display); with a "
                        "file, the recording is saved there instead (open it with "
                        "`rerun FILE.rrd`)")
    if not mcap:
        return
    g.add_argument("--mcap", type=Path, metavar="FILE.mcap",
                   help="write the flight as MCAP for Foxglove while it flies")


def check_view_args(args: argparse.Namespace) -> str | None:
    """One line naming what is wrong with --view / --mcap, or None."""
    if args.view is not None:
        try:
            check_target(args.view)
        except ViewError as exc:
            return str(exc)
    mcap = getattr(args, "mcap", None)
    return None if mcap is None else output_file_problem("--mcap", mcap, ".mcap")


def open_run_views(args: argparse.Namespace, spec: MissionSpec, out: Path) -> RunViews:
    return open_views(spec, view=args.view, mcap=args.mcap, run_name=out.name,
                      tlog=out / "flight.tlog")


# --- export --------------------------------------------------------------------------
def configure_export(p: argparse.ArgumentParser) -> None:
    p.add_argument("run_dir", type=Path, metavar="RUN_DIR",
                   help="a run's folder (what sim or fly wrote)")
    p.add_argument("--mcap", nargs="?", const="", metavar="FILE.mcap",
                   help="write MCAP for Foxglove (default RUN_DIR/flight.mcap)")
    p.add_argument("--rrd", nargs="?", const="", metavar="FILE.rrd",
                   help="write a Rerun recording (default RUN_DIR/flight.rrd)")
    p.add_argument("--png", nargs="?", const="", metavar="FILE.png",
                   help="a 3-D snapshot of the last instant (default RUN_DIR/scene_3d.png)")
    p.add_argument("--mission", type=Path, metavar="FILE",
                   help="the mission the run flew (default RUN_DIR/mission.yaml)")


def run_export(args: argparse.Namespace) -> int:
    from gcs.view.export import ExportError, export_run

    if args.mcap is None and args.rrd is None and args.png is None:
        return fail("export: nothing to write: give --mcap, --rrd and/or --png",
                    ExitCode.INVALID)
    mcap = None if args.mcap is None else Path(args.mcap or args.run_dir / "flight.mcap")
    rrd = None if args.rrd is None else Path(args.rrd or args.run_dir / "flight.rrd")
    png = None if args.png is None else Path(args.png or args.run_dir / "scene_3d.png")
    for path, suffix in ((mcap, ".mcap"), (rrd, ".rrd"), (png, ".png")):
        if path is not None and path.suffix != suffix:
            return fail(f"export: {path}: the file must end in {suffix}", ExitCode.INVALID)
    try:
        done = export_run(args.run_dir, mcap=mcap, rrd=rrd, png=png, mission=args.mission)
    except ExportError as exc:
        return fail(exc, ExitCode.INVALID)
    except OSError as exc:
        return fail(f"export: {exc.filename or ''}: {exc.strerror or exc}", ExitCode.INVALID)
    wrote = " and ".join(str(p) for p in (done.mcap, done.rrd, done.png) if p is not None)
    print(f"{args.run_dir}: {done.cycles} cycles, {done.events} events, "
          f"{done.mavlink_frames} MAVLink frames -> {wrote}")
    return ExitCode.OK
