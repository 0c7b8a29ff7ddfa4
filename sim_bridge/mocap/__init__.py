"""The load as a motion-capture system reports it (ODOMETRY, estimator MOCAP)."""

from .tracker import LoadTracker

__all__ = ["LoadTracker"]
