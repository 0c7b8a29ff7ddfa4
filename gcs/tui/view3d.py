"""The run screen's ``v`` key: the run as a Rerun recording, opened in the viewer.

``cooplift export RUN_DIR --rrd`` (a child process, as every flight the TUI starts)
writes ``flight.rrd`` from what the run has written so far (a live run: up to now);
where a display exists the Rerun viewer opens it, otherwise the path is shown to open
it elsewhere (``rerun FLIGHT.rrd``). The flight itself is never slowed by this.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from gcs.view.display import has_display

RECORDING = "flight.rrd"
EXPORT_TIMEOUT_S = 120.0


def export_and_open(run_dir: Path, python: str = sys.executable) -> str:
    """Export, then open the viewer if it can; returns the line to show."""
    path = run_dir / RECORDING
    try:
        done = subprocess.run([python, "-m", "gcs", "export", str(run_dir), "--rrd", str(path)],
                              capture_output=True, text=True, timeout=EXPORT_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return f"3-D view: the export of {run_dir} took over {EXPORT_TIMEOUT_S:g} s"
    if done.returncode != 0:
        why = (done.stderr.strip().splitlines() or ["no message"])[-1]
        return f"3-D view: {why}"
    if not has_display():
        return f"3-D view saved to {path} (no display here: open it with `rerun {path}`)"
    subprocess.Popen([python, "-m", "rerun", str(path)], stdin=subprocess.DEVNULL,
                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                     start_new_session=True)
    return f"3-D view of {path} opening in the Rerun viewer"
