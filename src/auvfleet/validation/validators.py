"""The public validators: planned spline paths (:func:`validate_fleet`) and time-stamped
tracks (:func:`validate_trajectories`), each checked sample by sample, pair by pair and
against moving obstacles, and gathered into one :class:`ValidationReport`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auvfleet.validation.envelope import Envelope, climb_ratio, flyable_summary, turn_radius
from auvfleet.validation.moving_obstacles import (
    ObstacleTracks,
    as_obstacle_tracks,
    dynamic_obstacle_violations,
)
from auvfleet.validation.report import KINDS, ValidationReport, Violation
from auvfleet.validation.sample_checks import (
    POSITION_CHECKS,
    Track,
    below_band_flags,
    current_flags,
    envelopes_per_auv,
    query_track,
    unflyable_flags,
    violations_from,
)
from auvfleet.validation.sampling import dense_samples, path_spline
from auvfleet.validation.separation import positions_on_grid, separation_violations, time_grid
from auvfleet.validation.timing import path_timing

__all__ = ["validate_fleet", "validate_trajectories"]


def _check_common(names: Sequence[str], n: int, d_safe: float, max_spacing: float) -> None:
    if len(names) != n:
        raise ValueError(f"got {n} paths but {len(names)} names")
    if len(set(names)) != len(names):
        raise ValueError(f"AUV names must be unique, got {list(names)}")
    if not (math.isfinite(d_safe) and d_safe >= 0.0):
        raise ValueError(f"d_safe must be non-negative, got {d_safe}")
    if not (math.isfinite(max_spacing) and max_spacing > 0.0):
        raise ValueError(f"max_spacing must be positive, got {max_spacing}")


def _report(
    tracks: list[Track],
    violations: list[Violation],
    arrival: dict[str, float],
    grid: NDArray,
    d_safe: float,
    time_step: float,
    obstacles: ObstacleTracks | None = None,
    flyable: dict[str, dict[str, float]] | None = None,
    envelopes: Sequence[Envelope] = (),
) -> ValidationReport:
    names = [tr.name for tr in tracks]
    positions = np.stack([positions_on_grid(grid, tr.t, tr.points) for tr in tracks])
    sep, min_sep = separation_violations(names, grid, positions, d_safe)
    hits, min_obs = [], math.inf
    if obstacles is not None:
        hits, min_obs = dynamic_obstacle_violations(tracks, obstacles, time_step)
    violations = sorted(violations + sep + hits, key=lambda v: (v.t, v.auv, KINDS.index(v.kind)))
    per_auv = {}
    spacing = 0.0
    for tr in tracks:
        gaps = np.linalg.norm(np.diff(tr.points, axis=0), axis=1)
        spacing = max(spacing, float(gaps.max(initial=0.0)))
        per_auv[tr.name] = {
            "min_clearance": float(np.min(tr.clearance)),
            "min_altitude": float(np.min(tr.altitude)),
            "length": float(np.sum(gaps)),
            "arrival_time": float(arrival[tr.name]),
        }
    return ValidationReport(
        feasible=not violations,
        violations=violations,
        sample_spacing=spacing,
        arrival_times={k: float(v) for k, v in arrival.items()},
        min_clearance=min(v["min_clearance"] for v in per_auv.values()),
        min_altitude=min(v["min_altitude"] for v in per_auv.values()),
        min_separation=min_sep,
        per_auv=per_auv,
        time_step=float(time_step),
        min_obstacle_distance=min_obs,
        flyable=flyable or {},
        altitude_tolerance=min((e.altitude_tolerance for e in envelopes), default=math.inf),
    )


def validate_fleet(
    env,
    control_points: Sequence[ArrayLike],
    speeds: Sequence[float] | ArrayLike,
    names: Sequence[str],
    d_safe: float,
    *,
    max_spacing: float = 0.5,
    time_step: float | None = None,
    envelopes: Sequence[Envelope] | None = None,
    unflyable_violations: bool = False,
) -> ValidationReport:
    """Check a fleet's planned spline paths against the environment (docs/model.md).

    Parameters
    ----------
    env : Environment
        The scene: ``in_domain``, ``altitude``, ``obstacles.clearance_and_nearest``,
        ``current`` and ``bounds`` are used.
    control_points : sequence of array_like, each shape (D+2, 3)
        Per AUV, [start, knot_1 … knot_D, goal] [m]; D may differ between AUVs.
    speeds : sequence of float
        Cruise speeds V through the water [m/s], one per AUV.
    names : sequence of str
        Unique AUV names.
    d_safe : float
        Least allowed distance between two AUVs at equal times [m].
    max_spacing : float, optional
        Largest distance between consecutive checked samples of a path [m].
    time_step : float, optional
        Step of the common time grid for separation [s]. By default
        ``max_spacing / v_max`` with v_max the fastest ground speed of any AUV on any
        segment, so that no AUV moves more than ``max_spacing`` per step.
    envelopes : sequence of Envelope, optional
        Per AUV, its flight envelope: the altitude band check and the report's
        ``flyable`` (turning radius and climb against the vehicle's). None checks neither.
    unflyable_violations : bool
        Also report the stretches that turn or climb beyond the envelope as violations
        (``turn_too_tight``, ``climb_too_steep``); off by default, since the planner does
        not yet keep to these limits (see docs/decisions.md).

    Returns
    -------
    ValidationReport

    Notes
    -----
    Each path is rebuilt with :func:`path_spline`, sampled with :func:`dense_samples` and
    timed with :func:`path_timing`. Every sample is checked for ``outside_domain``,
    ``below_seabed`` and ``inside_solid``; every segment for ``current_infeasible``. For
    separation every AUV is placed on the common time grid (linear in time between its
    samples; an AUV that has arrived stays at its goal) and each pair's closest approach is
    found within every step.
    """
    n = len(control_points)
    if n == 0:
        raise ValueError("no paths to validate")
    _check_common(names, n, d_safe, max_spacing)
    speeds = np.broadcast_to(np.asarray(speeds, dtype=np.float64), (n,))
    if not np.all(np.isfinite(speeds) & (speeds > 0.0)):
        raise ValueError(f"cruise speeds must be positive, got {speeds.tolist()}")

    envelopes = envelopes_per_auv(envelopes, n)
    tracks: list[Track] = []
    violations: list[Violation] = []
    arrival: dict[str, float] = {}
    flyable: dict[str, dict[str, float]] = {}
    fastest = 0.0
    for cp, speed, name, envelope in zip(control_points, speeds, names, envelopes, strict=True):
        spline = path_spline(cp)
        u, points = dense_samples(spline, max_spacing)
        timing = path_timing(env, points, float(speed))
        track = query_track(env, name, timing.t, points)
        tracks.append(track)
        for check in POSITION_CHECKS:
            violations += violations_from(track, check(env, track))
        violations += violations_from(track, below_band_flags(track, envelope))
        radius, climb = turn_radius(spline, u), climb_ratio(spline, u)
        if unflyable_violations:
            for flags in unflyable_flags(radius, climb, envelope):
                violations += violations_from(track, flags)
        flyable[name] = flyable_summary(radius, climb, envelope)
        current = current_flags(track, timing, float(speed))
        violations += violations_from(track, current)
        arrival[name] = math.inf if current.mask.any() else float(timing.t[-1])
        dt = np.diff(timing.t)
        ds = np.linalg.norm(np.diff(points, axis=0), axis=1)
        moving = dt > 0
        if moving.any():
            fastest = max(fastest, float(np.max(ds[moving] / dt[moving])))

    step = _time_step(time_step, max_spacing, fastest)
    end = max(float(tr.t[-1]) for tr in tracks)
    grid = time_grid(0.0, end, step)
    return _report(
        tracks, violations, arrival, grid, d_safe, step, flyable=flyable, envelopes=envelopes
    )


def _time_step(time_step: float | None, max_spacing: float, fastest: float) -> float:
    """The given step, or one in which the fastest AUV moves ``max_spacing`` [s]."""
    if time_step is not None:
        if not (math.isfinite(time_step) and time_step > 0.0):
            raise ValueError(f"time_step must be positive, got {time_step}")
        return float(time_step)
    # Nobody moves at all: a single grid time is enough.
    return max_spacing / fastest if fastest > 0.0 else math.inf


def _densify(t: NDArray, points: NDArray, max_spacing: float) -> tuple[NDArray, NDArray]:
    """Insert points linearly (in space and time) so steps are at most ``max_spacing``."""
    if points.shape[0] < 2:
        return t, points
    dp = np.diff(points, axis=0)
    pieces = np.maximum(np.ceil(np.linalg.norm(dp, axis=1) / max_spacing).astype(np.int64), 1)
    owner = np.repeat(np.arange(pieces.size), pieces)
    first = np.cumsum(pieces) - pieces
    frac = (np.arange(owner.size) - first[owner]) / pieces[owner]
    dense_p = np.concatenate([points[owner] + frac[:, None] * dp[owner], points[-1:]])
    dense_t = np.concatenate([t[owner] + frac * np.diff(t)[owner], t[-1:]])
    return dense_t, dense_p


def validate_trajectories(
    env,
    trajectories: Sequence[tuple[ArrayLike, ArrayLike]],
    names: Sequence[str],
    d_safe: float,
    *,
    max_spacing: float = 0.5,
    time_step: float | None = None,
    obstacles: ObstacleTracks | tuple | Any | None = None,
    envelopes: Sequence[Envelope] | None = None,
) -> ValidationReport:
    """Check already time-stamped tracks (e.g. executed trajectories) against the scene.

    Parameters
    ----------
    env : Environment
    trajectories : sequence of (t, positions)
        Per AUV, times t (N,) [s], non-decreasing, and positions (N, 3) [m].
    names : sequence of str
        Unique AUV names.
    d_safe : float
        Least allowed distance between two AUVs at equal times [m].
    max_spacing : float, optional
        Tracks are densified linearly in space (and time) so that consecutive checked
        points are at most this far apart [m].
    time_step : float, optional
        Step of the common time grid for separation [s]; by default ``max_spacing`` over
        the fastest speed on any track segment.
    obstacles : ObstacleTracks or (t, positions, radii, names), optional
        The moving obstacles' track: times (T,) [s], non-decreasing, centres (T, N, 3)
        [m], radii (N,) [m] and unique names (N,); any object with these four attributes
        is accepted too. When given, ``dynamic_obstacle`` violations are reported and
        ``min_obstacle_distance`` is set. A bad one raises ValueError naming the field,
        e.g. ``obstacles.radii``.
    envelopes : sequence of Envelope, optional
        Per AUV, its envelope: ``below_altitude_band`` is checked (turning and climbing
        are the vehicle's own doing on an executed track, and are not).

    Returns
    -------
    ValidationReport
        ``arrival_times`` are the tracks' last time stamps.

    Notes
    -----
    The same position checks as :func:`validate_fleet` apply; the current check does not,
    since an executed track already is what the vehicle made good in the current. On the
    common time grid, from the earliest first to the latest last time stamp, a track is
    held at its first position before it starts and at its last after it ends.

    Moving obstacles are spheres; the AUV is a point, inside when closer to the centre than
    the radius. Each AUV is checked only while both its track and the obstacles' track
    run (neither is extrapolated or held). The checked times are the densified track's
    samples, the obstacles' time stamps and a grid of ``time_step``; between two of them
    both move linearly and the closest approach is found in closed form, so a pass between
    samples is not missed. ``count`` is then the number of such time steps in the run, and
    ``t`` and ``position`` are those of the closest approach.
    """
    n = len(trajectories)
    if n == 0:
        raise ValueError("no trajectories to validate")
    _check_common(names, n, d_safe, max_spacing)
    spheres = None if obstacles is None else as_obstacle_tracks(obstacles)
    envelopes = envelopes_per_auv(envelopes, n)
    tracks: list[Track] = []
    violations: list[Violation] = []
    arrival: dict[str, float] = {}
    fastest = 0.0
    for (t_raw, p_raw), name, envelope in zip(trajectories, names, envelopes, strict=True):
        t = np.asarray(t_raw, dtype=np.float64).reshape(-1)
        p = np.asarray(p_raw, dtype=np.float64)
        if p.shape != (t.size, 3) or t.size == 0:
            raise ValueError(f"{name}: need t (N,) and positions (N, 3), got {t.shape}, {p.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(p))):
            raise ValueError(f"{name}: times and positions must be finite")
        if np.any(np.diff(t) < 0.0):
            raise ValueError(f"{name}: times must be non-decreasing")
        dt = np.diff(t)
        moving = dt > 0
        if moving.any():
            ds = np.linalg.norm(np.diff(p, axis=0), axis=1)
            fastest = max(fastest, float(np.max(ds[moving] / dt[moving])))
        dense_t, dense_p = _densify(t, p, max_spacing)
        track = query_track(env, name, dense_t, dense_p)
        tracks.append(track)
        for check in POSITION_CHECKS:
            violations += violations_from(track, check(env, track))
        violations += violations_from(track, below_band_flags(track, envelope))
        arrival[name] = float(t[-1])

    step = _time_step(time_step, max_spacing, fastest)
    start = min(float(tr.t[0]) for tr in tracks)
    end = max(float(tr.t[-1]) for tr in tracks)
    grid = time_grid(start, end, step)
    return _report(
        tracks, violations, arrival, grid, d_safe, step, obstacles=spheres, envelopes=envelopes
    )
