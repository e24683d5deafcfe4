"""Arc length along polylines and points at distances along them (auvfleet._polyline),
which the terrain routes, the mission's routes and its re-plans resample by."""

from __future__ import annotations

import numpy as np

from auvfleet._polyline import arc_length, points_at


def test_arc_length_of_a_bent_line_in_3d_and_2d():
    # 3-4-5 triangle legs, then 12 up: 0, 5, 17.
    line = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.0], [3.0, 4.0, 12.0]])
    np.testing.assert_allclose(arc_length(line), [0.0, 5.0, 17.0])
    np.testing.assert_allclose(arc_length(line[:, :2]), [0.0, 5.0, 5.0])
    assert arc_length(line[:1]).tolist() == [0.0]


def test_points_at_distances_interpolate_each_leg_and_clamp_to_the_ends():
    line = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.0], [3.0, 4.0, 12.0]])
    arc = arc_length(line)
    got = points_at(line, arc, [-1.0, 0.0, 2.5, 5.0, 11.0, 17.0, 30.0])
    want = [
        [0.0, 0.0, 0.0],  # before the start: the start
        [0.0, 0.0, 0.0],
        [1.5, 2.0, 0.0],  # half-way along the first leg
        [3.0, 4.0, 0.0],
        [3.0, 4.0, 6.0],  # half-way up the second
        [3.0, 4.0, 12.0],
        [3.0, 4.0, 12.0],  # beyond the end: the end
    ]
    np.testing.assert_allclose(got, want)
    assert points_at(line[:, :2], arc_length(line[:, :2]), [2.5]).shape == (1, 2)
