"""Clocks for the runners: the link's clock objects, the one place wall time is read
(logic takes a clock object and never calls ``time`` itself)."""

from gcs.link.clock import Clock, ManualClock, WallClock

__all__ = ["Clock", "ManualClock", "WallClock"]
