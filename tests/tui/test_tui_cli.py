"""``cooplift tui`` arguments -> the app's settings."""

from __future__ import annotations

from pathlib import Path

from tui_support import short_mission

from gcs.app.cli import build_parser
from gcs.tui import settings_from


def test_arguments_and_run_directories(missions_dir: Path, tmp_path: Path) -> None:
    mission = short_mission(missions_dir, 3.0)
    run = tmp_path / "runs" / "old-run"
    run.mkdir(parents=True)
    (run / "timeseries.csv").write_text("t,e_l_norm\n0,1\n")
    args = build_parser().parse_args(["tui", str(mission), str(run), "--connect", "udp://a:1",
                                      "--duration", "5", "--realtime", "--runs",
                                      str(tmp_path / "runs"), "--no-plots"])
    assert args.command == "tui"
    s = settings_from(args.paths, runs_dir=args.runs, duration_s=args.duration,
                      connect=tuple(args.connect), plots=not args.no_plots)
    assert s.paths == (mission,) and s.replay == run
    assert s.connect == ("udp://a:1",) and s.duration_s == 5.0 and not s.plots
    assert s.runs_dir == tmp_path / "runs"
    assert args.realtime
