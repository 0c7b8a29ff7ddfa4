"""One run's views: the records and events of a run fanned out to a Rerun recording
and an MCAP file, whichever the command line asked for (``--view``, ``--mcap``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gcs.mission.schema import MissionSpec

from .scene import SceneSpec


@dataclass
class RunViews:
    """``record`` and ``event`` go to every open view; ``close`` flushes them (the
    tlog's frames are appended to the MCAP then)."""

    sinks: list[Any] = field(default_factory=list)
    tlog: Path | None = None
    event_times: list[float] = field(default_factory=list)
    engaged: float | None = None

    def record(self, record: Any) -> None:
        for sink in self.sinks:
            sink.record(record)

    def event(self, event: dict[str, Any]) -> None:
        t = float(event["t"])
        self.event_times.append(t)
        if event.get("event") == "engaged":  # a fly's rows count from here
            self.engaged = t
            for sink in self.sinks:
                sink.flush()
                sink.row_offset = t
        for sink in self.sinks:
            sink.event(event)

    def close(self) -> None:
        for sink in self.sinks:
            sink.flush()
            if self.tlog is not None and self.tlog.exists() and hasattr(sink, "log_tlog"):
                sink.log_tlog(self.tlog, self.event_times, self.engaged)
            sink.close()
        self.sinks = []

    def __bool__(self) -> bool:
        return bool(self.sinks)


def open_views(spec: MissionSpec, *, view: str | None, mcap: Path | None,
               run_name: str, tlog: Path | None = None) -> RunViews:
    """``view``: None (no Rerun), ``""`` (spawn the viewer) or an .rrd path.
    Raises ``gcs.view.rerun_log.ViewError`` (one line) when a view cannot open."""
    views = RunViews(tlog=tlog)
    if view is None and mcap is None:
        return views
    scene = SceneSpec.of_mission(spec)
    if view is not None:
        from .rerun_log import RerunView

        views.sinks.append(RerunView(scene, view, run_name))
    if mcap is not None:
        from .mcap_log import McapLog

        views.sinks.append(McapLog(scene, mcap))
    return views
