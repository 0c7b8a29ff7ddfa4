"""One run's views: the records and events of a run fanned out to a Rerun recording
and an MCAP file, whichever the command line asked for (``--view``, ``--mcap``)."""

from __future__ import annotations

import queue
import sys
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gcs.mission.schema import MissionSpec

from .scene import RecordBuffer, SceneSpec

# Between batches: at least FLUSH_S of the run's time and WALL_FLUSH_S of wall time (a
# live view lags by about this). A Rerun send_columns call costs ~0.3 ms whatever its
# rows, so the cost is a few calls per wall refresh, not per simulated second.
FLUSH_S = 0.5
WALL_FLUSH_S = 0.5


@dataclass
class RunViews:
    """``record`` and ``event`` go to every open view; ``close`` flushes them (the
    tlog's frames are appended to the MCAP then).

    The control loop only gathers rows (``RecordBuffer``); each due batch, and each
    event in its order, is written by one worker thread, so the cycle that completes
    a batch does not wait for the viewers' encoding before its setpoints go out. A
    view that fails is dropped and ``errors`` says why; the flight goes on."""

    sinks: list[Any] = field(default_factory=list)
    tlog: Path | None = None
    event_times: list[float] = field(default_factory=list)
    engaged: float | None = None
    buffer: RecordBuffer | None = None
    errors: list[str] = field(default_factory=list)
    _queue: queue.Queue | None = None
    _worker: threading.Thread | None = None

    @staticmethod
    def started(scene: SceneSpec, sinks: list[Any], tlog: Path | None = None) -> RunViews:
        """The views of one scene, batched (``FLUSH_S``, ``WALL_FLUSH_S``), running."""
        return RunViews(sinks=sinks, tlog=tlog,
                        buffer=RecordBuffer(scene, FLUSH_S, WALL_FLUSH_S)).start()

    def start(self) -> RunViews:
        self._queue = queue.Queue()
        self._worker = threading.Thread(target=self._work, name="views", daemon=True)
        self._worker.start()
        return self

    def record(self, record: Any) -> None:
        batch = self.buffer.add(record)
        if batch is not None:
            self._queue.put(("batch", batch))

    def event(self, event: dict[str, Any]) -> None:
        t = float(event["t"])
        self.event_times.append(t)
        if event.get("event") == "engaged":  # a fly's rows count from here
            self.engaged = t
            self._flush()
            self._queue.put(("offset", t))
        self._queue.put(("event", event))

    def _flush(self) -> None:
        batch = self.buffer.take()
        if batch is not None:
            self._queue.put(("batch", batch))

    def _work(self) -> None:
        while True:
            kind, item = self._queue.get()
            if kind == "stop":
                return
            for sink in list(self.sinks):
                try:
                    if kind == "batch":
                        sink.log_batch(item)
                    elif kind == "event":
                        sink.event(item)
                    else:
                        sink.row_offset = item
                except Exception as exc:  # a viewer's failure must not end the flight
                    self.errors.append(f"{type(sink).__name__}: {exc}")
                    self.sinks.remove(sink)

    def close(self) -> None:
        if self._worker is None:
            return
        self._flush()
        self._queue.put(("stop", None))
        self._worker.join()
        self._worker = None
        for sink in self.sinks:
            try:
                if self.tlog is not None and self.tlog.exists() and hasattr(sink, "log_tlog"):
                    sink.log_tlog(self.tlog, self.event_times, self.engaged)
                sink.close()
            except Exception as exc:
                self.errors.append(f"{type(sink).__name__}: {exc}")
        self.sinks = []
        for error in self.errors:  # the run's own results are unaffected: say so, once
            print(f"cooplift: a view stopped: {' '.join(error.split())}", file=sys.stderr)

    def __bool__(self) -> bool:
        return bool(self.sinks)


def open_views(spec: MissionSpec, *, view: str | None, mcap: Path | None,
               run_name: str, tlog: Path | None = None) -> RunViews:
    """``view``: None (no Rerun), ``""`` (spawn the viewer) or an .rrd path.
    Raises ``gcs.view.display.ViewError`` (one line) when a view cannot open."""
    if view is None and mcap is None:
        return RunViews(tlog=tlog)
    scene = SceneSpec.of_mission(spec)
    sinks: list[Any] = []
    if view is not None:
        from .rerun_log import RerunView

        sinks.append(RerunView(scene, view, run_name))
    if mcap is not None:
        from .mcap_log import McapLog

        sinks.append(McapLog(scene, mcap))
    return RunViews.started(scene, sinks, tlog)
