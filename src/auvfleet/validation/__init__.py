"""Independent validation of fleet paths against the environment (docs/model.md).

A planner must never report a colliding path as a success. This module is the judge of
every path reported feasible: it rebuilds each AUV's path from its control points, samples
it densely (consecutive samples at most ``max_spacing`` apart, whatever the planner's own
sample count was), times it in the current, and checks every sample with the exact
geometry of the environment:

- ``outside_domain``: the sample lies outside the domain box;
- ``below_seabed``: its altitude z − H(x, y) is negative;
- ``inside_solid``: its signed clearance to a static solid is negative;
- ``current_infeasible``: on a segment, the current leaves no positive ground speed
  along the path at the AUV's cruise speed;
- ``separation``: two AUVs are closer than ``d_safe`` at the same time;
- ``dynamic_obstacle`` (time-stamped tracks only, when the moving obstacles' track is
  given as :class:`ObstacleTracks`): an AUV is inside a moving sphere at the same time;
- with each AUV's :class:`~auvfleet.validation.envelope.Envelope` given, the vehicle's
  envelope: ``below_altitude_band`` (more than the tolerance below the altitude band's
  lower edge), and on planned paths, when asked for, ``turn_too_tight`` (a horizontal
  turning radius below V / ω_max) and ``climb_too_steep`` (|dz/ds| above w_max / V);
  the report's ``flyable`` holds both measures per AUV either way.

It deliberately shares no code with the planner's objective terms
(:mod:`auvfleet.planning`): it uses only the environment's queries, numpy and scipy, so a
bug in the planner's vectorised objectives cannot hide itself here.

Each maximal run of consecutive violating samples of one kind and one subject (the same
solid, the same pair of AUVs, the same AUV and moving obstacle) becomes ONE
:class:`Violation`, located at its worst sample and carrying the run's length in ``count``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from auvfleet.validation.envelope import Envelope, climb_ratio, flyable_summary, turn_radius

__all__ = [
    "KINDS",
    "Envelope",
    "ObstacleTracks",
    "PathTiming",
    "ValidationReport",
    "Violation",
    "dense_samples",
    "ground_speed",
    "path_parameters",
    "path_spline",
    "path_timing",
    "validate_fleet",
    "validate_trajectories",
]

#: The kinds of hard violation the validator reports.
KINDS = (
    "below_seabed",
    "inside_solid",
    "outside_domain",
    "current_infeasible",
    "separation",
    "dynamic_obstacle",
    "below_altitude_band",
    "turn_too_tight",
    "climb_too_steep",
)

# Points of the fine grid per spline interval used to estimate the arc length.
_FINE_PER_INTERVAL = 64
# Target spacing of the first sampling, as a fraction of max_spacing: the arc-length
# estimate is slightly off, and a margin makes refinement rarely necessary.
_FIRST_PASS_FRACTION = 0.9
# Refinement rounds before giving up on reaching max_spacing (never needed in practice:
# each round splits every offending interval into pieces shorter than half the limit).
_MAX_REFINE = 30
# Fixed-point iterations of the timing sweep, and its tolerance relative to the time scale.
_MAX_TIMING_ITER = 100
_TIMING_RTOL = 1e-10
# Checked times of the moving-obstacle check closer than this (relative to the time scale)
# with positions closer than _SAME_PLACE [m] are merged into one.
_SAME_TIME = 1e-12
_SAME_PLACE = 1e-9


@dataclass(frozen=True)
class Violation:
    """One run of consecutive violating samples, located at its worst sample.

    Attributes
    ----------
    auv : str
        Name of the AUV (for ``separation``, the first of the pair).
    kind : str
        One of :data:`KINDS`.
    t : float
        Time of the worst sample [s] from the start of the mission.
    position : tuple of float
        (x, y, z) of the worst sample [m]; for ``separation`` and ``dynamic_obstacle``,
        the position of ``auv`` at the closest approach.
    detail : str
        What is wrong there, e.g. ``"inside cylinder 'sonar-1' by 2.31 m"``.
    other : str or None
        For ``separation``, the other AUV's name; for ``dynamic_obstacle``, the moving
        obstacle's name; otherwise None.
    count : int
        Number of samples (for ``separation`` and ``dynamic_obstacle``, time steps) in
        the run.
    """

    auv: str
    kind: str
    t: float
    position: tuple[float, float, float]
    detail: str
    other: str | None = None
    count: int = 1

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python form (floats, str, int, None) for JSON or tables."""
        return {
            "auv": self.auv,
            "kind": self.kind,
            "t": float(self.t),
            "position": [float(v) for v in self.position],
            "detail": self.detail,
            "other": self.other,
            "count": int(self.count),
        }


