"""Gusts (sim_bridge.physics.wind): the statistics the model promises, whatever the
update step, and the plant blowing them on top of the mean wind."""

from __future__ import annotations

import numpy as np
import pytest

from sim_bridge.physics.wind import GustParams, Gusts


@pytest.mark.parametrize("dt", [0.005, 0.02, 0.1])
def test_gusts_have_the_stated_deviation_and_correlation_time_at_any_step(dt) -> None:
    p = GustParams(std_mps=1.5, time_constant_s=2.0, vertical_ratio=0.5, seed=4)
    g = Gusts(p)
    n = int(3000.0 / dt)
    xs = np.empty((n, 3))
    for k in range(n):
        xs[k] = g.advance(dt)
    std = xs.std(axis=0)
    assert std[:2] == pytest.approx([1.5, 1.5], rel=0.06)
    assert std[2] == pytest.approx(0.75, rel=0.06)
    lag = int(round(p.time_constant_s / dt))  # autocorrelation at one tau: 1/e
    x = xs[:, 0] - xs[:, 0].mean()
    rho = float(x[:-lag] @ x[lag:]) / float(x @ x)
    assert rho == pytest.approx(np.exp(-1.0), abs=0.06)


def test_gusts_are_seeded_and_off_by_default() -> None:
    a = [Gusts(GustParams(std_mps=1.0, seed=3)).advance(0.01) for _ in range(2)]
    assert np.array_equal(a[0], a[1])
    assert not GustParams().active
    with pytest.raises(ValueError, match="time_constant_s"):
        GustParams(std_mps=1.0, time_constant_s=0.0)


def test_the_plant_blows_the_gusts_on_top_of_the_mean_wind() -> None:
    """A mission's wind and gusts reach the compiled plant: a new wind each advance
    (a control step), around the mean, the same on a second run."""
    from pathlib import Path

    from gcs.app import sim_views
    from gcs.mission import load_mission
    from sim_bridge.physics.params import S_WIND
    from sim_bridge.plant import Plant

    root = Path(__file__).resolve().parents[2]
    spec = load_mission(root / "mission_configs" / "free-flying-quad.yaml")
    sim = spec.simulation.model_copy(update={
        "wind_velocity": (5.0, 0.0, 0.0),
        "gusts": spec.simulation.gusts.model_copy(update={"std_mps": 1.0})})
    spec = spec.model_copy(update={"simulation": sim})

    def winds() -> np.ndarray:
        physics = sim_views.physics_params(spec)
        plant = Plant(physics, list(sim_views.rate_loop_params(spec)),
                      sim_views.initial_state(spec, physics))
        out = []
        for _ in range(200):  # 2 s of 10 ms control steps, standing on the ground
            plant.advance(10)
            out.append(plant.sim._scal[S_WIND].copy())
        return np.array(out)

    a = winds()
    assert len({tuple(w) for w in a}) == len(a)
    assert np.all(np.abs(a[:, 0] - 5.0) < 5.0) and abs(a[:, 0].mean() - 5.0) < 1.5
    assert np.array_equal(a, winds())
