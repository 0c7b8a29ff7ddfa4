"""Analytic derivatives of the load references against finite differences."""

import numpy as np
import pytest

from gcs.trajectory import Circle, FigureEight, Helix, Hover, Waypoints, make_trajectory

REFS = {
    "hover": Hover([1.0, -2.0, -3.0]),
    "circle": Circle(2.0, np.pi / 2),
    "helix": Helix(2.0, np.pi / 2, 0.5, 1.3, center=[0.0, 0.0, -2.0]),
    "figure-eight": FigureEight(3.0, 2.0, 0.7),
    "waypoints": Waypoints([[0, 0, -1], [2, 1, -2], [2, 3, -1.5], [0, 0, -1]], [0, 3, 5, 9]),
}


@pytest.mark.parametrize("name", sorted(REFS))
@pytest.mark.parametrize("t", [0.37, 1.9, 4.2, 6.6])
def test_each_derivative_is_the_central_difference_of_the_previous(name, t):
    ref = REFS[name]
    h = 1e-4
    jp, jm, j0 = ref.jet(t + h), ref.jet(t - h), ref.jet(t)
    assert j0.shape == (6, 3)
    for k in range(1, 6):
        fd = (jp[k - 1] - jm[k - 1]) / (2 * h)
        scale = max(1.0, np.abs(j0[k]).max())
        np.testing.assert_allclose(j0[k], fd, atol=1e-5 * scale, err_msg=f"order {k}")


def test_circle_is_the_papers_circle():
    ref = Circle(2.0, np.pi / 2)
    for t in (0.0, 0.5, 1.0, 3.3):
        np.testing.assert_allclose(ref.jet(t)[0], [2 * np.sin(np.pi / 2 * t),
                                                   2 * np.cos(np.pi / 2 * t), 0.0], atol=1e-12)


def test_waypoints_are_c5_at_the_knots_and_stop_there():
    ref = REFS["waypoints"]
    for tk, p in zip(ref.times[1:-1], ref.points[1:-1], strict=True):
        before, after = ref.jet(tk - 1e-9), ref.jet(tk + 1e-9)
        np.testing.assert_allclose(before[0], p, atol=1e-8)
        np.testing.assert_allclose(after[0], p, atol=1e-8)
        np.testing.assert_allclose(before[1:], 0.0, atol=1e-4)
        np.testing.assert_allclose(after[1:], 0.0, atol=1e-4)
    np.testing.assert_allclose(ref.jet(100.0)[0], ref.points[-1])
    assert ref.duration == 9.0


def test_make_trajectory_by_name_and_bad_input():
    assert isinstance(make_trajectory("circle", radius=2.0, angular_rate=1.0), Circle)
    with pytest.raises(ValueError, match="trajectory.kind"):
        make_trajectory("spiral")
    with pytest.raises(ValueError, match="radius"):
        make_trajectory("circle", radius=-1.0, angular_rate=1.0)
    with pytest.raises(ValueError, match="circle"):
        make_trajectory("circle", radius=1.0)
    with pytest.raises(ValueError, match="times"):
        Waypoints([[0, 0, 0], [1, 1, 1]], [0.0, 0.0])
