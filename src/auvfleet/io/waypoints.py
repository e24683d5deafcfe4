"""Waypoints for the vehicle files: the thinning of a sampled path, and the number formats
the GeoJSON, QGroundControl and MOOS-IvP writers share.

A planned path is sampled densely (one point every few metres); a vehicle wants a few
waypoints. :func:`thin_waypoints` keeps the samples a 3-D Ramer–Douglas–Peucker pass
needs so that every sample lies within ``tolerance`` metres (default 1 m) of the
straight legs between the kept ones; the first and last samples are always kept. The
QGroundControl and MOOS-IvP files carry these waypoints; the GeoJSON carries the full
sampled path.

All writers take local ENU points (N, 3) [m] (x east, y north, z up; depth =
z_surface − z).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auvfleet.scenario.geo import GeoFrame

__all__ = [
    "DEG_DECIMALS",
    "M_DECIMALS",
    "SURFACE_SLACK",
    "as_points",
    "checked_speed",
    "checked_surface",
    "polyline_length",
    "round_deg",
    "round_m",
    "thin_waypoints",
]

#: Decimals of degrees (1e-8° ≈ 1 mm) and of metres in the JSON files.
DEG_DECIMALS = 8
M_DECIMALS = 3

# A waypoint higher above the surface than rounding explains is refused by ArduSub.
SURFACE_SLACK = 0.005  # [m]


def thin_waypoints(points: ArrayLike, tolerance: float = 1.0) -> NDArray[np.intp]:
    """Indices of the samples a 3-D Ramer–Douglas–Peucker pass keeps.

    Parameters
    ----------
    points : array_like, shape (S, 3)
        The sampled path [m].
    tolerance : float
        Largest distance [m] allowed between a dropped sample and the polyline through
        the kept samples (distance to the leg, a segment, in 3-D). 0 keeps every sample
        off the straight line between its kept neighbours.

    Returns
    -------
    ndarray of int, shape (K,)
        Increasing indices into ``points``; the first (0) and last (S − 1) always, so
        K = 1 for S = 1 and K = 2 for S = 2.

    Notes
    -----
    Iterative (an explicit stack of index ranges, no recursion limit on long paths). A
    range is accepted when every sample inside lies within ``tolerance`` of its chord,
    otherwise it is split at the farthest sample, so the guarantee holds for every sample.
    Repeated samples are fine: a chord between coincident ends measures the distance to
    that point. Worst case O(S²) distance evaluations, typically O(S log S).
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (S, 3), not {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points must be finite")
    tolerance = float(tolerance)
    if not tolerance >= 0.0:
        raise ValueError(f"tolerance must be >= 0, not {tolerance}")
    n = len(p)
    if n == 0:
        raise ValueError("points must hold at least one sample")
    if n <= 2:
        return np.arange(n, dtype=np.intp)

    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    tol2 = tolerance * tolerance
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        d2 = _segment_dist2(p[i + 1 : j], p[i], p[j])
        k = int(np.argmax(d2))
        if d2[k] > tol2:
            k += i + 1
            keep[k] = True
            stack.append((i, k))
            stack.append((k, j))
    return np.flatnonzero(keep).astype(np.intp)


def _segment_dist2(q: NDArray, a: NDArray, b: NDArray) -> NDArray:
    """Squared distances [m²] of points ``q`` (M, 3) to the segment a–b."""
    d = b - a
    length2 = float(d @ d)
    rel = q - a
    if length2 == 0.0:
        # Coincident ends: the distance to the point.
        return np.einsum("ij,ij->i", rel, rel)
    t = np.clip(rel @ d / length2, 0.0, 1.0)
    off = rel - t[:, None] * d
    return np.einsum("ij,ij->i", off, off)


def polyline_length(points: ArrayLike) -> float:
    """3-D length [m] of the polyline through ``points`` (N, 3)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def as_points(points: ArrayLike, what: str) -> NDArray[np.float64]:
    """``points`` as a finite float array (N >= 1, 3), or a ValueError naming ``what``."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) == 0:
        raise ValueError(f"{what} must have shape (N >= 1, 3), not {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{what} must be finite")
    return p


def round_deg(value: float) -> float:
    return round(float(value), DEG_DECIMALS) + 0.0


def round_m(value: float) -> float:
    # + 0.0 turns -0.0 into 0.0 (a depth of 0 written as altitude "-0.0" looks wrong).
    return round(float(value), M_DECIMALS) + 0.0


def checked_speed(speed: float) -> float:
    speed = float(speed)
    if not (math.isfinite(speed) and speed > 0.0):
        raise ValueError(f"speed must be a positive number of m/s, not {speed}")
    return speed


def checked_surface(frame: GeoFrame | None, z_surface: float) -> float:
    z_surface = float(z_surface)
    if not math.isfinite(z_surface):
        raise ValueError(f"z_surface must be finite, not {z_surface}")
    if frame is not None and not math.isclose(z_surface, float(frame.z_surface), abs_tol=1e-9):
        raise ValueError(f"z_surface {z_surface} differs from the frame's {frame.z_surface}")
    return z_surface
