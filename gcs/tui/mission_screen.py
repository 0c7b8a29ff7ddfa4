"""The mission list: every mission with its summary and preflight result; the
keys to start it in simulation, against the embedded bridge or against given
vehicles, and to open a past run."""

from __future__ import annotations

from pathlib import Path

from rich.markup import escape
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, VerticalScroll
from textual.screen import Screen
from textual.widgets import Footer, OptionList, Static
from textual.widgets.option_list import Option

from .catalog import MissionEntry

_MARK = {"error": "[red]✗[/]", "infeasible": "[red]✗[/]", "pending": "[dim]…[/]",
         "feasible": "[green]✓[/]"}


def entry_label(entry: MissionEntry) -> str:
    return f"{_MARK[entry.status]} {escape(entry.name)}"


def shown_path(path: Path) -> str:
    """Relative to the working directory when below it (shorter on 80 columns)."""
    try:
        return str(path.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def entry_detail(entry: MissionEntry) -> str:
    lines = [f"[b]{escape(entry.name)}[/]  [dim]{escape(shown_path(entry.path))}[/]"]
    if entry.spec is not None and entry.spec.description:
        lines.append(escape(entry.spec.description))
    lines.append("")
    for label, text in entry.summary:
        lines.append(f"[b]{label:>10}[/]  {escape(text)}")
    lines.append("")
    if entry.error is not None:
        lines.append(f"[b red]error[/] {escape(entry.error)}")
    elif entry.feasible is None:
        lines.append("[b]preflight[/] [dim]running...[/]")
    elif entry.feasible:
        lines.append(f"[b green]preflight ok[/] {escape(entry.preflight)}")
    else:
        lines.append(f"[b red]preflight failed[/] {escape(entry.preflight)}")
    return "\n".join(lines)


class MissionScreen(Screen):
    BINDINGS = [
        Binding("s", "start('sim')", "Sim"),
        Binding("f", "start('fly')", "Fly (bridge)"),
        Binding("c", "start('connect')", "Fly (connect)"),
        Binding("o", "open_run", "Open run"),
    ]

    def __init__(self, entries: list[MissionEntry]) -> None:
        super().__init__()
        self.entries = entries

    def compose(self) -> ComposeResult:
        with Horizontal():
            yield OptionList(*[Option(entry_label(e), id=str(i))
                               for i, e in enumerate(self.entries)], id="missions")
            with VerticalScroll(id="detail-box"):
                yield Static(id="detail")
        yield Footer()

    def on_mount(self) -> None:
        if not self.entries:
            self.query_one("#detail", Static).update(
                "[red]no mission files found[/] (give a file or a folder: cooplift tui PATH)")
            return
        self.query_one(OptionList).highlighted = 0
        self.query_one(OptionList).focus()
        self.show_detail()

    @property
    def selected(self) -> MissionEntry | None:
        index = self.query_one(OptionList).highlighted
        return self.entries[index] if index is not None and self.entries else None

    def show_detail(self) -> None:
        entry = self.selected
        if entry is not None:
            self.query_one("#detail", Static).update(entry_detail(entry))

    def refresh_entry(self, index: int) -> None:
        """Redraw one entry after its preflight finished."""
        options = self.query_one(OptionList)
        options.replace_option_prompt_at_index(index, entry_label(self.entries[index]))
        if options.highlighted == index:
            self.show_detail()

    def on_option_list_option_highlighted(self, _event: OptionList.OptionHighlighted) -> None:
        self.show_detail()

    def on_option_list_option_selected(self, _event: OptionList.OptionSelected) -> None:
        self.action_start("sim")

    def action_start(self, mode: str) -> None:
        entry = self.selected
        if entry is not None:
            self.app.request_start(entry, mode)

    def action_open_run(self) -> None:
        self.app.request_open_run()
