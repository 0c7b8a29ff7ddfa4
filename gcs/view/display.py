"""Whether a viewer window can open here (a leaf: the TUI asks without loading Rerun)."""

from __future__ import annotations

import os
import sys


def has_display() -> bool:
    """macOS and Windows always have one; elsewhere X11 or Wayland must be named."""
    return sys.platform in ("darwin", "win32") or bool(
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