@dataclass
class ValidationReport:
    """The validator's verdict on a fleet's paths or tracks.

    Attributes
    ----------
    feasible : bool
        True when there are no violations.
    violations : list of Violation
        Sorted by time.
    sample_spacing : float
        Largest distance between consecutive samples actually checked [m].
    arrival_times : dict of str to float
        Per AUV, the time at which it reaches its goal [s]; ``inf`` when the current makes
        its path infeasible (it never gets there).
    min_clearance, min_altitude, min_separation : float
        Fleet-wide minima of the clearance to static solids, the altitude above the seabed
        and the distance between two AUVs at equal times [m]; ``inf`` when undefined (no
        solids, fewer than two AUVs).
    per_auv : dict of str to dict
        Per AUV: ``min_clearance``, ``min_altitude``, ``length`` [m], ``arrival_time`` [s].
    time_step : float
        Step of the common time grid used for separation [s]; the moving-obstacle check
        uses steps no longer than this too.
    min_obstacle_distance : float
        Least distance from any AUV to any moving obstacle's surface (centre distance −
        radius, negative inside) over the checked times [m]; ``inf`` when no moving
        obstacles were given or none overlaps an AUV's track in time.
    flyable : dict of str to dict
        Planned paths with envelopes: per AUV ``min_turn_radius`` [m] beside
        ``turn_radius_limit``, ``max_climb`` beside ``climb_limit`` and ``ok``
        (:func:`~auvfleet.validation.envelope.flyable_summary`).
    altitude_tolerance : float
        How far below its altitude band's lower edge an AUV was allowed [m] (``inf``: the
        band was not checked).
    """

    feasible: bool
    violations: list[Violation]
    sample_spacing: float
    arrival_times: dict[str, float]
    min_clearance: float
    min_altitude: float
    min_separation: float
    per_auv: dict[str, dict[str, float]] = field(default_factory=dict)
    time_step: float = math.nan
    min_obstacle_distance: float = math.inf
    flyable: dict[str, dict[str, float]] = field(default_factory=dict)
    altitude_tolerance: float = math.inf

    def counts(self) -> dict[str, int]:
        """Number of violations of each kind that occurs."""
        out: dict[str, int] = {}
        for v in self.violations:
            out[v.kind] = out.get(v.kind, 0) + 1
        return out

    def summary(self, max_listed: int = 10) -> str:
        """Short multi-line text for stderr: verdict, fleet minima, the first violations."""
        n = len(self.violations)
        if self.feasible:
            head = f"validation: feasible, no violations ({len(self.per_auv)} AUVs)"
        else:
            kinds = ", ".join(f"{c} {k}" for k, c in self.counts().items())
            head = f"validation: INFEASIBLE, {n} violation{'s' * (n != 1)} ({kinds})"
        band = (
            f", altitude band tolerance {self.altitude_tolerance:g} m"
            if math.isfinite(self.altitude_tolerance)
            else ""
        )
        lines = [
            f"{head}; samples <= {self.sample_spacing:.2f} m, time step {self.time_step:.3g} s"
            + band,
            f"  min clearance {_fmt_m(self.min_clearance)}, min altitude "
            f"{_fmt_m(self.min_altitude)}, min separation {_fmt_m(self.min_separation)}"
            + (
                f", min moving-obstacle distance {_fmt_m(self.min_obstacle_distance)}"
                if not math.isinf(self.min_obstacle_distance)
                else ""
            ),
        ]
        for v in self.violations[:max_listed]:
            x, y, z = v.position
            lines.append(
                f"  {v.auv}: t = {v.t:.1f} s, {v.kind} at ({x:.1f}, {y:.1f}, {z:.1f}): "
                f"{v.detail}" + (f" ({v.count} samples)" if v.count > 1 else "")
            )
        if n > max_listed:
            lines.append(f"  ... and {n - max_listed} more")
        return "\n".join(lines)


