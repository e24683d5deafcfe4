"""The route an AUV follows during a mission: its reference path and local goals.

A :class:`Route` is a timed reference path (the smoothed global path, or the last re-plan
of it) with its segmentation points (:mod:`auvfleet.mission.segmentation`), the local
goals the DWA pursues in turn. The geometry here — the distance of a point to a path and
how far along the path it is (:func:`polyline_distance`), and whether the rest of a route
runs into a predicted obstacle (:func:`route_conflict`) — is what the mission's
deviation, progress and re-planning checks read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auvfleet._polyline import arc_length, points_at
from auvfleet.mission.segmentation import segmentation_indices
from auvfleet.scenario.model import Scenario

__all__ = [
    "Route",
    "initial_heading",
    "path_length",
    "polyline_distance",
    "reference_route",
    "route_conflict",
]


@dataclass
class Route:
    """The path an AUV is following and its local goals.

    Attributes
    ----------
    points : ndarray, shape (S, 3)
        Samples of the reference path [m].
    t : ndarray, shape (S,)
        Mission time of each sample [s].
    seg_idx : ndarray of int, shape (K,)
        Indices into ``points`` of the segmentation points (the local goals), the last one
        the goal.
    arc : ndarray, shape (S,)
        Cumulative length along ``points`` [m].
    segment : int
        The local goal being pursued (an index into ``seg_idx``).
    """

    points: np.ndarray
    t: np.ndarray
    seg_idx: np.ndarray
    arc: np.ndarray
    segment: int = 0

    @property
    def length(self) -> float:
        """Length of the route [m]."""
        return float(self.arc[-1])

    @property
    def local_goal(self) -> np.ndarray:
        """The local goal being pursued (3,) [m]."""
        return self.points[self.seg_idx[self.segment]]

    @property
    def next_goal(self) -> np.ndarray | None:
        """The local goal after this one (None while pursuing the last)."""
        if self.segment >= len(self.seg_idx) - 1:
            return None
        return self.points[self.seg_idx[self.segment + 1]]


def reference_route(env, points, t, scenario: Scenario) -> Route:
    """The :class:`Route` along ``points`` (S, 3) [m] timed ``t`` (S,) [s], with the
    segmentation points of the scenario's ``[mission]`` spacing."""
    m = scenario.mission
    idx = segmentation_indices(
        env,
        points,
        t,
        spacing=m.segment_spacing,
        alpha=m.segment_alpha,
        density_max=scenario.density_max,
    )
    arc = arc_length(points)
    return Route(np.asarray(points, np.float64), np.asarray(t, np.float64), idx, arc)


def polyline_distance(points, line) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each of ``points`` (N, 3) to the polyline ``line`` (S, 3), and the
    arc-length position of the nearest point on it (N,) [m]."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    a = line[:-1]
    ab = line[1:] - a
    ll = np.einsum("ij,ij->i", ab, ab)
    s = np.einsum("nij,ij->ni", p[:, None] - a[None], ab) / np.maximum(ll, 1e-12)
    s = np.clip(s, 0.0, 1.0)
    q = a[None] + s[..., None] * ab[None]
    d = np.linalg.norm(p[:, None] - q, axis=-1)
    k = np.argmin(d, axis=1)
    arc = np.concatenate([[0.0], np.cumsum(np.sqrt(ll))])
    rows = np.arange(p.shape[0])
    return d[rows, k], arc[k] + s[rows, k] * np.sqrt(ll[k])


def initial_heading(points: np.ndarray) -> float:
    """Yaw [rad] from the first point of a path towards the first point more than 1 m
    away horizontally (0 when there is none)."""
    for k in range(1, points.shape[0]):
        d = points[k] - points[0]
        if math.hypot(d[0], d[1]) > 1.0:
            return math.atan2(d[1], d[0])
    return 0.0


def path_length(points: np.ndarray) -> float:
    """Length of the polyline ``points`` (S, 3) [m]."""
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def route_conflict(route: Route, arc0: float, speed: float, forecast, within: float) -> str | None:
    """The obstacle the rest of ``route``, flown from arc length ``arc0`` [m] at
    ``speed`` [m/s], is predicted to run into within ``within`` seconds — its centre
    closer than radius + σ, a collision course — or None.

    ``forecast`` is a :class:`~auvfleet.planning.moving.PredictedObstacles`.
    """
    tau = forecast.times[forecast.times <= within]
    arc = np.minimum(arc0 + speed * tau, route.length)
    pts = points_at(route.points, route.arc, arc)
    gap = forecast.gaps_each(pts, tau).min(axis=0)  # per obstacle
    j = int(np.argmin(gap)) if gap.size else -1
    if j < 0 or gap[j] >= 0.0:
        return None
    return forecast.name(j)
