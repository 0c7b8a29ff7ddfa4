"""``events.jsonl``: one JSON object per line, flushed as written (a killed run keeps them).

Every lifecycle transition, command result, monitor trip and abort step is an
event ``{"t": s on the run's clock, "event": kind, ...}``; ``t`` is the lockstep
(simulated) time or monotonic wall time since the run started.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import IO, Any


def _plain(value: Any) -> Any:
    """JSON-safe copy: numpy scalars/arrays to Python, non-finite floats to None."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


class EventLog:
    """Append-only event log; ``events`` keeps them in memory for the summary."""

    def __init__(self, path: Path | None = None, views: Any = None) -> None:
        """``views``: an object whose ``event(dict)`` sees every event too."""
        self.events: list[dict[str, Any]] = []
        self.views = views if views else None
        self._file: IO[str] | None = None
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            self._file = path.open("w", encoding="utf-8")

    def emit(self, t: float, event: str, **fields: Any) -> dict[str, Any]:
        record = {"t": round(float(t), 6), "event": event, **_plain(fields)}
        self.events.append(record)
        if self.views is not None:
            self.views.event(record)
        if self._file is not None:
            self._file.write(json.dumps(record) + "\n")
            self._file.flush()
        return record

    def of_kind(self, event: str) -> list[dict[str, Any]]:
        return [e for e in self.events if e["event"] == event]

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
