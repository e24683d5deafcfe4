"""The path model's spline and its dense sampling (docs/model.md).

A path is the cubic spline through [start, knot_1 … knot_D, goal] at uniform parameters;
the validator checks it at samples no more than ``max_spacing`` apart, a bound it verifies
rather than assumes.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

__all__ = ["dense_samples", "path_parameters", "path_spline"]

# Points of the fine grid per spline interval used to estimate the arc length.
_FINE_PER_INTERVAL = 64
# Target spacing of the first sampling, as a fraction of max_spacing: the arc-length
# estimate is slightly off, and a margin makes refinement rarely necessary.
_FIRST_PASS_FRACTION = 0.9
# Refinement rounds before giving up on reaching max_spacing (never needed in practice:
# each round splits every offending interval into pieces shorter than half the limit).
_MAX_REFINE = 30


def path_parameters(n_control: int) -> NDArray[np.float64]:
    """The uniform spline parameters u_k = k/(D+1), k = 0..D+1, of ``n_control`` = D+2 points."""
    if n_control < 2:
        raise ValueError(f"a path needs at least 2 control points (start, goal), got {n_control}")
    return np.linspace(0.0, 1.0, n_control)


def path_spline(control_points: ArrayLike) -> CubicSpline:
    """The cubic spline of the path model (docs/model.md) through [start, knot_1 … knot_D, goal].

    Parameters
    ----------
    control_points : array_like, shape (D+2, 3)
        Start, knots and goal [m].

    Returns
    -------
    scipy.interpolate.CubicSpline
        Maps u in [0, 1] to (x, y, z) [m]: uniform parameter u_k = k/(D+1), scipy's default
        ('not-a-knot') boundary condition, each coordinate independently.
    """
    cp = np.asarray(control_points, dtype=np.float64)
    if cp.ndim != 2 or cp.shape[1] != 3:
        raise ValueError(f"control points must have shape (D+2, 3), got {cp.shape}")
    if not np.all(np.isfinite(cp)):
        raise ValueError("control points must be finite")
    return CubicSpline(path_parameters(cp.shape[0]), cp, axis=0)


def dense_samples(
    spline: CubicSpline, max_spacing: float = 0.5
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Sample a path so that consecutive samples are at most ``max_spacing`` apart.

    Parameters
    ----------
    spline : CubicSpline
        A path from :func:`path_spline` (or any spline of u in [0, 1] to (x, y, z)).
    max_spacing : float
        Largest allowed distance between consecutive samples [m].

    Returns
    -------
    u : ndarray, shape (N,)
        Increasing parameters, including every control point's u_k.
    points : ndarray, shape (N, 3)
        The samples [m].

    Notes
    -----
    The arc length is estimated on a fine grid (64 points per spline interval); the first
    sampling places ``ceil(L / (0.9 max_spacing))`` samples at equal estimated arc length,
    which is far cheaper than uniform u when the path speeds up and slows down in u. The
    control points' parameters are added so that every knot is checked exactly. The
    achieved spacing is then measured, and any interval still longer than ``max_spacing``
    is split (uniformly in u) until none is: the bound is verified, not assumed.
    """
    if not (math.isfinite(max_spacing) and max_spacing > 0.0):
        raise ValueError(f"max_spacing must be positive, got {max_spacing}")
    knots_u = np.asarray(spline.x, dtype=np.float64)
    u_fine = np.union1d(
        np.linspace(knots_u[0], knots_u[-1], _FINE_PER_INTERVAL * (knots_u.size - 1) + 1),
        knots_u,
    )
    fine = spline(u_fine)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(fine, axis=0), axis=1))])
    length = float(arc[-1])
    if length > 0.0:
        n = max(math.ceil(length / (_FIRST_PASS_FRACTION * max_spacing)), 1)
        # Arc length is non-decreasing in u, so interpolating u over it inverts s(u).
        u = np.interp(np.linspace(0.0, length, n + 1), arc, u_fine)
        u = np.union1d(u, knots_u)
    else:
        u = knots_u.copy()
    points = spline(u)
    for _ in range(_MAX_REFINE):
        gaps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        bad = np.flatnonzero(gaps > max_spacing)
        if bad.size == 0:
            return u, points
        # Split each offending interval into pieces aimed at half the limit.
        pieces = np.ceil(gaps[bad] / (0.5 * max_spacing)).astype(np.int64)
        owner = np.repeat(np.arange(bad.size), pieces - 1)
        first = np.cumsum(pieces - 1) - (pieces - 1)
        j = np.arange(owner.size) - first[owner] + 1
        lo, width = u[bad][owner], (u[bad + 1] - u[bad])[owner]
        u = np.union1d(u, lo + width * j / pieces[owner])
        points = spline(u)
    raise RuntimeError(f"could not sample the path at {max_spacing} m spacing")