def _fmt_m(value: float) -> str:
    return "none" if math.isinf(value) else f"{value:.2f} m"


@dataclass(frozen=True)
class ObstacleTracks:
    """The track of moving obstacles (spheres) to check time-stamped AUV tracks against.

    Attributes
    ----------
    t : ndarray, shape (T,)
        Time stamps [s], non-decreasing, on the AUV tracks' clock. Between two stamps each
        centre moves linearly; outside [t[0], t[-1]] the obstacles are not checked.
    positions : ndarray, shape (T, N, 3)
        Centres of the N spheres at each time stamp [m].
    radii : ndarray, shape (N,)
        Sphere radii [m], positive.
    names : tuple of str, length N
        Unique obstacle names; a violation names its obstacle in ``Violation.other``.

    The inputs are converted (float arrays, a tuple of str) and checked on construction;
    a bad one raises ValueError naming it, e.g. ``obstacles.radii``.
    """

    t: NDArray[np.float64]
    positions: NDArray[np.float64]
    radii: NDArray[np.float64]
    names: tuple[str, ...]

    def __post_init__(self) -> None:
        t = np.array(self.t, dtype=np.float64)  # a copy, made read-only
        positions = np.array(self.positions, dtype=np.float64)  # a copy, made read-only
        radii = np.array(self.radii, dtype=np.float64)  # a copy, made read-only
        names = self.names
        if isinstance(names, str) or not isinstance(names, Sequence | np.ndarray):
            raise ValueError(f"obstacles.names must be a sequence of str, got {names!r}")
        names = tuple(str(name) for name in names)
        if t.ndim != 1 or t.size == 0:
            raise ValueError(f"obstacles.t must have shape (T,) with T >= 1, got {t.shape}")
        if positions.ndim != 3 or positions.shape[0] != t.size or positions.shape[2] != 3:
            raise ValueError(
                f"obstacles.positions must have shape (T, N, 3) with T = len(obstacles.t) = "
                f"{t.size}, got {positions.shape}"
            )
        n = positions.shape[1]
        if len(names) != n:
            raise ValueError(
                f"obstacles.names must have N = {n} names (one per obstacle in "
                f"obstacles.positions), got {len(names)}"
            )
        if radii.shape != (n,):
            raise ValueError(f"obstacles.radii must have shape (N,) = ({n},), got {radii.shape}")
        if len(set(names)) != n:
            raise ValueError(f"obstacles.names must be unique, got {list(names)}")
        if not np.all(np.isfinite(t)):
            raise ValueError("obstacles.t must be finite")
        if np.any(np.diff(t) < 0.0):
            raise ValueError("obstacles.t must be non-decreasing")
        if not np.all(np.isfinite(positions)):
            raise ValueError("obstacles.positions must be finite")
        if not np.all(np.isfinite(radii) & (radii > 0.0)):
            raise ValueError(f"obstacles.radii must be positive and finite, got {radii.tolist()}")
        for key, value in (("t", t), ("positions", positions), ("radii", radii)):
            value.flags.writeable = False
            object.__setattr__(self, key, value)
        object.__setattr__(self, "names", names)


