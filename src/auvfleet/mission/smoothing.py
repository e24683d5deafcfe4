"""Collaborative B-spline smoothing of the fleet's reference paths (Sun & Lv 2025 §5.3).

Each AUV's global path, as a function of its planned time, is replaced by a cubic
smoothing B-spline (scipy's ``make_smoothing_spline``, one per coordinate) and checked:

- jerk ‖d³Q/dt³‖ ≤ J_max everywhere (a cubic B-spline's jerk is piecewise constant, so
  the check at the knot intervals is exact);
- clearance to solids and altitude above the seabed no smaller than the planned path's
  least values less a small tolerance (smoothing must not cut a corner into a solid);
- for every pair, ‖Q_i(t) − Q_j(t)‖ ≥ d_safe + η·‖Q̇_i − Q̇_j‖ on a common time grid.

Where the geometry check fails, the smoothing is relaxed (a smaller λ, down to
interpolation). Where the jerk check fails, the timing is adjusted: stretching time by k
divides the jerk by k³ exactly and keeps the geometry. Where the separation check fails,
the AUV of lower priority (the later in the fleet) departs later, in steps, until it
passes or the delay reaches its limit; the result says which checks hold.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline, make_smoothing_spline

__all__ = ["SmoothedFleet", "max_jerk", "smooth_fleet", "smooth_path"]

# Smoothing parameters tried, strongest first, in units of the time scale (λ is scaled by
# the path duration cubed so the ladder means the same for short and long paths).
_LAMBDA_LADDER = (1e-3, 1e-4, 1e-5, 1e-6, 0.0)


@dataclass
class SmoothedFleet:
    """Reference trajectories of the fleet after smoothing.

    Attributes
    ----------
    points : list of ndarray (S_i, 3)
        Smoothed paths sampled at ``t`` [m].
    t : list of ndarray (S_i,)
        Times including the departure delay [s].
    delays : ndarray (M,)
        Departure delay of each AUV [s].
    time_scale : ndarray (M,)
        Time stretch applied to each AUV's timing (1 = as planned).
    lam : ndarray (M,)
        Smoothing parameter used (0 = interpolation).
    max_jerk : ndarray (M,)
        Largest jerk of each smoothed trajectory [m/s³].
    jerk_ok, geometry_ok, separation_ok : bool
    min_separation_margin : float
        Least ‖Q_i − Q_j‖ − (d_safe + η‖v_rel‖) over pairs and times [m] (inf for one AUV).
    trajectories : list of callable
        Q_i(t): the smoothed position (..., 3) of each AUV at times t (delay and time
        scale included; held at the start before departure, at the goal after arrival).
    """

    points: list[np.ndarray]
    t: list[np.ndarray]
    delays: np.ndarray
    time_scale: np.ndarray
    lam: np.ndarray
    max_jerk: np.ndarray
    jerk_ok: bool
    geometry_ok: bool
    separation_ok: bool
    min_separation_margin: float
    trajectories: list = None


def _fit(t: np.ndarray, points: np.ndarray, lam: float) -> list[BSpline]:
    # Heavy weights at the ends keep the start and the goal where they are.
    span = max(float(t[-1] - t[0]), 1e-9)
    w = np.ones(t.size)
    w[[0, -1]] = 1e6
    return [make_smoothing_spline(t, points[:, c], w=w, lam=lam * span**3) for c in range(3)]


def max_jerk(splines: list[BSpline], t: np.ndarray) -> float:
    """Largest ‖d³Q/dt³‖ of a cubic spline per coordinate, evaluated at interval midpoints."""
    mid = 0.5 * (t[1:] + t[:-1])
    j = np.stack([s.derivative(3)(mid) for s in splines], axis=-1)
    return float(np.max(np.linalg.norm(j, axis=-1))) if j.size else 0.0


def smooth_path(env, t, points, jerk_limit: float, tolerance: float = 0.25):
    """One AUV: (points (S, 3), t (S,), λ, time scale, max jerk, geometry ok, splines of the
    planned time, first and last planned time).

    ``points`` keep their first and last sample (start and goal) exactly.
    """
    t = np.asarray(t, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    keep = np.concatenate([[True], np.diff(t) > 1e-9])
    t, points = t[keep], points[keep]
    base_clear = float(env.clearance(points).min())
    base_alt = float(env.altitude(points).min())
    chosen = None
    for lam in _LAMBDA_LADDER:
        if lam == 0.0:
            q = points.copy()
            splines = _fit(t, points, 1e-12)
        else:
            splines = _fit(t, points, lam)
            q = np.stack([s(t) for s in splines], axis=-1)
        q[0], q[-1] = points[0], points[-1]
        ok = (
            env.clearance(q).min() >= min(base_clear, np.inf) - tolerance
            and env.altitude(q).min() >= base_alt - tolerance
            and bool(np.all(env.in_domain(q)))
        )
        if ok:
            chosen = (lam, q, splines)
            break
    geometry_ok = chosen is not None
    if chosen is None:  # not even interpolation keeps the geometry: keep the plan as it is
        chosen = (0.0, points.copy(), _fit(t, points, 1e-12))
    lam, q, splines = chosen
    jerk = max_jerk(splines, t)
    scale = 1.0
    if jerk > jerk_limit:
        scale = (jerk / jerk_limit) ** (1.0 / 3.0) * (1.0 + 1e-6)
        jerk = jerk / scale**3
    return q, t * scale, lam, scale, jerk, geometry_ok, splines, float(t[0]), float(t[-1])


class _Trajectory:
    """Q(t) of one smoothed path: splines of planned time, stretched and delayed."""

    def __init__(self, splines, t0: float, t1: float, scale: float, delay: float):
        self.splines, self.t0, self.t1 = splines, t0, t1
        self.scale, self.delay = scale, delay

    def __call__(self, t):
        tau = np.clip((np.asarray(t, dtype=np.float64) - self.delay) / self.scale, self.t0, self.t1)
        return np.stack([s(tau) for s in self.splines], axis=-1)


def _separation_margin(tracks, d_safe: float, eta: float, step: float = 0.5) -> np.ndarray:
    """Least margin of every pair (i, j) as a matrix; tracks are (t, points)."""
    m = len(tracks)
    margin = np.full((m, m), np.inf)
    if m < 2:
        return margin
    end = max(float(t[-1]) for t, _ in tracks)
    grid = np.arange(0.0, end + step, step)
    pos = np.stack(
        [np.stack([np.interp(grid, t, p[:, c]) for c in range(3)], -1) for t, p in tracks]
    )
    vel = np.gradient(pos, step, axis=1)
    for i in range(m):
        for j in range(i + 1, m):
            d = np.linalg.norm(pos[i] - pos[j], axis=-1)
            v = np.linalg.norm(vel[i] - vel[j], axis=-1)
            margin[i, j] = margin[j, i] = float(np.min(d - (d_safe + eta * v)))
    return margin


def smooth_fleet(
    env,
    times,
    paths,
    *,
    jerk_limit: float,
    d_safe: float,
    eta: float,
    delay_step: float = 2.0,
    max_delay: float = 60.0,
) -> SmoothedFleet:
    """Smooth every AUV's path and check the fleet together (see the module docstring)."""
    results = [smooth_path(env, t, p, jerk_limit) for t, p in zip(times, paths, strict=True)]
    pts = [r[0] for r in results]
    ts = [r[1] for r in results]
    m = len(pts)
    delays = np.zeros(m)

    def tracks():
        return [(ts[i] + delays[i], pts[i]) for i in range(m)]

    margin = _separation_margin(tracks(), d_safe, eta)
    # Lower priority = later index: delay it until each of its pairs with earlier AUVs passes.
    for j in range(1, m):
        if np.min(margin[j, :j]) >= 0.0:
            continue
        # Try later departures; keep the first that passes, else the best one tried.
        best = (float(np.min(margin[j, :j])), 0.0)
        while delays[j] + delay_step <= max_delay + 1e-9:
            delays[j] += delay_step
            margin = _separation_margin(tracks(), d_safe, eta)
            worst_j = float(np.min(margin[j, :j]))
            if worst_j > best[0]:
                best = (worst_j, delays[j])
            if worst_j >= 0.0:
                break
        if np.min(margin[j, :j]) < 0.0:
            delays[j] = best[1]
            margin = _separation_margin(tracks(), d_safe, eta)
    finite = margin[np.isfinite(margin)]
    worst = float(finite.min()) if finite.size else np.inf
    return SmoothedFleet(
        points=pts,
        t=[ts[i] + delays[i] for i in range(m)],
        delays=delays,
        time_scale=np.array([r[3] for r in results]),
        lam=np.array([r[2] for r in results]),
        max_jerk=np.array([r[4] for r in results]),
        jerk_ok=bool(all(r[4] <= jerk_limit * (1 + 1e-6) for r in results)),
        geometry_ok=bool(all(r[5] for r in results)),
        separation_ok=worst >= 0.0,
        min_separation_margin=worst,
        trajectories=[
            _Trajectory(r[6], r[7], r[8], r[3], float(delays[i])) for i, r in enumerate(results)
        ],
    )
