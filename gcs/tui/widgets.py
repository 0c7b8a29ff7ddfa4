"""Widgets of the run screen: status line, vehicle table, load numbers, live
plots (plotext through ``textual-plotext``), results."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rich.markup import escape
from textual.widgets import DataTable, Static
from textual_plotext import PlotextPlot

from .model import RunModel


@dataclass(frozen=True)
class PlotSettings:
    """window_s: seconds of history plotted; max_points: samples per curve
    (decimated to about the widget's width in braille dots); redraw_s: least
    interval between two redraws (plotext is the costliest part of the UI)."""

    window_s: float = 30.0
    max_points: int = 160
    redraw_s: float = 1.0


def fmt(value: float | None, spec: str = ".2f", unit: str = "") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:{spec}}{unit}"


def delay_text(row: dict[str, Any]) -> str:
    """The ground station's view of a vehicle's link: its samples' age and the uplink
    delay, ms ("-" where not measured: ``sim``, or before TIMESYNC answered)."""
    age, up = row.get("sample_age", math.nan), row.get("uplink", math.nan)
    if not (math.isfinite(age) and math.isfinite(up)):
        return "-"
    return f"{1e3 * age:.0f}+{1e3 * up:.0f} ms"


def link_text(age: float, stale_after_s: float) -> str:
    if not math.isfinite(age):
        return "-"
    return f"[red]LOST {age:.1f}s[/]" if age > stale_after_s else f"[green]ok {age:.1f}s[/]"


class VehicleTable(DataTable):
    COLUMNS = ("vehicle", "link", "mode", "armed", "batt", "thrust", "tilt", "age+up")

    def on_mount(self) -> None:
        self.cursor_type = "none"
        self.zebra_stripes = True
        self._cols = self.add_columns(*self.COLUMNS)
        self._shown: list[tuple[str, ...]] = []

    def show(self, rows: list[dict[str, Any]], stale_after_s: float) -> None:
        """Update the cells that changed (rebuilt only when the vehicles change)."""
        cells = []
        for r in rows:
            armed = {True: "[b yellow]ARMED[/]", False: "no", None: "-"}[r["armed"]]
            cells.append((escape(r["name"]), link_text(r["link"], stale_after_s),
                          escape(r["mode"]), armed,
                          fmt(r["battery"], ".0f", "%"), fmt(r["thrust"], ".0f", "%"),
                          fmt(r["tilt"], ".1f", "°"), delay_text(r)))
        if [c[0] for c in cells] != [c[0] for c in self._shown]:
            self.clear()
            for c in cells:
                self.add_row(*c, key=c[0])
        else:
            for old, new in zip(self._shown, cells, strict=True):
                for col, a, b in zip(self._cols, old, new, strict=True):
                    if a != b:
                        self.update_cell(new[0], col, b, update_width=True)
        self._shown = cells


class LoadPanel(Static):
    def show(self, model: RunModel) -> None:
        e = [model.value(f"e_l_{a}") for a in "xyz"]
        values = model.tensions()
        if any(math.isfinite(t) for t in values):
            tensions = f"tensions [b]{' '.join(fmt(t, '.2f') for t in values)}[/] N"
        else:
            tensions = "tensions not measured" if values else ""
        self.update(f"load error [b]{fmt(model.value('e_l_norm'), '.3f')}[/] m "
                    f"({', '.join(fmt(v, '+.2f') for v in e)})  {tensions}  "
                    f"V {fmt(model.value('V_total'), '.3g')}")


def _window(t: list[float], ys: list[list[float]], settings: PlotSettings
            ) -> tuple[list[float], list[list[float]]]:
    if not t:
        return [], [[] for _ in ys]
    start = 0
    t_end = t[-1]
    while start < len(t) and t[start] < t_end - settings.window_s:
        start += 1
    step = max(1, (len(t) - start) // settings.max_points)
    idx = range(start, len(t), step)
    return [t[i] for i in idx], [[y[i] for i in idx] for y in ys]


@dataclass(frozen=True)
class Curves:
    title: str
    keys: tuple[str, ...]
    labels: tuple[str, ...]


class SeriesPlot(PlotextPlot):
    """One plot of model series against time; ``fallback`` is drawn instead while
    the main curves have no finite value (tensions that fly does not measure)."""

    def __init__(self, curves: Curves, settings: PlotSettings,
                 fallback: Curves | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.curves = curves
        self.fallback = fallback
        self.settings = settings
        self.shown = curves

    def _pick(self, model: RunModel) -> Curves:
        if self.fallback is None:
            return self.curves
        for key in self.curves.keys:
            if any(math.isfinite(v) for v in model.series.values.get(key, ())):
                return self.curves
        return self.fallback

    def draw(self, model: RunModel) -> None:
        self.shown = c = self._pick(model)
        t = list(model.series.t)
        ys = [list(model.series.values.get(k, [])) for k in c.keys]
        t, ys = _window(t, ys, self.settings)
        plt = self.plt
        plt.clear_data()
        plt.clear_figure()
        plt.title(c.title)
        for y, label in zip(ys, c.labels, strict=True):
            pts = [(a, b) for a, b in zip(t, y, strict=False) if math.isfinite(b)]
            if pts:
                plt.plot([p[0] for p in pts], [p[1] for p in pts],
                         label=label if len(c.labels) > 1 else None, marker="braille")
        self.refresh()


class StatusLine(Static):
    pass


def results_text(model: RunModel, out_dir: Path, plots: list[Path]) -> str:
    m = model.metrics or {}
    keys = [("final_load_error_m", "final error", ".3f", " m"),
            ("mean_load_error_m", "mean", ".3f", " m"),
            ("max_load_error_m", "max", ".3f", " m"),
            ("convergence_time_s", "converged", ".2f", " s"),
            ("min_tension_n", "min tension", ".2f", " N"),
            ("max_thrust_n", "max thrust", ".2f", " N"),
            ("max_tilt_deg", "max tilt", ".1f", "°")]
    parts = []
    for key, label, spec, unit in keys:
        if key not in m:
            continue
        value = m[key]
        if value is None:
            text = "never" if key == "convergence_time_s" else "-"
        else:
            text = ("at " if key == "convergence_time_s" else "") + fmt(float(value), spec, unit)
        parts.append(f"{label} {text}")
    lines = ["[b]results[/] " + (", ".join(parts) if parts else "no metrics.json")]
    if m.get("abort_reason"):
        lines.append(f"[red]abort: {escape(str(m['abort_reason']))}[/]")
    lines.append(f"logs: {escape(str(out_dir))}")
    if plots:
        lines.append("plots: " + escape(", ".join(p.name for p in plots)))
    return "\n".join(lines)


class ResultPanel(Static):
    pass
