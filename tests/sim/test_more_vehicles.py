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
    """Four 1.5 m cables whose minimum-norm split gives cable 2 a negative tension
    (-0.06 of the total): with schedule.min_tension_share 0.15 (1.5 N of a 1 kg load's
    9.8 N, well above the monitor's 0.5 N) the split is the constrained minimum (0.68,
    0.21, 0.15, 0.70) and the circle (0.5 rad/s) is flown with every cable taut, the
    vehicles 1.33 m or more apart. The margin is small: started at rest on the moving
    reference of the 0.5 kg paper load, the 0.15 cable dips below 0.5 N within 20 ms
    (the monitor aborts; slack cables are the hybrid model's business)."""
    from gcs.flatness.frame import tension_ratios

    beta = [1.07, 0.45, 1.09, 0.93]
    azimuth = [0.081, 1.375, 2.423, 3.553]
    vehicles = [{"name": f"quad{i + 1}"} for i in range(4)]
    base = mission("three-quad-circle")
    spec = mission("three-quad-circle", duration_s=15.0,
                   initial={"offset": [0.0, 0.0, 0.0]}, trajectory={"omega": 0.5},
                   load={"mass": 1.0},
                   vehicles=[{**base.vehicles[0].model_dump(), "name": v["name"],
                              "cable_length": 1.5} for v in vehicles],
                   schedule={"beta": beta, "azimuth": azimuth, "min_tension_share": 0.15})
    c = tension_ratios(tuple(beta), tuple(azimuth), 0.15)
    assert min(c) == pytest.approx(0.15)
    out = run(spec)
    assert out.result.completed, out.result.abort_reason
    assert out.metrics["final_load_error_m"] < 0.02
    assert out.metrics["min_tension_n"] > 0.5
