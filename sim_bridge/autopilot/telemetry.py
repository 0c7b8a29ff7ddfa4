"""Telemetry streams: PX4's default rates per link mode and the scheduler.

Rates are those of ``mavlink_main.cpp`` (``configure_streams_to_default``) for
the ``onboard`` link PX4 SITL uses towards 14540+i, and a reduced ``normal``
set for the GCS link (18570+i -> 14550). SET_MESSAGE_INTERVAL changes them per
link; HEARTBEAT stays at 1 Hz.
"""

from __future__ import annotations

from collections.abc import Mapping

from .mavlink_io import mavlink

M = mavlink
HEARTBEAT_ID = M.MAVLINK_MSG_ID_HEARTBEAT

# name -> Hz; names are pymavlink message names
ONBOARD_RATES: dict[str, float] = {
    "HEARTBEAT": 1.0,
    "ATTITUDE": 100.0,
    "ATTITUDE_QUATERNION": 50.0,
    "HIGHRES_IMU": 50.0,
    "GLOBAL_POSITION_INT": 50.0,
    "LOCAL_POSITION_NED": 30.0,
    "ODOMETRY": 30.0,
    "TIMESYNC": 10.0,
    "ATTITUDE_TARGET": 10.0,
    "SYS_STATUS": 5.0,
    "EXTENDED_SYS_STATE": 5.0,
    "SYSTEM_TIME": 1.0,
    "BATTERY_STATUS": 0.5,
    "HOME_POSITION": 0.5,
}

NORMAL_RATES: dict[str, float] = {
    "HEARTBEAT": 1.0,
    "ATTITUDE": 15.0,
    "ATTITUDE_QUATERNION": 10.0,
    "GLOBAL_POSITION_INT": 5.0,
    "LOCAL_POSITION_NED": 1.0,
    "SYS_STATUS": 1.0,
    "EXTENDED_SYS_STATE": 1.0,
    "SYSTEM_TIME": 1.0,
    "BATTERY_STATUS": 0.5,
    "HOME_POSITION": 0.5,
}

# messages a REQUEST_MESSAGE / SET_MESSAGE_INTERVAL may name (besides AUTOPILOT_VERSION)
STREAMABLE: dict[int, str] = {
    getattr(M, f"MAVLINK_MSG_ID_{name}"): name for name in ONBOARD_RATES
}


def interval_us(rate_hz: float) -> int:
    return int(round(1e6 / rate_hz)) if rate_hz > 0 else -1


class StreamSchedule:
    """When each stream of one link is next due, in integer microseconds of boot time.

    A stream that falls behind (a stalled loop) skips ahead instead of bursting.
    """

    def __init__(self, rates: Mapping[str, float], start_us: int = 0) -> None:
        self.defaults = {name: interval_us(hz) for name, hz in rates.items()}
        self.intervals: dict[str, int] = dict(self.defaults)
        self.next_due: dict[str, int] = {n: start_us for n, i in self.intervals.items() if i > 0}
        self._earliest: int | None = min(self.next_due.values()) if self.next_due else None

    def _refresh(self) -> None:
        self._earliest = min(self.next_due.values()) if self.next_due else None

    def set_interval(self, name: str, interval: int, now_us: int) -> None:
        """MAVLink semantics: -1 stop, 0 default, > 0 microseconds."""
        if interval == 0:
            interval = self.defaults.get(name, -1)
        self.intervals[name] = interval
        if interval > 0:
            self.next_due[name] = now_us
        else:
            self.next_due.pop(name, None)
        self._refresh()

    def interval_of(self, name: str) -> int:
        """-1 stopped, else the interval in microseconds (0 if never streamed)."""
        return self.intervals.get(name, 0)

    def earliest(self) -> int | None:
        return self._earliest

    def pop_due(self, now_us: int) -> list[str]:
        if self._earliest is None or self._earliest > now_us:
            return []
        due = []
        for name, t in self.next_due.items():
            if t <= now_us:
                due.append(name)
                step = self.intervals[name]
                t += step
                if t <= now_us:  # fell behind: resynchronize, do not burst
                    t = now_us + step
                self.next_due[name] = t
        self._refresh()
        return due