def _as_obstacle_tracks(obstacles: Any) -> ObstacleTracks:
    """An :class:`ObstacleTracks` from itself, a 4-tuple or an object with its attributes."""
    if isinstance(obstacles, ObstacleTracks):
        return obstacles
    if isinstance(obstacles, tuple | list):
        if len(obstacles) != 4:
            raise ValueError(
                f"obstacles must be (t, positions, radii, names), got {len(obstacles)} items"
            )
        return ObstacleTracks(*obstacles)
    try:
        fields = [getattr(obstacles, key) for key in ("t", "positions", "radii", "names")]
    except AttributeError as exc:
        raise ValueError(
            "obstacles must be ObstacleTracks, a (t, positions, radii, names) tuple or an "
            f"object with those attributes, got {type(obstacles).__name__}"
        ) from exc
    return ObstacleTracks(*fields)


# --- the path model (docs/model.md) ----------------------------------------------------------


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


# --- per-sample checks -----------------------------------------------------------------------


@dataclass(frozen=True)
class _Track:
    """One AUV's dense samples with the environment's answers at each of them."""

    name: str
    t: NDArray[np.float64]
    points: NDArray[np.float64]
    in_domain: NDArray[np.bool_]
    altitude: NDArray[np.float64]
    clearance: NDArray[np.float64]
    nearest: NDArray[np.int64]


def _query_track(env, name: str, t: NDArray, points: NDArray) -> _Track:
    clearance, nearest = env.obstacles.clearance_and_nearest(points)
    return _Track(
        name=name,
        t=t,
        points=points,
        in_domain=np.asarray(env.in_domain(points)),
        altitude=np.asarray(env.altitude(points), dtype=np.float64),
        clearance=np.asarray(clearance, dtype=np.float64),
        nearest=np.asarray(nearest, dtype=np.int64),
    )


@dataclass(frozen=True)
class _Flags:
    """What one check found on a track's samples.

    ``mask`` marks violating samples; ``severity`` is lower where worse (the run is located
    at its minimum); ``subject`` splits runs (consecutive samples inside two different
    solids are two violations); ``describe(i)`` words the violation at sample ``i``.
    """

    kind: str
    mask: NDArray[np.bool_]
    severity: NDArray[np.float64]
    subject: NDArray[np.int64] | None
    describe: Callable[[int], str]


# A check looks at one track and reports flags, one per sample. Moving obstacles are not
# checked this way: their check (``_dynamic_obstacles``) looks at the closest approach
# within each time step, like separation, so it is applied in ``_report``.
_Check = Callable[[Any, _Track], _Flags]


def _outside_domain(env, track: _Track) -> _Flags:
    lo, hi = env.bounds[:, 0], env.bounds[:, 1]
    below = np.maximum(lo - track.points, 0.0)
    above = np.maximum(track.points - hi, 0.0)
    distance = np.linalg.norm(below + above, axis=1)

    def describe(i: int) -> str:
        sides = [f"{a} < {a}_min = {lo[k]:g} m" for k, a in enumerate("xyz") if below[i, k] > 0]
        sides += [f"{a} > {a}_max = {hi[k]:g} m" for k, a in enumerate("xyz") if above[i, k] > 0]
        return f"outside the domain by {distance[i]:.2f} m ({', '.join(sides)})"

    return _Flags("outside_domain", ~track.in_domain, -distance, None, describe)


def _below_seabed(env, track: _Track) -> _Flags:
    def describe(i: int) -> str:
        z = track.points[i, 2]
        return (
            f"{-track.altitude[i]:.2f} m below the seabed "
            f"(z = {z:.2f} m, seabed at {z - track.altitude[i]:.2f} m)"
        )

    return _Flags("below_seabed", track.altitude < 0.0, track.altitude, None, describe)


def _inside_solid(env, track: _Track) -> _Flags:
    names, kinds = env.obstacles.names, env.obstacles.kinds

    def describe(i: int) -> str:
        k = int(track.nearest[i])
        return f"inside {kinds[k]} {names[k]!r} by {-track.clearance[i]:.2f} m"

    return _Flags("inside_solid", track.clearance < 0.0, track.clearance, track.nearest, describe)


