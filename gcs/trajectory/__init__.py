"""Load reference trajectories x_ld(t) with analytic derivatives up to the 5th.

``make_trajectory(kind, **params)`` with kind in ``hover``, ``circle``, ``helix``,
``figure-eight``, ``waypoints``; or the classes directly. ``jet(t)`` -> (6, 3).
"""

from __future__ import annotations

from typing import Any

from .base import JET_ORDER, Trajectory, YawReference
from .shapes import Circle, FigureEight, Helix, Hover
from .waypoints import Waypoints

_KINDS: dict[str, type] = {
    "hover": Hover,
    "circle": Circle,
    "helix": Helix,
    "figure-eight": FigureEight,
    "waypoints": Waypoints,
}


def make_trajectory(kind: str, **params: Any) -> Trajectory:
    """Build a reference by name; bad names or parameters raise one ValueError line."""
    try:
        cls = _KINDS[kind]
    except KeyError:
        raise ValueError(f"trajectory.kind: expected one of {sorted(_KINDS)}, got {kind!r}") \
            from None
    try:
        return cls(**params)
    except TypeError as exc:
        raise ValueError(f"trajectory ({kind}): {exc}") from None


__all__ = ["JET_ORDER", "Circle", "FigureEight", "Helix", "Hover", "Trajectory", "Waypoints",
           "YawReference", "make_trajectory"]
