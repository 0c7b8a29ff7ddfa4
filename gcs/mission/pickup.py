"""The ``ground_to_ground`` section: a mission that starts and ends with the load on
the ground (docs/controller.md, "Ground to ground").

The vehicles stand around the load, disarmed, their cables slack; they take off to
the points where each cable is straight at its scheduled angle, take the load's
weight in over ``tension_ramp_s`` (the load still on the ground), lift it to the
reference, carry it along the mission's reference for ``duration_s``, set it down
at ``target`` (touching at ``touchdown_speed_mps``), let the tension out over
``release_s`` and land beside it.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from .types import PositiveReal, Real, Section

StandRatio = Annotated[float, Field(gt=0.0, le=0.95, allow_inf_nan=False)]
TouchdownSpeed = Annotated[float, Field(gt=0.0, le=0.3, allow_inf_nan=False)]


class GroundToGroundSpec(Section):
    # x, y (NED, m) where the load is set down; None: below the reference's end
    target: tuple[Real, Real] | None = None
    # each vehicle stands (and lands) this fraction of its cable length from the load,
    # on its cable's side
    stand_ratio: StandRatio = 0.7
    climb_speed_mps: PositiveReal = 0.6  # peak speed of take-off and landing
    takeoff_s: PositiveReal = 4.0  # at least; longer where climb_speed_mps needs it
    tension_ramp_s: PositiveReal = 3.0
    lift_speed_mps: PositiveReal = 0.5  # peak speed of the lift and set-down segments
    lift_s: PositiveReal = 4.0  # at least
    setdown_s: PositiveReal = 5.0  # at least
    touchdown_speed_mps: TouchdownSpeed = 0.15
    release_s: PositiveReal = 2.0
    land_s: PositiveReal = 4.0  # at least
    # each vehicle stands at its planned point when it boots: its position estimate is
    # anchored there (a GPS-fed EKF puts its origin at its first fix, each its own);
    # false when every vehicle already reports in the mission's frame (motion capture)
    anchor_origins: bool = True
    # the vehicles' own position loop while they fly without the load's
    vehicle_k_x: PositiveReal = 4.0
    vehicle_k_v: PositiveReal = 3.0
