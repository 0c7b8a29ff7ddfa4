"""The paper circle in a 5 m/s wind with drag on every body (mission_configs/
paper-circle-wind.yaml), flown in closed loop against the simulator: the drag observer
(gcs.control.disturbance) and the load-mass estimate against the PD alone, with and
without gusts, and what the observer costs where there is no wind (docs/reliability.md)."""

from __future__ import annotations

import numpy as np
from sim_helpers import mission, run

STEADY = {"std_mps": 0.0, "time_constant_s": 6.0, "vertical_ratio": 0.5}


def _gains(name: str, **changes: float) -> dict:
    return {**mission(name).controller.gains.model_dump(), **changes}


def _final(spec) -> float:
    out = run(spec)
    assert out.result.completed, out.result.abort_reason
    return float(out.metrics["final_load_error_m"])


def _wind(gusts: dict | None = None, **gains: float):
    sim = mission("paper-circle-wind").simulation.model_dump()
    if gusts is not None:
        sim["gusts"] = gusts
    return mission("paper-circle-wind", simulation=sim,
                   controller={"gains": _gains("paper-circle-wind", **gains)})


def test_a_steady_wind_leaves_no_error_with_the_drag_observer() -> None:
    """2 N of drag turning with the circle: the PD alone ends 0.85 m off; with the
    observer and the mass estimate the final error is under the issue's 2 cm."""
    assert _final(_wind(STEADY)) < 0.02
    assert _final(_wind(STEADY, disturbance_observer_hz=0.0)) > 0.5


def test_gusts_are_rejected_tenfold_but_not_to_two_centimetres() -> None:
    """The shipped mission (1 m/s gusts, 6 s correlation): 6 cm against 94 cm without
    the observer; the issue's 2 cm is not met (docs/reliability.md says why)."""
    on = _final(_wind())
    off = _final(_wind(disturbance_observer_hz=0.0))
    assert on < 0.08
    assert off > 10.0 * on


def test_the_observer_costs_the_windless_circle_under_a_millimetre() -> None:
    base = mission("paper-circle")
    with_obs = mission("paper-circle", controller={"gains": _gains(
        "paper-circle", disturbance_observer_hz=1.0, load_mass_time_constant_s=1.0)})
    a, b = _final(base), _final(with_obs)
    assert b < 0.01
    assert abs(a - b) < 0.001


def test_an_unknown_load_mass_with_the_observer_on_is_still_learned() -> None:
    """A load 30 % heavier than believed with both estimates on: the final error is
    under a centimetre (the start's transient takes 4 s longer to settle than with the
    mass estimate alone: docs/reliability.md)."""
    spec = mission("paper-circle", duration_s=25.0, controller={
        "load_mass_estimate": 0.5 / 1.3,
        "gains": _gains("paper-circle", disturbance_observer_hz=1.0,
                        load_mass_time_constant_s=1.0)})
    out = run(spec)
    assert out.result.completed, out.result.abort_reason
    t = out.recorder.column("t")
    assert float(np.max(out.recorder.column("e_l_norm")[t >= 16.0])) < 0.011
