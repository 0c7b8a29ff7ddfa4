"""n > 2 (the paper's section 5.3): three vehicles on the paper's circle."""

from __future__ import annotations

import pytest
from sim_helpers import mission, run


def test_three_vehicles_track_the_circle() -> None:
    out = run(mission("three-quad-circle", duration_s=15.0))
    assert out.result.completed, out.result.abort_reason
    assert out.metrics["final_load_error_m"] < 0.01
    assert out.metrics["min_tension_n"] > 0.5
    assert out.metrics["max_thrust_n"] <= 32.0


def test_four_vehicles_on_a_schedule_the_minimum_norm_split_would_slacken() -> None:
    """Four cables whose minimum-norm split gives cable 2 a negative tension (-0.04 of
    the total): with schedule.min_tension_share 0.15 (0.74 N of the load's 4.9 N, above
    the monitor's 0.5 N) the split is the constrained minimum (0.65, 0.15, 0.16, 0.71)
    and the circle is flown with every cable taut. Started on the reference: from the
    paper's 4 m offset the start-up transient slackens the 0.15 cable within 30 ms
    (the monitor aborts; slack cables are the hybrid model's business)."""
    from gcs.flatness.frame import tension_ratios

    beta = [0.97, 0.98, 0.33, 0.97]
    azimuth = [2.147, 3.237, 4.427, 5.548]
    vehicles = [{"name": f"quad{i + 1}", "airframe": "x500", "cable_length": 1.0, "yaw": 0.0}
                for i in range(4)]
    base = mission("three-quad-circle")
    spec = mission("three-quad-circle", duration_s=15.0,
                   initial={"offset": [0.0, 0.0, 0.0]},
                   vehicles=[{**base.vehicles[0].model_dump(), "name": v["name"]}
                             for v in vehicles],
                   schedule={"beta": beta, "azimuth": azimuth, "min_tension_share": 0.15})
    c = tension_ratios(tuple(beta), tuple(azimuth), 0.15)
    assert min(c) == pytest.approx(0.15)
    out = run(spec)
    assert out.result.completed, out.result.abort_reason
    assert out.metrics["final_load_error_m"] < 0.02
    assert out.metrics["min_tension_n"] > 0.5
