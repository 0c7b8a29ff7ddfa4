"""Preflight feasibility along a whole reference."""

import numpy as np
import pytest

from gcs.flatness import FlatModel, check_feasibility, forward
from gcs.trajectory import Circle, Hover

G = 9.80665
FM = FlatModel(0.5, (1.5, 1.5), (1.0, 1.0), (np.pi / 4, np.pi / 4), (0.0, np.pi), G)


def test_hover_is_feasible_and_reports_the_static_figures():
    rep = check_feasibility(Hover([0, 0, -2.0]), FM, max_thrust_n=32.0, max_tilt_deg=35.0,
                            min_tension_n=1.0, dt=0.1, duration=2.0)
    assert rep.ok and rep.samples == 21
    T = 0.5 * G / (2 * np.cos(np.pi / 4))
    np.testing.assert_allclose(rep.min_tension_n, T)
    f = np.array([0.0, T * np.sin(np.pi / 4), 1.5 * G + T * np.cos(np.pi / 4)])
    np.testing.assert_allclose(rep.peak_thrust_n, np.linalg.norm(f))
    np.testing.assert_allclose(rep.peak_tilt_deg, np.degrees(np.arctan2(f[1], f[2])))


def test_violations_come_in_time_order_with_their_values():
    ref = Circle(2.0, np.pi / 2)
    rep = check_feasibility(ref, FM, max_thrust_n=[32.0, 19.0], max_tilt_deg=30.0,
                            min_tension_n=3.9, dt=0.05, duration=4.0)
    assert not rep.ok
    times = [v.t for v in rep.violations]
    assert times == sorted(times)
    first = rep.violations[0]
    st = forward(ref.jet(first.t), FM)
    thrust = np.linalg.norm(st.thrust_vectors[:, 0], axis=1)
    if first.quantity == "thrust":
        assert first.value == pytest.approx(thrust[first.vehicle]) and first.value > first.limit
    kinds = {(v.quantity, v.vehicle) for v in rep.violations}
    assert ("thrust", 1) in kinds and ("thrust", 0) not in kinds
    assert ("tilt", 0) in kinds and ("tension", 0) in kinds
    for v in rep.violations:
        if v.quantity == "tension":
            assert v.value < v.limit
        elif v.quantity in ("thrust", "tilt"):
            assert v.value > v.limit


def test_singular_reference_is_a_violation_and_bad_limits_name_the_field():
    class FreeFall:
        duration = 1.0

        def jet(self, t):
            j = np.zeros((6, 3))
            j[2, 2] = G
            return j

    rep = check_feasibility(FreeFall(), FM, max_thrust_n=32, max_tilt_deg=30, min_tension_n=0,
                            dt=0.5, duration=1.0)
    assert [v.quantity for v in rep.violations] == ["singular"] * 3
    with pytest.raises(ValueError, match="max_thrust_n"):
        check_feasibility(Hover([0, 0, 0]), FM, max_thrust_n=[1, 2, 3], max_tilt_deg=30,
                          min_tension_n=0, dt=0.1, duration=1)
    with pytest.raises(ValueError, match="dt"):
        check_feasibility(Hover([0, 0, 0]), FM, max_thrust_n=30, max_tilt_deg=30,
                          min_tension_n=0, dt=0.0, duration=1)
