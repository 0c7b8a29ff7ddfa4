"""Tails of the files a flight process writes as it runs.

Each follower reads only what was appended since its last ``poll()`` and keeps an
incomplete last line (or record) for the next call, so a file being written is
never misread. A file that does not exist yet reads as empty; one that shrank
(rewritten) is read again from its start.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .tails import LineTail

# The tlog tail lives with its frame parsing; re-exported with the other tails.
from .tlog_follow import TlogFollower, TlogRecord


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


class CsvFollower:
    """Rows of a CSV with a header line (``timeseries.csv``) as dicts of floats.

    Unparsable cells read as NaN; rows shorter than the header lack the missing
    columns. ``header`` is empty until the header line has been written.
    ``columns``: keep only these (None: all), which spares converting the rest.
    """

    def __init__(self, path: Path, columns: Callable[[str], bool] | None = None) -> None:
        self._tail = LineTail(path)
        self.header: list[str] = []
        self._keep = columns
        self._picks: list[tuple[int, str]] = []

    def poll(self) -> list[dict[str, float]]:
        rows: list[dict[str, float]] = []
        lines = self._tail.lines()
        if self._tail.restarted:
            self.header = []
        for line in lines:
            if not line.strip():
                continue
            cells = line.split(",")
            if not self.header:
                self.header = [c.strip() for c in cells]
                self._picks = [(i, k) for i, k in enumerate(self.header)
                               if self._keep is None or self._keep(k)]
                continue
            n = len(cells)
            rows.append({k: _number(cells[i]) for i, k in self._picks if i < n})
        return rows


class JsonlFollower:
    """Objects of a JSON-lines file (``events.jsonl``); a line that is not a JSON
    object comes back as ``{"message": <the line>}`` rather than being lost."""

    def __init__(self, path: Path) -> None:
        self._tail = LineTail(path)

    def poll(self) -> list[dict[str, Any]]:
        out: list[dict[str, Any]] = []
        for line in self._tail.lines():
            if not line.strip():
                continue
            try:
                obj = json.loads(line)
            except json.JSONDecodeError:
                obj = None
            out.append(obj if isinstance(obj, dict) else {"message": line.strip()})
        return out


__all__ = ["CsvFollower", "JsonlFollower", "TlogFollower", "TlogRecord"]
