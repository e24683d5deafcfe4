"""Per-sample checks of one AUV's track, and the runs of violating samples they find.

Each check looks at one :class:`Track` (dense samples with the environment's answers at
each) and returns :class:`Flags`, one per sample; :func:`violations_from` turns each maximal
run of flagged samples of one subject into one :class:`~auvfleet.validation.report.Violation`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auvfleet.validation.envelope import Envelope
from auvfleet.validation.report import Violation
from auvfleet.validation.timing import PathTiming

__all__ = [
    "POSITION_CHECKS",
    "Check",
    "Flags",
    "Track",
    "below_band_flags",
    "current_flags",
    "envelopes_per_auv",
    "query_track",
    "unflyable_flags",
    "violating_runs",
    "violations_from",
]


@dataclass(frozen=True)
class Track:
    """One AUV's dense samples with the environment's answers at each of them."""

    name: str
    t: NDArray[np.float64]
    points: NDArray[np.float64]
    in_domain: NDArray[np.bool_]
    altitude: NDArray[np.float64]
    clearance: NDArray[np.float64]
    nearest: NDArray[np.int64]


def query_track(env, name: str, t: NDArray, points: NDArray) -> Track:
    clearance, nearest = env.obstacles.clearance_and_nearest(points)
    return Track(
        name=name,
        t=t,
        points=points,
        in_domain=np.asarray(env.in_domain(points)),
        altitude=np.asarray(env.altitude(points), dtype=np.float64),
        clearance=np.asarray(clearance, dtype=np.float64),
        nearest=np.asarray(nearest, dtype=np.int64),
    )


@dataclass(frozen=True)
class Flags:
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
# checked this way: their check (``dynamic_obstacle_violations``) looks at the closest approach
# within each time step, like separation, so the validators apply it to the whole fleet.
Check = Callable[[Any, Track], Flags]


def _outside_domain(env, track: Track) -> Flags:
    lo, hi = env.bounds[:, 0], env.bounds[:, 1]
    below = np.maximum(lo - track.points, 0.0)
    above = np.maximum(track.points - hi, 0.0)
    distance = np.linalg.norm(below + above, axis=1)

    def describe(i: int) -> str:
        sides = [f"{a} < {a}_min = {lo[k]:g} m" for k, a in enumerate("xyz") if below[i, k] > 0]
        sides += [f"{a} > {a}_max = {hi[k]:g} m" for k, a in enumerate("xyz") if above[i, k] > 0]
        return f"outside the domain by {distance[i]:.2f} m ({', '.join(sides)})"

    return Flags("outside_domain", ~track.in_domain, -distance, None, describe)


def _below_seabed(env, track: Track) -> Flags:
    def describe(i: int) -> str:
        z = track.points[i, 2]
        return (
            f"{-track.altitude[i]:.2f} m below the seabed "
            f"(z = {z:.2f} m, seabed at {z - track.altitude[i]:.2f} m)"
        )

    return Flags("below_seabed", track.altitude < 0.0, track.altitude, None, describe)


def _inside_solid(env, track: Track) -> Flags:
    names, kinds = env.obstacles.names, env.obstacles.kinds

    def describe(i: int) -> str:
        k = int(track.nearest[i])
        return f"inside {kinds[k]} {names[k]!r} by {-track.clearance[i]:.2f} m"

    return Flags("inside_solid", track.clearance < 0.0, track.clearance, track.nearest, describe)


#: Checks of where each sample is, applied to planned paths and executed tracks alike.
POSITION_CHECKS: tuple[Check, ...] = (_outside_domain, _below_seabed, _inside_solid)


def below_band_flags(track: Track, envelope: Envelope) -> Flags:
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
    return Flags("below_altitude_band", mask, track.altitude, None, describe)


def unflyable_flags(radius: NDArray, climb: NDArray, envelope: Envelope) -> tuple[Flags, Flags]:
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
        Flags("turn_too_tight", radius < envelope.turn_radius, radius, None, describe_turn),
        Flags("climb_too_steep", climb > envelope.climb, -climb, None, describe_climb),
    )


def envelopes_per_auv(envelopes, n: int) -> list[Envelope]:
    if envelopes is None:
        return [Envelope()] * n
    envelopes = list(envelopes)
    if len(envelopes) != n:
        raise ValueError(f"{len(envelopes)} envelopes for {n} AUVs")
    return envelopes


def current_flags(track: Track, timing: PathTiming, speed: float) -> Flags:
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

    return Flags("current_infeasible", margin <= 0.0, margin, None, describe)


def violating_runs(mask: NDArray[np.bool_], severity: NDArray, subject: NDArray | None = None):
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


def violations_from(track: Track, flags: Flags) -> list[Violation]:
    worst, count = violating_runs(flags.mask, flags.severity, flags.subject)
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