#: Checks of where each sample is, applied to planned paths and executed tracks alike.
_POSITION_CHECKS: tuple[_Check, ...] = (_outside_domain, _below_seabed, _inside_solid)


def _below_band(track: _Track, envelope: Envelope) -> _Flags:
    floor = envelope.altitude_floor

    def describe(i: int) -> str:
        return (
            f"altitude {track.altitude[i]:.2f} m, below the band's lower edge "
            f"{envelope.altitude_min:g} m by more than the tolerance "
            f"{envelope.altitude_tolerance:g} m"
        )

    # An infinite tolerance checks no band (below the seabed is below_seabed's).
    checked = math.isfinite(envelope.altitude_tolerance)
    mask = (track.altitude < floor) & checked
    return _Flags("below_altitude_band", mask, track.altitude, None, describe)


def _unflyable(radius: NDArray, climb: NDArray, envelope: Envelope) -> tuple[_Flags, _Flags]:
    """Stretches turning tighter or climbing steeper than the vehicle can at cruise speed."""

    def describe_turn(i: int) -> str:
        return (
            f"turning radius {radius[i]:.2f} m, tighter than the vehicle's "
            f"{envelope.turn_radius:.2f} m at cruise speed"
        )

    def describe_climb(i: int) -> str:
        return (
            f"climb |dz/ds| = {climb[i]:.3f}, steeper than the vehicle's "
            f"{envelope.climb:.3f} at cruise speed"
        )

    return (
        _Flags("turn_too_tight", radius < envelope.turn_radius, radius, None, describe_turn),
        _Flags("climb_too_steep", climb > envelope.climb, -climb, None, describe_climb),
    )


def _envelopes(envelopes, n: int) -> list[Envelope]:
    if envelopes is None:
        return [Envelope()] * n
    envelopes = list(envelopes)
    if len(envelopes) != n:
        raise ValueError(f"{len(envelopes)} envelopes for {n} AUVs")
    return envelopes


def _current_flags(track: _Track, timing: PathTiming, speed: float) -> _Flags:
    """Segments on which the current leaves no forward ground speed (flagged at their start)."""
    n = track.points.shape[0]
    margin = np.full(n, np.inf)
    margin[:-1] = timing.margin
    # Padded to one row per sample; the last sample starts no segment.
    c = np.zeros((n, 3))
    c[:-1] = timing.current
    tangent = np.zeros((n, 3))
    dp = np.diff(track.points, axis=0)
    ds = np.linalg.norm(dp, axis=1)
    tangent[:-1] = np.divide(dp, ds[:, None], out=np.zeros_like(dp), where=ds[:, None] > 0)

    def describe(i: int) -> str:
        return (
            f"current {np.linalg.norm(c[i]):.2f} m/s ({np.dot(c[i], tangent[i]):+.2f} m/s "
            f"along the path) leaves no forward ground speed at cruise speed {speed:g} m/s"
        )

    return _Flags("current_infeasible", margin <= 0.0, margin, None, describe)


def _runs(mask: NDArray[np.bool_], severity: NDArray, subject: NDArray | None = None):
    """Worst index and length of each maximal run of True in ``mask`` (split by subject).

    Returns
    -------
    worst : ndarray of int, shape (R,)
        Index of the lowest ``severity`` in each run.
    count : ndarray of int, shape (R,)
        Length of each run.
    """
    mask = np.asarray(mask, dtype=bool)
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    starts = np.ones(idx.size, dtype=bool)
    starts[1:] = np.diff(idx) > 1
    if subject is not None:
        sub = np.asarray(subject)[idx]
        starts[1:] |= sub[1:] != sub[:-1]
    run = np.cumsum(starts) - 1
    order = np.lexsort((severity[idx], run))
    first = np.flatnonzero(np.r_[True, np.diff(run[order]) > 0])
    return idx[order[first]], np.bincount(run)


