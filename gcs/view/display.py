"""Where a view goes: the viewer on a display, or a file. Light on purpose: the
command line checks ``--view`` and ``--mcap`` here before any run, without loading
Rerun or foxglove (half a second of imports every ``sim`` and ``fly`` would pay)."""

from __future__ import annotations

import os
import sys
from pathlib import Path


class ViewError(ValueError):
    """A view that cannot be opened (no display for a live viewer, a bad path)."""


def has_display() -> bool:
    """macOS and Windows always have one; elsewhere X11 or Wayland must be named."""
    return sys.platform in ("darwin", "win32") or bool(
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def output_file_problem(flag: str, path: Path, suffix: str) -> str | None:
    """One line naming what is wrong with ``flag``'s output file, or None."""
    if path.suffix != suffix:
        return f"{flag} {path}: the file must end in {suffix}"
    if not path.parent.exists():
        return f"{flag} {path}: folder {path.parent} does not exist"
    return None


def check_target(target: str) -> None:
    """``""``: the live viewer (needs a display); else an .rrd file to write."""
    if target == "":
        if not has_display():
            raise ViewError("--view: no display here to open the viewer on; give a file "
                            "instead (--view FLIGHT.rrd, then `rerun FLIGHT.rrd`)")
        return
    problem = output_file_problem("--view", Path(target), ".rrd")
    if problem is not None:
        raise ViewError(problem)
