"""Modal dialogs: arming real vehicles, quitting while flying, connection
strings, and opening a past run."""

from __future__ import annotations

from pathlib import Path

from rich.markup import escape
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, OptionList, Static
from textual.widgets.option_list import Option


class ConfirmScreen(ModalScreen[bool]):
    """A yes/no question; ``y`` confirms, ``n`` / Escape cancels; the focus starts on
    the cancel button, so Enter alone never confirms."""

    BINDINGS = [
        Binding("y", "answer(True)", "Yes"),
        Binding("n,escape", "answer(False)", "No"),
    ]

    def __init__(self, title: str, body: str, yes: str, no: str = "Cancel",
                 danger: bool = True) -> None:
        super().__init__()
        self.title_text = title
        self.body = body
        self.yes = yes
        self.no = no
        self.danger = danger

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog", classes="danger" if self.danger else ""):
            yield Label(f"[b]{self.title_text}[/]", id="dialog-title")
            yield Static(self.body, id="dialog-body")
            with Horizontal(id="dialog-buttons"):
                yield Button(f"{self.yes} (y)", id="yes",
                             variant="error" if self.danger else "primary")
                yield Button(f"{self.no} (n)", id="no", variant="default")

    def on_mount(self) -> None:
        self.query_one("#no", Button).focus()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id == "yes")

    def action_answer(self, value: bool) -> None:
        self.dismiss(value)


def arm_confirmation(mission: str, n: int, urls: list[str]) -> ConfirmScreen:
    body = (f"Mission [b]{escape(mission)}[/] will ARM and fly [b]{n} real vehicle(s)[/] at:\n  "
            + "\n  ".join(escape(u) for u in urls)
            + "\n\nClear the area. Abort: key [b]a[/] at any time.")
    return ConfirmScreen("Arm real vehicles?", body, "ARM and fly")


def quit_confirmation() -> ConfirmScreen:
    return ConfirmScreen("A flight is running", "Quit now sends the abort to all vehicles, "
                         "waits for the flight process to end, then leaves.", "Abort and quit",
                         "Keep flying")


class ConnectScreen(ModalScreen[list[str] | None]):
    """Connection strings, one per vehicle, separated by spaces."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, mission: str, n: int, urls: list[str]) -> None:
        super().__init__()
        self.mission = mission
        self.n = n
        self.urls = urls

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Label(f"[b]Fly {escape(self.mission)} against vehicles[/]")
            yield Static(f"{self.n} MAVLink connection string(s), e.g. udpin://0.0.0.0:14540, "
                         "separated by spaces. Enter to continue, Escape to cancel.")
            yield Input(" ".join(self.urls), placeholder="udpin://0.0.0.0:14540 ...",
                        id="urls")
            yield Label("", id="connect-error")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        urls = event.value.split()
        if len(urls) != self.n:
            self.query_one("#connect-error", Label).update(
                f"[red]expected {self.n} connection string(s), one per vehicle in mission "
                f"order, got {len(urls)}[/]")
            return
        self.dismiss(urls)

    def action_cancel(self) -> None:
        self.dismiss(None)


class OpenRunScreen(ModalScreen[Path | None]):
    """Pick a past run directory (newest first) or type a path."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, runs: list[Path], root: Path) -> None:
        super().__init__()
        self.runs = runs
        self.root = root

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Label(f"[b]Open a past run[/] (under {escape(str(self.root))})")
            options = [Option(escape(self._label(p)), id=str(i))
                       for i, p in enumerate(self.runs)]
            yield OptionList(*options, id="runs")
            yield Input(placeholder="or a run directory: runs/paper-circle-sim-...", id="path")
            yield Label("", id="open-error")

    def _label(self, path: Path) -> str:
        try:
            return str(path.relative_to(self.root)) or "."
        except ValueError:
            return str(path)

    def on_mount(self) -> None:
        if not self.runs:
            self.query_one("#runs").display = False
            self.query_one("#path", Input).focus()

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(self.runs[int(event.option.id)])

    def on_input_submitted(self, event: Input.Submitted) -> None:
        path = Path(event.value.strip()).expanduser()
        if not path.is_dir():
            self.query_one("#open-error", Label).update(
                f"[red]{escape(str(path))}: not a directory[/]")
            return
        self.dismiss(path)

    def action_cancel(self) -> None:
        self.dismiss(None)
