"""Arc length along polylines, and points at given distances along them.

Below every layer of the package (random scenes, the planner's terrain routes, the
mission's routes and re-plans all resample polylines by arc length), so it imports
nothing of auvfleet's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["arc_length", "points_at"]


def arc_length(points: ArrayLike) -> NDArray:
    """(K,) distance [m] along the polyline ``points`` (K, D) to each of its vertices,
    0 at the first."""
    points = np.asarray(points, dtype=np.float64)
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])


def points_at(points: ArrayLike, arc: NDArray, s: ArrayLike) -> NDArray:
    """(n, D): the points of the polyline ``points`` (K, D) at distances ``s`` (n,) [m]
    along it (``arc``: its :func:`arc_length`), clamped to its ends."""
    points = np.asarray(points, dtype=np.float64)
    s = np.asarray(s, dtype=np.float64)
    return np.stack([np.interp(s, arc, points[:, k]) for k in range(points.shape[1])], axis=-1)
