"""The vehicles' velocity made consistent with their position estimate
(gcs.control.filters.PositionConsistentVelocity): no lag where the two agree, the
position's derivative where the velocity is biased, the velocity's own detail above
the crossover."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.control.filters import PositionConsistentVelocity

H = 0.01


def _circle(t: float) -> tuple[np.ndarray, np.ndarray]:
    w, r = 0.5, 1.5
    x = r * np.array([[np.sin(w * t), np.cos(w * t), -2.0]])
    v = r * w * np.array([[np.cos(w * t), -np.sin(w * t), 0.0]])
    return x, v


def test_a_velocity_that_is_the_positions_derivative_comes_out_unchanged() -> None:
    f = PositionConsistentVelocity(0.3)
    worst = 0.0
    for k in range(1000):
        x, v = _circle(k * H)
        worst = max(worst, float(np.abs(f.update(k * H, x, v) - v).max()))
    assert worst < 2e-3  # the discretisation's, against a 0.75 m/s velocity


def test_a_velocity_bias_is_replaced_by_the_positions_derivative() -> None:
    """An EKF-like error: the velocity off by 0.15 m/s while the position is right."""
    f = PositionConsistentVelocity(0.3)
    bias = np.array([[0.15, -0.1, 0.05]])
    for k in range(500):
        x, v = _circle(k * H)
        out = f.update(k * H, x, v + bias)
    assert out == pytest.approx(v, abs=3e-3)


def test_fast_velocity_detail_passes_and_a_gap_restarts() -> None:
    f = PositionConsistentVelocity(0.3)
    x = np.zeros((1, 3))
    for k in range(100):
        f.update(k * H, x, np.zeros((1, 3)))
    kick = np.array([[0.2, 0.0, 0.0]])  # a velocity step the position has not seen yet
    assert f.update(1.0, x, kick) == pytest.approx(kick, abs=0.01)
    out = f.update(2.0, x + 5.0, np.zeros((1, 3)))  # 1 s gap: the jump is not a velocity
    assert not out.any()
    f.update(2.01, np.full((1, 3), np.nan), np.zeros((1, 3)))  # a sample that was not there
    back = f.update(2.02, x, kick)  # ...does not poison the filter
    assert np.all(np.isfinite(back)) and back == pytest.approx(kick)
    with pytest.raises(ValueError, match="velocity_from_position_s"):
        PositionConsistentVelocity(0.0)
