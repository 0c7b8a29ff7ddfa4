"""The horizontal force observer (gcs.control.disturbance) on an exactly integrated
vehicle: d^ follows a constant force as a first-order lag of the set bandwidth, a
turning one with the lag the first-order filter predicts, ignores a vertical
(ground) force, and stays within its bound."""

from __future__ import annotations

import math

import numpy as np

from gcs.control.disturbance import HorizontalForceObserver

M, G, DT = 1.2, 9.81, 0.01


def _tilted(roll: float) -> np.ndarray:
    c, s = math.cos(roll), math.sin(roll)
    return np.array([[[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]])


def _fly(force, seconds: float, hz: float, roll: float = 0.05):
    """Velocity of a vehicle under thrust T (tilted by ``roll``) and ``force(t)`` (N),
    integrated exactly per step (piecewise-constant forces); the observer's estimates."""
    obs = HorizontalForceObserver(np.array([M]), G, hz)
    R = _tilted(roll)
    T = np.array([M * G / math.cos(roll)])
    v = np.zeros((1, 3))
    out = []
    for k in range(int(round(seconds / DT))):
        t = k * DT
        d_hat = obs.update(t, v, R, T).copy()
        out.append((t, d_hat[0], np.asarray(force(t), dtype=float)))
        a = (M * np.array([0.0, 0.0, G]) - T[0] * R[0, :, 2] + force(t)) / M
        v = v + DT * a
    return out


def test_a_constant_force_is_learnt_as_a_first_order_lag() -> None:
    d = np.array([0.6, -0.3, 0.0])
    hz = 1.0
    rows = _fly(lambda _t: d, 3.0, hz)
    L = 2 * math.pi * hz
    for k, (_t, d_hat, _) in enumerate(rows):  # Euler of d^' = L (d - d^), from rest
        expected = d * (1.0 - (1.0 - L * DT) ** k)
        assert np.allclose(d_hat[:2], expected[:2], atol=1e-9)
    assert np.allclose(rows[-1][1], d, atol=1e-3)


def test_a_turning_force_lags_as_the_filter_says() -> None:
    w, hz = 0.5, 2.0
    rows = _fly(lambda t: 0.75 * np.array([math.cos(w * t), math.sin(w * t), 0.0]), 20.0, hz)
    L = 2 * math.pi * hz
    gain = L / math.hypot(L, w)  # |L / (s + L)| at s = j w
    late = [np.linalg.norm(r[1][:2]) for r in rows if r[0] > 10.0]
    assert np.allclose(late, 0.75 * gain, rtol=0.02)


def test_vertical_forces_are_left_to_the_position_loop_and_the_estimate_is_bounded() -> None:
    rows = _fly(lambda _t: np.array([0.0, 0.0, -M * G * 0.8]), 2.0, 1.0)  # the ground's push
    assert all(abs(r[1][2]) == 0.0 for r in rows)
    rows = _fly(lambda _t: np.array([3.0 * M * G, 0.0, 0.0]), 3.0, 1.0)  # beyond any drag
    assert max(np.linalg.norm(r[1]) for r in rows) <= 0.5 * M * G + 1e-9