def _violations_from(track: _Track, flags: _Flags) -> list[Violation]:
    worst, count = _runs(flags.mask, flags.severity, flags.subject)
    return [
        Violation(
            auv=track.name,
            kind=flags.kind,
            t=float(track.t[i]),
            position=tuple(float(v) for v in track.points[i]),
            detail=flags.describe(int(i)),
            count=int(n),
        )
        for i, n in zip(worst, count, strict=True)
    ]


# --- separation on a common time grid -----------------------------------------------------------


def _positions_on_grid(grid: NDArray, t: NDArray, points: NDArray) -> NDArray:
    """Positions at ``grid`` times, linear between samples, held before start and after end."""
    return np.stack([np.interp(grid, t, points[:, k]) for k in range(3)], axis=-1)


def _separation(
    names: Sequence[str], grid: NDArray, positions: NDArray, d_safe: float
) -> tuple[list[Violation], float]:
    """Pairs closer than ``d_safe`` on the time grid, and the fleet's least separation.

    Within each grid step both AUVs move linearly, so the closest approach of their relative
    motion over the step is found in closed form; a step is violating when that minimum is
    below ``d_safe``. This also catches a brief approach between two grid times.
    """
    violations: list[Violation] = []
    least = math.inf
    m = len(names)
    for i in range(m):
        for j in range(i + 1, m):
            rel = positions[i] - positions[j]
            if grid.size == 1:
                s = np.zeros(1)
                closest = np.linalg.norm(rel, axis=1)
                step = np.zeros(1)
            else:
                a, b = rel[:-1], np.diff(rel, axis=0)
                bb = np.sum(b * b, axis=1)
                s = np.clip(-np.sum(a * b, axis=1) / np.where(bb > 0, bb, 1.0), 0.0, 1.0) * (bb > 0)
                closest = np.linalg.norm(a + s[:, None] * b, axis=1)
                step = np.diff(grid)
            least = min(least, float(np.min(closest)))
            worst, count = _runs(closest < d_safe, closest)
            for k, n in zip(worst, count, strict=True):
                p = positions[i, k]
                if grid.size > 1:
                    p = p + s[k] * (positions[i, k + 1] - positions[i, k])
                violations.append(
                    Violation(
                        auv=names[i],
                        kind="separation",
                        t=float(grid[k] + s[k] * step[k]),
                        position=tuple(float(v) for v in p),
                        detail=f"{closest[k]:.2f} m from {names[j]} (d_safe {d_safe:g} m)",
                        other=names[j],
                        count=int(n),
                    )
                )
    return violations, least


def _time_grid(t0: float, t1: float, step: float) -> NDArray[np.float64]:
    if not (t1 > t0) or not math.isfinite(step):
        return np.array([t0])
    n = math.ceil((t1 - t0) / step - 1e-9)
    return t0 + step * np.arange(n + 1)


# --- moving obstacles ---------------------------------------------------------------------------


def _lerp(tq: NDArray, t: NDArray, values: NDArray, *, last: bool) -> NDArray:
    """``values`` (K, ...) at times ``tq``, linear in time between the non-decreasing ``t``.

    ``tq`` must lie in [t[0], t[-1]]. At a repeated time stamp (a jump) the last of its
    values is taken when ``last``, else the first.
    """
    if t.size == 1:
        return np.repeat(values[:1], tq.size, axis=0)
    side = "right" if last else "left"
    i = np.clip(np.searchsorted(t, tq, side=side) - 1, 0, t.size - 2)
    dt = t[i + 1] - t[i]
    out = np.full(tq.shape, 1.0 if last else 0.0)
    frac = np.divide(tq - t[i], dt, out=out, where=dt > 0.0)
    frac = np.clip(frac, 0.0, 1.0).reshape((-1,) + (1,) * (values.ndim - 1))
    return values[i] + frac * (values[i + 1] - values[i])


