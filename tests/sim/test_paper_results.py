"""The paper's results, reproduced in-process (docs/reproduction.md has the table)."""

from __future__ import annotations

import numpy as np
import pytest
from sim_helpers import mission, run

from gcs.mission.preflight import preflight
from gcs.runner.metrics import METRIC_KEYS


def _at(outcome, name: str, t: float) -> float:
    times = outcome.recorder.column("t")
    return float(outcome.recorder.column(name)[np.searchsorted(times, t)])


def test_ideal_thrust_circle_converges_like_fig3() -> None:
    """Fig. 3: inner loop neglected; error below 1 cm and V down >= 6 decades by 12 s."""
    out = run(mission("paper-circle-ideal-thrust", duration_s=12.5))
    assert out.result.completed, out.result.abort_reason
    assert _at(out, "e_l_norm", 12.0) < 0.01
    V = out.recorder.column("V_total")
    assert _at(out, "V_total", 12.0) <= 1e-6 * V[0]


def test_full_controller_circle_like_fig4(cooperative_circle) -> None:
    """Fig. 4: inner loop through the emulated PX4 rate loop and motors."""
    m = cooperative_circle.metrics
    assert cooperative_circle.result.completed, cooperative_circle.result.abort_reason
    assert m["final_load_error_m"] < 0.01
    assert m["min_tension_n"] > 0.5  # taut throughout (and above the mission's floor)
    assert m["max_thrust_n"] <= 32.0  # within 4 x 8 N throughout
    assert m["convergence_time_s"] is not None and m["convergence_time_s"] < 10.0
    assert set(METRIC_KEYS) <= set(m)


def test_free_flying_baseline_is_at_least_4x_worse(cooperative_circle) -> None:
    """Fig. 5's comparison on the same reference: mean error >= 4 x the cooperative one."""
    free = run(mission("paper-circle-free-flying"))
    assert free.result.completed, free.result.abort_reason
    assert free.metrics["mean_load_error_m"] >= 4 * cooperative_circle.metrics["mean_load_error_m"]


def test_helix_cooperative_vs_free_flying() -> None:
    coop = run(mission("paper-helix", duration_s=20.0))
    free = run(mission("paper-helix-free-flying", duration_s=20.0))
    assert coop.result.completed and free.result.completed
    assert coop.metrics["final_load_error_m"] < 0.01
    assert free.metrics["mean_load_error_m"] >= 4 * coop.metrics["mean_load_error_m"]


def test_convergence_from_50_random_offsets() -> None:
    """Offsets uniform in the 1 m ball (ideal-thrust variant, 6 s each to stay fast).

    The load starts at rest while the reference moves at A w = 3.1 m/s, so the
    velocity error dominates the start whatever the offset. The tilt limit is
    lifted: with the inner loop neglected the attitude jumps to the first command."""
    rng = np.random.default_rng(20190601)
    worst = 0.0
    for _ in range(50):
        d = rng.normal(size=3)
        offset = d / np.linalg.norm(d) * rng.uniform() ** (1 / 3)
        # instant attitude: the first command may tilt past the 60 deg flight limit
        out = run(mission("paper-circle-ideal-thrust", duration_s=6.0,
                          initial={"offset": tuple(float(v) for v in offset)},
                          safety={"max_tilt_deg": 85.0}))
        assert out.result.completed, (offset, out.result.abort_reason)
        err = out.recorder.column("e_l_norm")
        t = out.recorder.column("t")
        assert np.all(err[t >= 5.0] < 0.05), offset  # converged (the 5 cm criterion)
        worst = max(worst, float(err[-1]))
    assert worst < 0.03


@pytest.mark.parametrize("scale", [0.8, 1.2])
def test_load_mass_misestimated_by_20_percent(scale: float) -> None:
    spec = mission("paper-circle", duration_s=15.0,
                   controller={"load_mass_estimate": 0.5 * scale})
    out = run(spec)
    assert out.result.completed, out.result.abort_reason
    err = out.recorder.column("e_l_norm")
    t = out.recorder.column("t")
    assert np.max(err[t >= 10.0]) < 0.1  # bounded (a steady offset, no divergence)
    assert out.metrics["min_tension_n"] > 0.0


def test_settled_run_matches_the_flat_prediction(cooperative_circle) -> None:
    """Preflight (flatness, controller side) and the plant (simulator side) are written
    independently: once converged, the simulated thrusts and tensions are the nominal."""
    report = preflight(mission("paper-circle"))
    rec = cooperative_circle.recorder
    settled = rec.column("t") >= 15.0
    thrust = np.concatenate([rec.column(f"thrust_{i}")[settled] for i in range(2)])
    tension = np.concatenate([rec.column(f"T_{i}")[settled] for i in range(2)])
    assert thrust.max() == pytest.approx(report.peak_thrust_n, rel=0.02)
    assert tension.min() == pytest.approx(report.min_tension_n, rel=0.02)


def _vehicle_error(outcome, i: int) -> np.ndarray:
    rec = outcome.recorder
    return np.column_stack([rec.column(f"x_Q_{i}_{a}") - rec.column(f"x_Qd_{i}_{a}")
                            for a in "xyz"])


def test_vehicles_follow_their_nominal_references(cooperative_circle) -> None:
    """Fig. 6: the cable configuration the flat outputs specify is kept."""
    settled = cooperative_circle.recorder.column("t") >= 15.0
    for i in range(2):
        err = np.linalg.norm(_vehicle_error(cooperative_circle, i)[settled], axis=1)
        assert err.max() < 0.03


def test_free_flying_vehicles_oscillate_like_fig5b() -> None:
    """Fig. 5b: undamped oscillation, the z error about zero (weight feed-forward)."""
    free = run(mission("paper-circle-free-flying", duration_s=20.0))
    settled = free.recorder.column("t") >= 10.0
    z = _vehicle_error(free, 1)[settled, 2]
    assert abs(z.mean()) < 0.25 * (z.max() - z.min())
    assert z.max() - z.min() > 0.1


@pytest.mark.parametrize("option", [{"r_star_derivative": "filtered"},
                                    {"inner_loop_law": "backstepping"}],
                         ids=["paper-filter", "backstepping"])
def test_controller_options_reach_the_controller(option, cooperative_circle) -> None:
    out = run(mission("paper-circle", duration_s=12.0, controller=option))
    assert out.result.completed, out.result.abort_reason
    err = out.recorder.column("e_l_norm")
    assert err[-1] < 0.01
    default = cooperative_circle.recorder.column("e_l_norm")[: len(err)]
    assert np.max(np.abs(err - default)) > 1e-4  # a different law ran
