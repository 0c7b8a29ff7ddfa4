"""PX4 SIH's vehicle (1 kg, 1 N s/m of drag, mission_configs/px4-sitl-quad.yaml) flown by
the free-flying law in closed loop against the simulator: the drag observer on each
vehicle (gcs.control.disturbance) against the PD alone, from the ground."""

from __future__ import annotations

from sim_helpers import mission, run


def _mean(observer_hz: float) -> float:
    spec = mission("px4-sitl-quad")
    gains = {**spec.controller.gains.model_dump(), "disturbance_observer_hz": observer_hz}
    out = run(mission("px4-sitl-quad", controller={"gains": gains}))
    assert out.result.completed, out.result.abort_reason
    return float(out.metrics["mean_load_error_m"])


def test_the_drag_observer_takes_out_sih_drag() -> None:
    """0.75 m/s around the circle against 1 N s/m: the PD alone lags 0.3 m behind; the
    observer with its force in the prediction leaves under a centimetre."""
    assert _mean(1.0) < 0.01
    assert _mean(0.0) > 0.2
