"""How the three clocks of a run folder map onto its run time (the events' ``t``).

``timeseries.csv`` counts mission time, from the engagement (the ``engaged`` event)
in ``fly``, from 0 in ``sim``; ``flight.tlog`` stamps wall time, which in lockstep runs
faster or slower than run time: its span is stretched onto the events' span (both
start with the run and end with it). The TUI's replay and the views both put a run
on this one axis.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True)
class Timeline:
    row_offset: float = 0.0  # run time of mission time 0
    tlog_start: float = 0.0  # Unix s of the first frame
    tlog_scale: float = 1.0  # run seconds per tlog (wall) second

    @staticmethod
    def of(event_times: Iterable[float], engaged: float | None,
           tlog_span: tuple[float, float] | None) -> Timeline:
        """``event_times``: run times of the events; ``engaged``: that of the
        ``engaged`` event (None: mission time is run time); ``tlog_span``: Unix times of
        the tlog's first and last frames (None: no tlog)."""
        times = list(event_times)
        start, end = tlog_span if tlog_span is not None else (0.0, 0.0)
        span = end - start
        scale = max(times) / span if times and span > 0 and max(times) > 0 else 1.0
        return Timeline(engaged or 0.0, start, scale)

    def tlog_time(self, unix_time: float) -> float:
        return (unix_time - self.tlog_start) * self.tlog_scale

    def unix_time(self, run_time: float) -> float:
        return self.tlog_start + run_time / self.tlog_scale


def engaged_time(events: Iterable[dict]) -> float | None:
    """Run time of the ``engaged`` event (mission time 0 of a ``fly``), if any."""
    return next((float(e["t"]) for e in events if e.get("event") == "engaged"), None)
