"""The run screen: a live flight (``LiveSource``) or a replay (``ReplaySource``).

Per-vehicle table, load error and tensions as numbers and plots, the phase,
elapsed and remaining time, the event log and, once over, the results. Abort and
quit are the app's keys (they work on every screen); this screen's own keys are
going back, the replay controls and ``v``, the run in Rerun's 3-D viewer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from rich.markup import escape
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.css.query import NoMatches
from textual.screen import Screen
from textual.widgets import Footer, RichLog

from gcs.clock import WallClock

from .model import RunModel
from .sources import LiveSource, ReplaySource, plot_files
from .view3d import export_and_open
from .widgets import (
    Curves,
    LoadPanel,
    PlotSettings,
    ResultPanel,
    SeriesPlot,
    StatusLine,
    VehicleTable,
    fmt,
    results_text,
)


@dataclass(frozen=True)
class RunView:
    """What the screen is about: title (mission), mode label, output directory and
    the link age above which a vehicle's link shows as lost."""

    title: str
    mode: str
    out_dir: Path
    stale_after_s: float
    has_load: bool = True


class RunScreen(Screen):
    BINDINGS = [
        Binding("escape,b", "back", "Back", show=True),
        Binding("space", "pause", "Pause"),
        Binding("plus,equals_sign", "speed(1)", "Faster"),
        Binding("minus", "speed(-1)", "Slower"),
        Binding("v", "view3d", "3-D view"),
    ]

    def __init__(self, model: RunModel, source: LiveSource | ReplaySource, view: RunView,
                 plots: PlotSettings | None = None) -> None:
        super().__init__()
        self.model = model
        self.source = source
        self.view = view
        self.plot_settings = plots or PlotSettings()
        self.done_shown = False
        self.app_clock = WallClock()
        self._plots_stale = False
        self._plotted_at = -math.inf
        self._keys_state: tuple[object, ...] = ()

    @property
    def live(self) -> bool:
        return isinstance(self.source, LiveSource)

    @property
    def finished(self) -> bool:
        return self.source.finished

    def compose(self) -> ComposeResult:
        n = self.model.n
        yield StatusLine(id="status")
        yield VehicleTable(id="vehicles")
        yield LoadPanel(id="load")
        thrust = Curves("commanded thrust (0-1)", tuple(f"thrust_norm_{i}" for i in range(n)),
                        tuple(f"u{i}" for i in range(n)))
        tension = Curves("cable tensions (N)", tuple(f"T_{i}" for i in range(n)),
                         tuple(f"T{i}" for i in range(n)))
        with Horizontal(id="plots"):
            yield SeriesPlot(Curves("load error (m)", ("e_l_norm",), ("|e_l|",)),
                             self.plot_settings, id="plot-error")
            if self.view.has_load:
                yield SeriesPlot(tension, self.plot_settings, fallback=thrust, id="plot-2")
            else:
                yield SeriesPlot(thrust, self.plot_settings, id="plot-2")
        yield ResultPanel(id="results")
        yield RichLog(id="events", max_lines=500, wrap=True, markup=False)
        yield Footer()

    def on_mount(self) -> None:
        self.query_one("#results").display = False
        self.query_one(VehicleTable).styles.height = self.model.n + 1
        self.tick()

    # --- updates ------------------------------------------------------------------
    def state_text(self) -> str:
        src = self.source
        if isinstance(src, ReplaySource):
            if src.finished:
                return "[b]REPLAY DONE[/]"
            return f"[b]{'PAUSED' if src.paused else 'REPLAY'} x{src.speed:g}[/]"
        code = self.model.exit_code
        proc = src.process
        if code is None:
            if proc.abort_started is not None:
                return f"[b red]ABORTING ({', '.join(proc.signals_sent)})[/]"
            return "[b green]RUNNING[/]" if self.model.rows else "[b]LAUNCHING[/]"
        if code == 0:
            return "[b green]COMPLETED[/]"
        if proc.abort_started is not None or code == 1:
            return "[b red]ABORTED[/]"
        return f"[b red]FAILED (exit {code})[/]"

    def tick(self) -> None:
        """Poll the source and redraw what changed (the app's timer calls this)."""
        changed = self.source.poll()
        if not self.is_mounted or not self.children:
            return  # being torn down (the app is closing): keep polling only
        m = self.model
        status = (f"[b]{escape(self.view.title)}[/] \\[{self.view.mode}]  "
                  f"phase [b]{escape(m.phase)}[/]  {self.state_text()}  "
                  f"t {fmt(m.elapsed, '.1f')}/{m.duration_s:g} s  "
                  f"left {fmt(m.remaining, '.1f')} s")
        try:
            self.query_one(StatusLine).update(status)
        except NoMatches:
            return
        # once over, the links as they were at the last frame, not ageing forever
        now = self.source.now() if not self.finished else m.last_tlog_time
        self.query_one(VehicleTable).show(m.vehicle_rows(now), self.view.stale_after_s)
        log = self.query_one(RichLog)
        for line in m.take_new_events():
            log.write(line)
        if changed:
            self.query_one(LoadPanel).show(m)
            self._plots_stale = True
        wall = self.app_clock.now()
        if self._plots_stale and (self.finished or wall - self._plotted_at
                                  >= self.plot_settings.redraw_s):
            for plot in self.query(SeriesPlot):
                plot.draw(m)
            self._plots_stale, self._plotted_at = False, wall
        if self.finished and not self.done_shown:
            self.done_shown = True
            panel = self.query_one(ResultPanel)
            panel.update(results_text(m, self.view.out_dir, plot_files(self.view.out_dir)))
            panel.display = True
        # the footer recomposes on a refresh: only when what is allowed changed
        keys_state = (self.finished, self.state_text())
        if keys_state != self._keys_state:
            self._keys_state = keys_state
            self.app.refresh_bindings()

    # --- keys ---------------------------------------------------------------------
    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "back":
            return True if self.finished or not self.live else None
        if action in ("pause", "speed"):
            return not self.live
        return True

    def action_back(self) -> None:
        if self.finished or not self.live:
            self.app.run_finished(self)

    def action_pause(self) -> None:
        if isinstance(self.source, ReplaySource):
            self.source.toggle_pause()

    def action_speed(self, step: int) -> None:
        if isinstance(self.source, ReplaySource):
            self.source.change_speed(step)

    def action_view3d(self) -> None:
        """The run so far in the Rerun viewer (``view3d``), exported off the UI thread."""
        self.app.notify("3-D view: exporting the run ...")
        self.run_worker(lambda: self.app.call_from_thread(
            self.app.notify, export_and_open(self.view.out_dir)), thread=True,
            group="view3d", exclusive=True)