def _common_times(
    track: _Track, obstacles: ObstacleTracks, lo: float, hi: float, step: float
) -> tuple[NDArray, NDArray, NDArray]:
    """Checked times in [lo, hi], with the AUV's and every obstacle's position at each.

    The times are the AUV's samples, the obstacles' time stamps and a uniform grid of
    ``step``, so that both move linearly between consecutive times, and no two are more
    than ``step`` apart. A sample or stamp keeps its own position exactly. At one time,
    grid times come first, then the AUV's samples (the obstacles as they arrive there),
    then the obstacles' stamps (the AUV as it leaves): a jump (a repeated time stamp) of
    either is then one zero-length step, checked as swept like any other.
    """
    mine = (track.t >= lo) & (track.t <= hi)
    t_auv, p_auv = track.t[mine], track.points[mine]
    theirs = (obstacles.t >= lo) & (obstacles.t <= hi)
    t_obs, p_obs = obstacles.t[theirs], obstacles.positions[theirs]
    grid = np.unique(np.r_[np.minimum(_time_grid(lo, hi, step), hi), hi])
    times = np.concatenate([grid, t_auv, t_obs])
    group = np.repeat([0, 1, 2], [grid.size, t_auv.size, t_obs.size])
    auv = np.concatenate(
        [
            _lerp(grid, track.t, track.points, last=False),
            p_auv,
            _lerp(t_obs, track.t, track.points, last=True),
        ]
    )
    obs = np.concatenate(
        [
            _lerp(grid, obstacles.t, obstacles.positions, last=False),
            _lerp(t_auv, obstacles.t, obstacles.positions, last=False),
            p_obs,
        ]
    )
    order = np.lexsort((group, times))
    times, auv, obs = times[order], auv[order], obs[order]
    # The same time from two sources (a grid time on a sample, a stamp on a sample) is one
    # checked time, unless a track jumps there.
    same = (np.diff(times) <= _SAME_TIME * max(1.0, abs(hi))) & (
        np.all(np.abs(np.diff(auv, axis=0)) <= _SAME_PLACE, axis=1)
        & np.all(np.abs(np.diff(obs, axis=0)) <= _SAME_PLACE, axis=(1, 2))
    )
    keep = np.r_[True, ~same]
    return times[keep], auv[keep], obs[keep]


def _dynamic_obstacles(
    tracks: Sequence[_Track], obstacles: ObstacleTracks, step: float
) -> tuple[list[Violation], float]:
    """AUVs inside a moving sphere, and the least distance from an AUV to a sphere's surface.

    Each AUV is checked over the part of its own track's time span that the obstacles'
    track covers. Between consecutive checked times both move linearly, so the closest
    approach of their relative motion is found in closed form, as for separation; a step
    is violating when it comes closer than the radius. This catches a pass between two
    samples, however fast.
    """
    violations: list[Violation] = []
    least = math.inf
    n = len(obstacles.names)
    if n == 0:
        return violations, least
    for tr in tracks:
        lo = max(float(tr.t[0]), float(obstacles.t[0]))
        hi = min(float(tr.t[-1]), float(obstacles.t[-1]))
        if lo > hi:
            continue
        times, auv, obs = _common_times(tr, obstacles, lo, hi, step)
        rel = auv[:, None, :] - obs  # (M, N, 3)
        if times.size == 1:
            s = np.zeros((1, n))
            closest = np.linalg.norm(rel, axis=2)
            dt, d_auv, d_obs = np.zeros(1), np.zeros((1, 3)), np.zeros((1, n, 3))
        else:
            a, b = rel[:-1], np.diff(rel, axis=0)
            bb = np.sum(b * b, axis=2)
            s = np.clip(-np.sum(a * b, axis=2) / np.where(bb > 0, bb, 1.0), 0.0, 1.0) * (bb > 0)
            closest = np.linalg.norm(a + s[:, :, None] * b, axis=2)
            dt, d_auv, d_obs = np.diff(times), np.diff(auv, axis=0), np.diff(obs, axis=0)
        gap = closest - obstacles.radii  # (M-1, N), negative inside
        least = min(least, float(np.min(gap)))
        for k, name in enumerate(obstacles.names):
            worst, count = _runs(gap[:, k] < 0.0, gap[:, k])
            for i, runs in zip(worst, count, strict=True):
                f = s[i, k]
                p = auv[i] + f * d_auv[i]
                c = obs[i, k] + f * d_obs[i, k]
                violations.append(
                    Violation(
                        auv=tr.name,
                        kind="dynamic_obstacle",
                        t=float(times[i] + f * dt[i]),
                        position=tuple(float(v) for v in p),
                        detail=(
                            f"inside moving obstacle {name!r} by {-gap[i, k]:.2f} m "
                            f"(radius {obstacles.radii[k]:g} m, centre at "
                            f"({c[0]:.1f}, {c[1]:.1f}, {c[2]:.1f}))"
                        ),
                        other=name,
                        count=int(runs),
                    )
                )
    return violations, least


