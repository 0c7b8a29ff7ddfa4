"""n > 2 (the paper's section 5.3): three vehicles on the paper's circle."""

from __future__ import annotations

from sim_helpers import mission, run


def test_three_vehicles_track_the_circle() -> None:
    out = run(mission("three-quad-circle", duration_s=15.0))
    assert out.result.completed, out.result.abort_reason
    assert out.metrics["final_load_error_m"] < 0.01
    assert out.metrics["min_tension_n"] > 0.5
    assert out.metrics["max_thrust_n"] <= 32.0
