"""What a run screen shows, folded from the run's files: one ``RunModel`` per run.

Live runs feed it from followers (``gcs.tui.sources``); replays feed it the same
rows at the replay's pace. Column names are those of ``gcs.runner.recorder``;
a missing column reads as NaN, so a partial or older log still shows.
"""

from __future__ import annotations

import math
import re
from collections import deque
from dataclasses import dataclass, field
from typing import Any

from .tlog_follow import TlogRecord
from .vehicles import VehicleTracker

# Fields that may carry the state-machine phase / the message of an event line.
PHASE_KEYS = ("phase", "state", "to")
MESSAGE_KEYS = ("message", "event", "reason", "detail", "msg")
TIME_KEYS = ("t", "time", "mission_time", "elapsed")
# The time-series columns shown (gcs.runner.recorder names); the rest is not parsed.
_SHOWN_COLUMN = re.compile(
    r"^(t|e_l_[xyz]|e_l_norm|T_\d+|thrust_norm_\d+|tilt_\d+_deg|V_total|age_\d+|uplink_\d+)$")


def shown_column(name: str) -> bool:
    return _SHOWN_COLUMN.match(name) is not None


@dataclass(frozen=True)
class ModelSettings:
    """history: rows kept for the plots. events: event-log lines kept."""

    history: int = 6000
    events: int = 500


@dataclass
class Series:
    t: deque[float]
    values: dict[str, deque[float]] = field(default_factory=dict)


def _short(value: Any, limit: int) -> str:
    text = " ".join(str(value).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def event_text(obj: dict[str, Any], limit: int = 160) -> str:
    """One log line of an events.jsonl object (``gcs.runner.events``: ``{"t", "event",
    ...}``, a phase change ``{"event": "phase", "phase", "previous", "reason"}``),
    tolerant of other shapes."""
    kind = obj.get("event")
    phase = next((obj[k] for k in PHASE_KEYS if isinstance(obj.get(k), str)), None)
    previous = obj.get("previous", obj.get("from"))
    head: list[str] = []
    if kind not in (None, "", "phase"):
        head.append(str(kind))
    if phase is not None:
        head.append(f"{previous} -> {phase}" if previous else f"phase {phase}")
    message = next((obj[k] for k in MESSAGE_KEYS
                    if k != "event" and obj.get(k) not in (None, "")), None)
    if message is not None:
        head.append(str(message))
    skip = {*TIME_KEYS, *PHASE_KEYS, *MESSAGE_KEYS, "previous", "from"}
    rest = ", ".join(f"{k}={v}" for k, v in obj.items() if k not in skip)
    text = ": ".join(head + ([rest] if rest else []))
    return _short(text, limit)


def event_time(obj: dict[str, Any]) -> float | None:
    for key in TIME_KEYS:
        value = obj.get(key)
        if isinstance(value, int | float):
            return float(value)
    return None


class RunModel:
    """Latest values, plot history, phase, events and result of one run."""

    def __init__(self, n: int, duration_s: float, names: list[str], ground_sysid: int,
                 settings: ModelSettings | None = None) -> None:
        s = settings or ModelSettings()
        self.n = n
        self.names = names
        self.duration_s = duration_s
        self.latest: dict[str, float] = {}
        keys = ["e_l_norm"] + [f"T_{i}" for i in range(n)] + [f"thrust_norm_{i}"
                                                             for i in range(n)]
        self.series = Series(deque(maxlen=s.history),
                             {k: deque(maxlen=s.history) for k in keys})
        self.phase = "-"
        self.events: deque[str] = deque(maxlen=s.events)
        self.new_events: list[str] = []
        self.tracker = VehicleTracker(ground_sysid)
        self.last_tlog_time = math.nan
        self.rows = 0
        self.exit_code: int | None = None
        self.metrics: dict[str, Any] | None = None

    # --- input --------------------------------------------------------------------
    def add_row(self, row: dict[str, float]) -> None:
        self.latest = row
        self.rows += 1
        self.series.t.append(row.get("t", math.nan))
        for key, values in self.series.values.items():
            values.append(row.get(key, math.nan))

    def add_event(self, obj: dict[str, Any]) -> None:
        for key in PHASE_KEYS:
            if key in obj and isinstance(obj[key], str):
                self.phase = obj[key]
                break
        t = event_time(obj)
        self.log(event_text(obj), t)

    def add_tlog(self, unix_time: float, msg: object) -> None:
        """A decoded MAVLink message of the flight."""
        self.last_tlog_time = unix_time
        line = self.tracker.feed(unix_time, msg)
        if line:
            self.log(line)

    def add_record(self, rec: TlogRecord) -> None:
        """A tlog record (decoded only if needed)."""
        self.last_tlog_time = rec.unix_time
        line = self.tracker.feed_record(rec)
        if line:
            self.log(line)

    def log(self, text: str, t: float | None = None) -> None:
        line = f"{t:7.2f}  {text}" if t is not None else f"{'':7}  {text}"
        self.events.append(line)
        self.new_events.append(line)

    def take_new_events(self) -> list[str]:
        out, self.new_events = self.new_events, []
        return out

    # --- views --------------------------------------------------------------------
    @property
    def elapsed(self) -> float:
        return self.latest.get("t", 0.0) if self.latest else 0.0

    @property
    def remaining(self) -> float:
        return max(self.duration_s - self.elapsed, 0.0)

    def value(self, key: str) -> float:
        return self.latest.get(key, math.nan)

    def tensions(self) -> list[float]:
        return [self.value(f"T_{i}") for i in range(self.n)]

    def vehicle_rows(self, now: float | None) -> list[dict[str, Any]]:
        """One dict per vehicle: name, link age (s, NaN unknown), mode, armed,
        battery %, thrust %, tilt deg, and what the ground station measured of its
        link (sample age and uplink delay, s; NaN in ``sim``). MAVLink telemetry when
        there is some, else the commanded thrust and tilt of the time series."""
        seen = self.tracker.ordered()
        rows = []
        count = max(self.n, len(seen))
        for i in range(count):
            v = seen[i] if i < len(seen) else None
            name = self.names[i] if i < len(self.names) else f"sys {v.sysid}"
            thrust = v.thrust_pct if v is not None else math.nan
            tilt = v.tilt_deg if v is not None else math.nan
            if math.isnan(thrust):
                thrust = 100.0 * self.value(f"thrust_norm_{i}")
            if math.isnan(tilt):
                tilt = self.value(f"tilt_{i}_deg")
            rows.append({
                "name": name if v is None else f"{name} ({v.sysid})",
                "link": (v.link_age(now) if v is not None and now is not None
                         else math.nan),
                "mode": v.mode if v is not None else "-",
                "armed": v.armed if v is not None else None,
                "battery": v.battery_pct if v is not None else math.nan,
                "thrust": thrust,
                "tilt": tilt,
                "sample_age": self.value(f"age_{i}"),
                "uplink": self.value(f"uplink_{i}"),
            })
        return rows
