"""Moving obstacles (spheres on a time-stamped track) checked against time-stamped AUV tracks."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auvfleet.validation.report import Violation
from auvfleet.validation.sample_checks import Track, violating_runs
from auvfleet.validation.separation import time_grid

__all__ = ["ObstacleTracks", "as_obstacle_tracks", "dynamic_obstacle_violations"]

# Checked times of the moving-obstacle check closer than this (relative to the time scale)
# with positions closer than _SAME_PLACE [m] are merged into one.
_SAME_TIME = 1e-12
_SAME_PLACE = 1e-9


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


def as_obstacle_tracks(obstacles: Any) -> ObstacleTracks:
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
    track: Track, obstacles: ObstacleTracks, lo: float, hi: float, step: float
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
    grid = np.unique(np.r_[np.minimum(time_grid(lo, hi, step), hi), hi])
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


def dynamic_obstacle_violations(
    tracks: Sequence[Track], obstacles: ObstacleTracks, step: float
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
            worst, count = violating_runs(gap[:, k] < 0.0, gap[:, k])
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