# --- the public validators --------------------------------------------------------------------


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
    tracks: list[_Track],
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
    positions = np.stack([_positions_on_grid(grid, tr.t, tr.points) for tr in tracks])
    sep, min_sep = _separation(names, grid, positions, d_safe)
    hits, min_obs = [], math.inf
    if obstacles is not None:
        hits, min_obs = _dynamic_obstacles(tracks, obstacles, time_step)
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

    envelopes = _envelopes(envelopes, n)
    tracks: list[_Track] = []
    violations: list[Violation] = []
    arrival: dict[str, float] = {}
    flyable: dict[str, dict[str, float]] = {}
    fastest = 0.0
    for cp, speed, name, envelope in zip(control_points, speeds, names, envelopes, strict=True):
        spline = path_spline(cp)
        u, points = dense_samples(spline, max_spacing)
        timing = path_timing(env, points, float(speed))
        track = _query_track(env, name, timing.t, points)
        tracks.append(track)
        for check in _POSITION_CHECKS:
            violations += _violations_from(track, check(env, track))
        violations += _violations_from(track, _below_band(track, envelope))
        radius, climb = turn_radius(spline, u), climb_ratio(spline, u)
        if unflyable_violations:
            for flags in _unflyable(radius, climb, envelope):
                violations += _violations_from(track, flags)
        flyable[name] = flyable_summary(radius, climb, envelope)
        current = _current_flags(track, timing, float(speed))
        violations += _violations_from(track, current)
        arrival[name] = math.inf if current.mask.any() else float(timing.t[-1])
        dt = np.diff(timing.t)
        ds = np.linalg.norm(np.diff(points, axis=0), axis=1)
        moving = dt > 0
        if moving.any():
            fastest = max(fastest, float(np.max(ds[moving] / dt[moving])))

    step = _time_step(time_step, max_spacing, fastest)
    end = max(float(tr.t[-1]) for tr in tracks)
    grid = _time_grid(0.0, end, step)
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
    spheres = None if obstacles is None else _as_obstacle_tracks(obstacles)
    envelopes = _envelopes(envelopes, n)
    tracks: list[_Track] = []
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
        track = _query_track(env, name, dense_t, dense_p)
        tracks.append(track)
        for check in _POSITION_CHECKS:
            violations += _violations_from(track, check(env, track))
        violations += _violations_from(track, _below_band(track, envelope))
        arrival[name] = float(t[-1])

    step = _time_step(time_step, max_spacing, fastest)
    start = min(float(tr.t[0]) for tr in tracks)
    end = max(float(tr.t[-1]) for tr in tracks)
    grid = _time_grid(start, end, step)
    return _report(
        tracks, violations, arrival, grid, d_safe, step, obstacles=spheres, envelopes=envelopes
    )
