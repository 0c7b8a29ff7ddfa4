"""``cooplift tui``: the terminal mission launcher (Textual).

The flight runs as a child process (``python -m gcs sim|fly ... --out DIR``,
``gcs.tui.process``) whose files are followed as they grow (``gcs.tui.sources``);
the UI never waits on a link. Keys: the mission screen's start keys, ``a`` abort
(any screen, while flying: SIGINT to the flight, escalated), ``q`` quit (asks
while flying), ``o`` open a past run to replay it.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from textual.app import App
from textual.binding import Binding
from textual.screen import Screen

from gcs.clock import WallClock

from .catalog import MissionEntry, default_paths, load_catalog, run_preflight
from .dialogs import ConnectScreen, OpenRunScreen, arm_confirmation, quit_confirmation
from .mission_screen import MissionScreen
from .model import ModelSettings, RunModel
from .process import AbortPolicy, FlightProcess, RunRequest
from .run_screen import RunScreen, RunView
from .sources import (
    LiveSource,
    ReplaySettings,
    ReplaySource,
    UnixClock,
    past_runs,
    read_metrics,
    run_shape,
)
from .styles import CSS
from .widgets import PlotSettings

DEFAULT_GROUND_SYSID = 255


@dataclass(frozen=True)
class TuiSettings:
    """paths: mission files/folders (empty: ./mission_configs or the project's);
    runs_dir: where runs are written and looked for; duration_s: override of every
    mission's duration; connect: default connection strings; refresh_s: UI poll
    period; plots: let sim/fly write their PNG plots; replay: a run directory to
    open; fly_args: more arguments of ``cooplift fly`` (--realtime, ports)."""

    paths: tuple[Path, ...] = ()
    runs_dir: Path = Path("runs")
    duration_s: float | None = None
    connect: tuple[str, ...] = ()
    refresh_s: float = 0.25
    plots: bool = True
    replay: Path | None = None
    fly_args: tuple[str, ...] = ()
    abort: AbortPolicy = field(default_factory=AbortPolicy)
    model: ModelSettings = field(default_factory=ModelSettings)
    plot: PlotSettings = field(default_factory=PlotSettings)
    replay_pace: ReplaySettings = field(default_factory=ReplaySettings)


class CoopliftApp(App):
    TITLE = "cooplift"
    CSS = CSS
    BINDINGS = [
        Binding("a", "abort", "ABORT", priority=True),
        Binding("q", "quit_app", "Quit"),
        Binding("ctrl+q", "quit_app", "Quit", show=False, priority=True),
        Binding("ctrl+c", "interrupt", "Abort/Quit", show=False, priority=True),
    ]

    def __init__(self, settings: TuiSettings | None = None) -> None:
        super().__init__()
        self.settings = settings or TuiSettings()
        paths = list(self.settings.paths) or default_paths(Path.cwd())
        self.entries: list[MissionEntry] = load_catalog(paths, self.settings.duration_s)
        self.mission_screen = MissionScreen(self.entries)
        self.run_screen: RunScreen | None = None
        self.flight: FlightProcess | None = None
        self.quit_pending = False
        self.notices: list[str] = []  # every notification shown, for the record

    def notify(self, message: str, **kwargs: object) -> None:  # type: ignore[override]
        self.notices.append(message)
        kwargs.setdefault("markup", False)  # messages quote file names and YAML
        super().notify(message, **kwargs)

    # --- lifecycle ----------------------------------------------------------------
    def get_default_screen(self) -> Screen:
        return self.mission_screen

    def on_mount(self) -> None:
        self.set_interval(self.settings.refresh_s, self._tick)
        self.run_worker(self._preflight_all, thread=True, exclusive=True, group="preflight")
        if self.settings.replay is not None:
            self.open_replay(self.settings.replay)

    def _preflight_all(self) -> None:
        for i, entry in enumerate(self.entries):
            if entry.spec is not None and entry.feasible is None and entry.error is None:
                run_preflight(entry)
                self.call_from_thread(self.mission_screen.refresh_entry, i)

    @property
    def flying(self) -> bool:
        return self.flight is not None and self.flight.running

    def _tick(self) -> None:
        if self.run_screen is not None:
            self.run_screen.tick()
        elif self.flight is not None:
            self.flight.poll()
        if self.flight is not None and not self.flight.running:
            self.flight.poll()
            if self.run_screen is None or self.run_screen.finished:
                self.flight = None
        if self.quit_pending and self.flight is None:
            self.exit()

    def on_unmount(self) -> None:
        # The UI going away must not leave a flight running unattended.
        flight = self.flight
        if flight is not None and flight.running:
            flight.abort()
            deadline = flight.clock.now() + self.settings.abort.kill_after_s
            while flight.running and flight.clock.now() < deadline:
                flight.poll()
                time.sleep(self.settings.refresh_s)
            if flight.running:
                flight.kill()

    # --- keys ---------------------------------------------------------------------
    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "abort":
            return self.flying
        return True

    def action_abort(self) -> None:
        flight = self.flight
        if flight is None or not flight.running:
            return
        before = list(flight.signals_sent)
        flight.abort()
        sent = flight.signals_sent[len(before):]
        if self.run_screen is not None and sent:
            what = ("ABORT requested: SIGINT to the flight process" if not before
                    else f"abort forced: {sent[0]} to the flight process")
            self.run_screen.model.log(f"{what} {flight.pid}")
        elif before:
            self.notify("abort already sent; press again to force the next step",
                        severity="warning", timeout=3)
        self.refresh_bindings()

    def action_quit_app(self) -> None:
        if not self.flying:
            self.exit()
            return

        def answered(yes: bool | None) -> None:
            if yes:
                self.quit_pending = True
                self.action_abort()

        self.push_screen(quit_confirmation(), answered)

    def action_interrupt(self) -> None:
        if self.flying:
            self.action_abort()
        else:
            self.exit()

    # --- starting -----------------------------------------------------------------
    def request_start(self, entry: MissionEntry, mode: str) -> None:
        if self.flight is not None:
            self.notify("a flight is running: abort it or wait for its end", severity="warning")
            return
        if not entry.startable:
            self.notify(entry.why_not_startable(), title="cannot start", severity="error",
                        timeout=8)
            return
        if mode == "sim":
            self.launch(entry, "sim", ())
        elif mode == "fly":
            self.launch(entry, "fly", ())
        else:
            urls = list(self.settings.connect) or list(entry.spec.connections.vehicles)

            def confirmed(urls: list[str], yes: bool | None) -> None:
                if yes:
                    self.launch(entry, "fly", tuple(urls))

            def got_urls(urls: list[str] | None) -> None:
                if urls:
                    self.push_screen(arm_confirmation(entry.name, entry.spec.n, urls),
                                     lambda yes: confirmed(urls, yes))

            self.push_screen(ConnectScreen(entry.name, entry.spec.n, urls), got_urls)

    def new_run_dir(self, name: str, mode: str) -> Path:
        stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime(UnixClock().now()))  # UTC
        base = self.settings.runs_dir / f"{name}-{mode}-{stamp}"
        out, k = base, 1
        while out.exists():
            out, k = Path(f"{base}-{k}"), k + 1
        return out

    def launch(self, entry: MissionEntry, mode: str, connect: tuple[str, ...]) -> None:
        spec = entry.spec
        label = "connect" if connect else ("bridge" if mode == "fly" else "sim")
        request = RunRequest(mode=mode, mission=entry.path,
                             out_dir=self.new_run_dir(entry.name, label),
                             duration_s=self.settings.duration_s, connect=connect,
                             plots=self.settings.plots, extra_args=self.settings.fly_args)
        flight = FlightProcess(request, WallClock(), self.settings.abort)
        try:
            flight.start()
        except OSError as exc:
            self.notify(f"cannot launch the flight process: {exc}", severity="error")
            return
        self.flight = flight
        names = [v.name or f"vehicle {i}" for i, v in enumerate(spec.vehicles)]
        model = RunModel(spec.n, spec.duration_s, names, spec.connections.own_sysid,
                         self.settings.model)
        model.log(f"launched {' '.join(request.argv()[1:])} (pid {flight.pid})")
        view = RunView(entry.name, label, request.out_dir, spec.monitor.telemetry_timeout_s,
                       has_load=spec.load is not None)
        self.run_screen = RunScreen(model, LiveSource(model, flight), view, self.settings.plot)
        self.push_screen(self.run_screen)

    def run_finished(self, screen: RunScreen) -> None:
        """Back from a finished run (or replay) to the mission list."""
        if screen is self.run_screen:
            self.run_screen = None
        self.pop_screen()

    # --- past runs ----------------------------------------------------------------
    def request_open_run(self) -> None:
        if self.flight is not None:
            self.notify("a flight is running", severity="warning")
            return
        root = self.settings.runs_dir

        def chosen(path: Path | None) -> None:
            if path is not None:
                self.open_replay(path)

        self.push_screen(OpenRunScreen(past_runs(root), root), chosen)

    def open_replay(self, run_dir: Path) -> None:
        n, end = run_shape(run_dir)
        metrics = read_metrics(run_dir) or {}
        entry = next((e for e in self.entries
                      if e.spec is not None and e.spec.name == metrics.get("mission")), None)
        if entry is not None:
            spec = entry.spec
            names = [v.name or f"vehicle {i}" for i, v in enumerate(spec.vehicles)]
            sysid, stale = spec.connections.own_sysid, spec.monitor.telemetry_timeout_s
            n, has_load = n or spec.n, spec.load is not None
        else:
            names, sysid, stale, has_load = [], DEFAULT_GROUND_SYSID, float("inf"), True
        if n == 0 and not (run_dir / "flight.tlog").exists():
            self.notify(f"{run_dir}: no timeseries.csv or flight.tlog to replay",
                        severity="error")
            return
        model = RunModel(n, end, names, sysid, self.settings.model)
        source = ReplaySource(model, run_dir, WallClock(), self.settings.replay_pace)
        title = str(metrics.get("mission", run_dir.name))
        view = RunView(title, "replay", run_dir, stale, has_load)
        self.run_screen = RunScreen(model, source, view, self.settings.plot)
        self.push_screen(self.run_screen)


def run_tui(settings: TuiSettings) -> int:
    """Run the app until the operator quits; returns the exit code."""
    CoopliftApp(settings).run()
    return 0


def settings_from(paths: Sequence[Path], **kwargs: object) -> TuiSettings:
    """Settings with run directories among ``paths`` taken as the run to replay."""
    from .sources import is_run_dir

    missions = tuple(p for p in paths if not is_run_dir(Path(p)))
    replays = [Path(p) for p in paths if is_run_dir(Path(p))]
    return TuiSettings(paths=missions, replay=replays[0] if replays else None, **kwargs)
