"""Timing of a sampled path in the current: ground speed and the forward sweep (docs/model.md)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["PathTiming", "ground_speed", "path_timing"]

# Fixed-point iterations of the timing sweep, and its tolerance relative to the time scale.
_MAX_TIMING_ITER = 100
_TIMING_RTOL = 1e-10


def ground_speed(current: ArrayLike, tangent: ArrayLike, speed: float | ArrayLike) -> NDArray:
    """Ground speed along a unit tangent for a vehicle at ``speed`` through the water.

    Parameters
    ----------
    current : array_like, shape (..., 3)
        Current velocity c [m/s].
    tangent : array_like, shape (..., 3)
        Unit direction of travel ê.
    speed : float or array_like
        Cruise speed V through the water [m/s], broadcastable to the leading shape.

    Returns
    -------
    ndarray, shape (...)
        v_g = (c·ê) + sqrt((c·ê)² − ‖c‖² + V²) [m/s]; NaN where there is no real root.
        The path is feasible against the current only where v_g > 0 (docs/model.md).
    """
    c = np.asarray(current, dtype=np.float64)
    e = np.asarray(tangent, dtype=np.float64)
    along = np.sum(c * e, axis=-1)
    disc = along**2 - np.sum(c * c, axis=-1) + np.asarray(speed, dtype=np.float64) ** 2
    with np.errstate(invalid="ignore"):
        return along + np.sqrt(np.where(disc >= 0.0, disc, np.nan))


def _speed_margin(current: NDArray, tangent: NDArray, speed: float) -> NDArray:
    """Signed feasibility margin [m/s]: v_g where it has a real root, else −sqrt(−disc)."""
    along = np.sum(current * tangent, axis=-1)
    disc = along**2 - np.sum(current * current, axis=-1) + speed**2
    root = np.sqrt(np.abs(disc))
    return np.where(disc >= 0.0, along + root, -root)


@dataclass(frozen=True)
class PathTiming:
    """Timing of a sampled path in the current.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time at each sample [s], from 0 at the start. On infeasible segments the AUV is
        timed at its still-water speed V, so positions stay defined for the separation
        check.
    current : ndarray, shape (N-1, 3)
        Current at the start of each segment, at the time the AUV is there [m/s].
    margin : ndarray, shape (N-1,)
        Ground speed v_g [m/s] where it has a real root, −sqrt(−disc) where it has none;
        a segment is feasible where ``margin > 0`` (zero-length segments are given +inf).
    converged : bool
        Whether the fixed-point sweep reached its tolerance.
    """

    t: NDArray[np.float64]
    current: NDArray[np.float64]
    margin: NDArray[np.float64]
    converged: bool


def path_timing(env, points: ArrayLike, speed: float) -> PathTiming:
    """Time a densely sampled path in the environment's current.

    Segment j (from sample j to j+1) takes Δt_j = ‖Δp_j‖ / v_g,j with v_g from
    :func:`ground_speed`, evaluated with the current at sample j and at the time t_j the
    AUV reaches it: the forward sweep of the path model (docs/model.md).

    Parameters
    ----------
    env : Environment
        Answers ``current(points, t)``.
    points : array_like, shape (N, 3)
        Samples of the path [m], closely spaced.
    speed : float
        Cruise speed V through the water [m/s].

    Returns
    -------
    PathTiming

    Notes
    -----
    The forward sweep is sequential (t_j+1 depends on t_j), but only through the slow time
    dependence of the current, so it is solved as a fixed point: time the whole path with
    the currents at the previous estimate of the times, and repeat until the times stop
    changing. Each pass is vectorised; because the sweep is causal the iteration is exact
    after at most N passes and in practice converges in a handful.
    """
    p = np.asarray(points, dtype=np.float64)
    if p.shape[0] < 2:
        return PathTiming(np.zeros(p.shape[0]), np.zeros((0, 3)), np.zeros(0), True)
    dp = np.diff(p, axis=0)
    ds = np.linalg.norm(dp, axis=1)
    moving = ds > 0.0
    tangent = np.divide(dp, ds[:, None], out=np.zeros_like(dp), where=moving[:, None])
    # Start from still water.
    t = np.concatenate([[0.0], np.cumsum(ds / speed)])
    converged = False
    for _ in range(_MAX_TIMING_ITER):
        current = np.asarray(env.current(p[:-1], t[:-1]), dtype=np.float64)
        margin = np.where(moving, _speed_margin(current, tangent, speed), np.inf)
        ok = margin > 0.0
        seg_dt = np.where(ok, ds / np.where(ok & moving, margin, 1.0), ds / speed)
        seg_dt[~moving] = 0.0
        t_new = np.concatenate([[0.0], np.cumsum(seg_dt)])
        change = float(np.max(np.abs(t_new - t)))
        t = t_new
        if change <= _TIMING_RTOL * max(1.0, float(t[-1])):
            converged = True
            break
    if not converged:
        warnings.warn(
            "path timing did not converge; arrival times may be inaccurate",
            RuntimeWarning,
            stacklevel=2,
        )
    current = np.asarray(env.current(p[:-1], t[:-1]), dtype=np.float64)
    margin = np.where(moving, _speed_margin(current, tangent, speed), np.inf)
    return PathTiming(t, current, margin, converged)
