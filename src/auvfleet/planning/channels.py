"""Critical channels: the Voronoi channels between obstacles of IMOPSO's boundary injection.

Sun & Lv 2025, §3.1.3 ("Boundary particle injection"), restated in docs/model.md:

1. build the 2-D Voronoi diagram of the obstacle centres (solids and seamount tops);
2. for every Voronoi edge e between obstacles i and j, W(e) = the least free width across
   the edge; keep E_critical = {e : W_safe ≤ W(e) ≤ 2·W_safe} (narrow but passable);
3. score candidate points x on those edges, S(x) = w1/W(x) + w2·ρ_obs(x) + w3·‖c(x)‖,
   w1 + w2 + w3 = 1, and let the best-scoring points seed injected particles;
4. clamp the vertical coordinate into the terrain band,
   z = max(H(x, y) + Δh_min, min(z_raw, H(x, y) + Δh_max));
5. adapt the weights between planning runs, w_j ← w_j + η·∂J/∂w_j.

This module does steps 1 and 2; :mod:`auvfleet.planning.channel_injection` scores the
channel points, routes the injected particles through them and adapts the weights (steps
3 to 5).

Decisions of this module (the paper gives the formulas, not these details):

- **Obstacle footprints.** The diagram is horizontal, so every obstacle is reduced to its
  footprint in the (x, y) plane. A cylinder is its disc and a cuboid its rectangle, over the
  full water column (their tops are ignored: the 2-D diagram cannot see them, and a path
  that passes over a low reef is still free to do so — the injected knots only *seed* the
  swarm). A seamount is not a solid but terrain; its footprint is the region where it
  pushes an AUV at the *navigable height* z_nav below the minimum altitude,
  {H_peak(x, y) ≥ z_nav − Δh_min}, which for the Gaussian of §2.1 is the ellipse with
  semi-axes σ·sqrt(2·ln(h / (z_nav − Δh_min))). A seamount whose top stays below
  z_nav − Δh_min blocks nothing at that height and is left out of the diagram. z_nav
  defaults to the lowest start or goal height of the fleet (the seamounts that would push
  *any* AUV out of its band at its cruise height count), Δh_min to the fleet's largest.
- **Width.** The paper's W(e) = min_{x∈e} (‖x − o_i‖ + ‖x − o_j‖) measures between
  centres, which ignores the obstacles' size. Here the free gap at a point x of the edge is
  W(x) = d_i(x) + d_j(x), the sum of the horizontal distances from x to the two
  footprints (signed: negative inside), and W(e) = min over the edge. For two discs this is
  exactly ‖o_i − o_j‖ − R_i − R_j (the minimum lies where the edge crosses the segment
  between the centres, which is always one of the sample points when it lies on the
  clipped edge); for rectangles d is the exact box distance; for a seamount ellipse it is
  the radial distance to the ellipse, exact for a round seamount and an over-estimate of at
  most a few per cent for the elongated ones of the default scene.
- **Ridge clipping.** Four far points around the domain make every ridge between two
  obstacles finite; ridges are then clipped to the domain box (Liang–Barsky). Ridges
  between an obstacle and a far point (obstacle-to-wall gaps) are not channels.
- **W_safe** defaults to 2·(d_safe + δ_min) (:func:`default_w_safe`, 16 m in the default
  scene): the AUV keeps the threat band δ_min plus the fleet's safety distance d_safe on
  both sides. 2·W_safe = 32 m is then the widest channel still called "narrow".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import Voronoi

from auvfleet.environment.environment import Environment

__all__ = [
    "ChannelObstacles",
    "CriticalChannels",
    "channel_obstacles",
    "critical_channels",
    "default_nav_height",
    "default_w_safe",
    "problem_channels",
]

#: Footprint kinds of :class:`ChannelObstacles`.
KINDS = ("cylinder", "cuboid", "seamount")
_CYL, _CUB, _SEA = 0, 1, 2


# --- obstacles as footprints ----------------------------------------------------------------


@dataclass(frozen=True)
class ChannelObstacles:
    """Horizontal footprints of the obstacles that span the Voronoi diagram.

    Attributes
    ----------
    names : tuple of str
        Solid names, and ``seamount-<k>`` for seamount k (1-based, scenario order).
    kinds : tuple of str
        ``"cylinder"``, ``"cuboid"`` or ``"seamount"`` per obstacle.
    centers : ndarray, shape (n, 2)
        Footprint centres (x, y) [m]: the Voronoi sites.
    half_sizes : ndarray, shape (n, 2)
        Radius twice (cylinder), half side lengths (cuboid) or ellipse semi-axes
        (seamount at the navigable height) [m].
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    centers: NDArray[np.float64]
    half_sizes: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.names)

    def distance(self, xy: ArrayLike) -> NDArray[np.float64]:
        """Signed horizontal distance [m] from ``xy`` (..., 2) to every footprint, (..., n).

        Negative inside. Exact for discs and rectangles; for an ellipse the distance along
        the ray from its centre, ‖x − c‖·(1 − 1/r_e) with r_e = ‖((x − c)/a)‖, which is exact
        for a circle and never below the Euclidean distance outside.
        """
        p = np.asarray(xy, dtype=np.float64)[..., None, :2]
        delta = p - self.centers
        half = self.half_sizes
        radial = np.linalg.norm(delta, axis=-1)
        code = np.array([KINDS.index(k) for k in self.kinds], dtype=np.int64)
        # Disc.
        d_cyl = radial - half[:, 0]
        # Rectangle: the signed box distance.
        q = np.abs(delta) - half
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
        d_cub = outside + np.minimum(np.max(q, axis=-1), 0.0)
        # Ellipse, radially.
        r_e = np.linalg.norm(delta / np.maximum(half, 1e-12), axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            d_sea = np.where(r_e > 0.0, radial * (1.0 - 1.0 / r_e), -np.min(half, axis=-1))
        return np.where(code == _CYL, d_cyl, np.where(code == _CUB, d_cub, d_sea))


def default_nav_height(settings: Any) -> float:
    """The navigable height z_nav [m]: the lowest start or goal height of the fleet.

    ``settings`` is a :class:`~auvfleet.planning.objectives.FleetSettings` (or anything with
    ``starts`` and ``goals`` arrays (M, 3)).
    """
    return float(min(np.min(settings.starts[:, 2]), np.min(settings.goals[:, 2])))


def default_w_safe(settings: Any) -> float:
    """W_safe = 2·(d_safe + δ_min) [m]: threat band and safety distance on both sides.

    ``settings`` is a :class:`~auvfleet.planning.objectives.FleetSettings` (or anything with
    ``d_safe`` and ``delta_min``).
    """
    return 2.0 * (float(settings.d_safe) + float(settings.delta_min))


def channel_obstacles(
    env: Environment,
    seamounts: Sequence[Any] = (),
    nav_height: float | None = None,
    altitude_min: float = 0.0,
) -> ChannelObstacles:
    """The footprints of ``env``'s solids and of the seamounts that block at ``nav_height``.

    Parameters
    ----------
    env : Environment
        The scene; its cylinders and cuboids are taken as they are.
    seamounts : sequence
        The scenario's seamounts (objects with ``center`` (x, y) [m], ``height`` h [m] and
        ``sigma`` (σx, σy) [m], e.g. ``scenario.seamounts`` or
        :class:`~auvfleet.environment.terrain.SeamountShape`). The Environment does not keep
        them, so they are passed explicitly.
    nav_height : float, optional
        z_nav [m]. Without it, seamounts are left out.
    altitude_min : float
        Δh_min [m]: a seamount blocks where H_peak ≥ z_nav − Δh_min.
    """
    names: list[str] = []
    kinds: list[str] = []
    centers: list[tuple[float, float]] = []
    halves: list[tuple[float, float]] = []
    for c in env.obstacles.cylinders:
        names.append(c.name)
        kinds.append("cylinder")
        centers.append((float(c.center[0]), float(c.center[1])))
        halves.append((float(c.radius), float(c.radius)))
    for c in env.obstacles.cuboids:
        names.append(c.name)
        kinds.append("cuboid")
        centers.append((c.corner[0] + 0.5 * c.size[0], c.corner[1] + 0.5 * c.size[1]))
        halves.append((0.5 * c.size[0], 0.5 * c.size[1]))
    if nav_height is not None:
        level = float(nav_height) - float(altitude_min)
        for k, m in enumerate(seamounts):
            h = float(m.height)
            if level <= 0.0 or h <= level:
                continue  # the whole seamount lies below the navigable level
            scale = np.sqrt(2.0 * np.log(h / level))
            names.append(f"seamount-{k + 1}")
            kinds.append("seamount")
            centers.append((float(m.center[0]), float(m.center[1])))
            halves.append((float(m.sigma[0]) * scale, float(m.sigma[1]) * scale))
    return ChannelObstacles(
        tuple(names),
        tuple(kinds),
        np.array(centers, dtype=np.float64).reshape(-1, 2),
        np.array(halves, dtype=np.float64).reshape(-1, 2),
    )


# --- critical channels ----------------------------------------------------------------------


@dataclass(frozen=True)
class CriticalChannels:
    """The Voronoi ridges between obstacles, their widths, and which of them are critical.

    Every array covers *all* finite ridges between two obstacles (clipped to the domain);
    ``critical`` selects E_critical. Ridge r separates ``obstacles`` ``pairs[r, 0]`` and
    ``pairs[r, 1]``.

    Attributes
    ----------
    obstacles : ChannelObstacles
        The Voronoi sites and their footprints.
    segments : ndarray, shape (R, 2, 2)
        Ridge end points (x, y) [m], clipped to the domain.
    pairs : ndarray of int, shape (R, 2)
        The two obstacles each ridge separates.
    widths : ndarray, shape (R,)
        W(e), the least free width across the ridge [m].
    points : ndarray, shape (R, K, 2)
        Sample points along each ridge [m], in order from ``segments[r, 0]``.
    point_widths : ndarray, shape (R, K)
        W(x), the free gap between the two obstacles at each sample [m].
    point_free : ndarray of bool, shape (R, K)
        The sample lies outside every footprint.
    critical : ndarray of bool, shape (R,)
        W_safe ≤ W(e) ≤ 2·W_safe.
    w_safe : float
        W_safe [m].
    nav_height : float or None
        z_nav [m] the seamount footprints were taken at.
    """

    obstacles: ChannelObstacles
    segments: NDArray[np.float64]
    pairs: NDArray[np.int64]
    widths: NDArray[np.float64]
    points: NDArray[np.float64]
    point_widths: NDArray[np.float64]
    point_free: NDArray[np.bool_]
    critical: NDArray[np.bool_]
    w_safe: float
    nav_height: float | None

    @property
    def n_ridges(self) -> int:
        """Ridges between two obstacles (critical or not)."""
        return int(self.widths.size)

    @property
    def n_critical(self) -> int:
        """Ridges in E_critical."""
        return int(np.count_nonzero(self.critical))

    def critical_segments(self) -> NDArray[np.float64]:
        """End points (n_critical, 2, 2) [m] of the critical ridges."""
        return self.segments[self.critical]

    def candidate_points(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray]:
        """The free sample points of the critical ridges.

        Returns
        -------
        xy : ndarray, shape (N, 2)
            Points [m].
        width : ndarray, shape (N,)
            W(x) at each point [m].
        ridge : ndarray of int, shape (N,)
            Index of each point's ridge (into the all-ridge arrays).
        """
        keep = self.point_free & self.critical[:, None]
        ridge = np.broadcast_to(np.arange(self.n_ridges)[:, None], keep.shape)[keep]
        return self.points[keep], self.point_widths[keep], ridge

    def distance_to_critical(self, xy: ArrayLike) -> NDArray[np.float64]:
        """Horizontal distance [m] from ``xy`` (..., 2) to the nearest critical ridge.

        ``inf`` where there is no critical ridge.
        """
        p = np.asarray(xy, dtype=np.float64)[..., :2]
        seg = self.critical_segments()
        if seg.shape[0] == 0:
            return np.full(p.shape[:-1], np.inf)
        a, b = seg[:, 0], seg[:, 1]
        ab = b - a
        t = np.einsum("...rk,rk->...r", p[..., None, :] - a, ab) / np.maximum(
            np.einsum("rk,rk->r", ab, ab), 1e-24
        )
        foot = a + np.clip(t, 0.0, 1.0)[..., None] * ab
        return np.min(np.linalg.norm(p[..., None, :] - foot, axis=-1), axis=-1)


def critical_channels(
    env: Environment,
    seamounts: Sequence[Any] = (),
    w_safe: float = 16.0,
    *,
    nav_height: float | None = None,
    altitude_min: float = 3.0,
    n_samples: int = 16,
    obstacles: ChannelObstacles | None = None,
) -> CriticalChannels:
    """The Voronoi critical channels of a scene (Sun & Lv 2025 §3.1.3).

    Parameters
    ----------
    env : Environment
        The scene: its domain box and static solids.
    seamounts : sequence
        The scenario's seamounts (``center``, ``height``, ``sigma``); see
        :func:`channel_obstacles`. Used only with ``nav_height``.
    w_safe : float
        W_safe [m], the safe passage width; :func:`default_w_safe` gives 2·(d_safe + δ_min).
    nav_height : float, optional
        z_nav [m], the height at which seamount footprints are taken
        (:func:`default_nav_height`); without it seamounts are not obstacles.
    altitude_min : float
        Δh_min [m] for the seamount footprints.
    n_samples : int
        K ≥ 2, sample points per ridge (end points included). The point where the ridge
        crosses the segment between its two sites, when it lies on the clipped ridge,
        replaces the nearest sample, so the least width of two discs is exact.
    obstacles : ChannelObstacles, optional
        Footprints to use instead of those of ``env`` and ``seamounts``.

    Returns
    -------
    CriticalChannels
        Every ridge between two obstacles with its width and samples; ``critical`` marks
        E_critical = {e : W_safe ≤ W(e) ≤ 2·W_safe}.

    Notes
    -----
    The widths are d_i(x) + d_j(x) with d the signed horizontal distance to a footprint
    (see the module notes). Ridges are clipped to the domain; a ridge wholly outside it is
    dropped.
    """
    if n_samples < 2:
        raise ValueError(f"n_samples must be at least 2, got {n_samples}")
    if w_safe <= 0.0:
        raise ValueError(f"w_safe must be positive, got {w_safe}")
    obs = (
        obstacles
        if obstacles is not None
        else channel_obstacles(env, seamounts, nav_height, altitude_min)
    )
    (x0, x1), (y0, y1) = env.bounds[0], env.bounds[1]
    empty = CriticalChannels(
        obs,
        np.zeros((0, 2, 2)),
        np.zeros((0, 2), dtype=np.int64),
        np.zeros(0),
        np.zeros((0, n_samples, 2)),
        np.zeros((0, n_samples)),
        np.zeros((0, n_samples), dtype=bool),
        np.zeros(0, dtype=bool),
        float(w_safe),
        nav_height,
    )
    n = len(obs)
    if n < 2:
        return empty

    # Far points keep every ridge between two obstacles finite.
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    reach = 10.0 * max(x1 - x0, y1 - y0, float(np.ptp(obs.centers, axis=0).max()), 1.0)
    far = np.array(
        [
            [cx - reach, cy - reach],
            [cx + reach, cy - reach],
            [cx + reach, cy + reach],
            [cx - reach, cy + reach],
        ]
    )
    vor = Voronoi(np.vstack([obs.centers, far]))
    ridge_sites = np.asarray(vor.ridge_points, dtype=np.int64)
    ridge_verts = np.asarray(vor.ridge_vertices, dtype=np.int64)
    keep = np.all(ridge_sites < n, axis=1) & np.all(ridge_verts >= 0, axis=1)
    if not np.any(keep):
        return empty
    pairs = np.sort(ridge_sites[keep], axis=1)
    a = vor.vertices[ridge_verts[keep, 0]]
    b = vor.vertices[ridge_verts[keep, 1]]
    inside, a, b = _clip_segments(a, b, (x0, x1, y0, y1))
    pairs, a, b = pairs[inside], a[inside], b[inside]
    if pairs.shape[0] == 0:
        return empty

    # Samples along each ridge; the crossing with the centre segment replaces the nearest.
    t = np.linspace(0.0, 1.0, n_samples)
    ab = b - a
    points = a[:, None, :] + t[None, :, None] * ab[:, None, :]
    oi, oj = obs.centers[pairs[:, 0]], obs.centers[pairs[:, 1]]
    mid = 0.5 * (oi + oj)  # the ridge lies on the bisector, which crosses o_i o_j here
    length2 = np.maximum(np.einsum("rk,rk->r", ab, ab), 1e-24)
    t_mid = np.einsum("rk,rk->r", mid - a, ab) / length2
    on_ridge = (t_mid >= 0.0) & (t_mid <= 1.0)
    nearest = np.clip(np.rint(t_mid * (n_samples - 1)), 0, n_samples - 1).astype(np.int64)
    rows = np.flatnonzero(on_ridge)
    points[rows, nearest[rows]] = mid[rows]

    dist = obs.distance(points)  # (R, K, n)
    gap = (
        np.take_along_axis(dist, pairs[:, None, 0:1], axis=2)[..., 0]
        + np.take_along_axis(dist, pairs[:, None, 1:2], axis=2)[..., 0]
    )
    widths = gap.min(axis=1)
    free = np.all(dist > 0.0, axis=-1)
    critical = (widths >= w_safe) & (widths <= 2.0 * w_safe)
    return CriticalChannels(
        obs,
        np.stack([a, b], axis=1),
        pairs,
        widths,
        points,
        gap,
        free,
        critical,
        float(w_safe),
        nav_height,
    )


def _clip_segments(
    a: NDArray[np.float64], b: NDArray[np.float64], box: tuple[float, float, float, float]
) -> tuple[NDArray[np.bool_], NDArray[np.float64], NDArray[np.float64]]:
    """Liang–Barsky clipping of segments a → b (R, 2) to the box (x0, x1, y0, y1).

    Returns which segments meet the box and their clipped end points.
    """
    x0, x1, y0, y1 = box
    d = b - a
    p = np.stack([-d[:, 0], d[:, 0], -d[:, 1], d[:, 1]], axis=1)
    q = np.stack([a[:, 0] - x0, x1 - a[:, 0], a[:, 1] - y0, y1 - a[:, 1]], axis=1)
    parallel = np.abs(p) < 1e-15
    with np.errstate(divide="ignore", invalid="ignore"):
        r = q / np.where(parallel, 1.0, p)
    t0 = np.max(np.where((p < 0) & ~parallel, r, 0.0), axis=1)
    t1 = np.min(np.where((p > 0) & ~parallel, r, 1.0), axis=1)
    ok = (t0 <= t1) & ~np.any(parallel & (q < 0), axis=1)
    return ok, a + t0[:, None] * d, a + t1[:, None] * d


def problem_channels(
    problem: Any,
    *,
    seamounts: Sequence[Any] | None = None,
    w_safe: float | None = None,
    nav_height: float | None = None,
) -> CriticalChannels:
    """The critical channels of a :class:`~auvfleet.planning.problem.FleetPathProblem`.

    Seamounts come from ``seamounts`` or the problem's ``seamounts`` attribute (none if it
    has neither); W_safe, z_nav and Δh_min default from ``problem.settings``
    (:func:`default_w_safe`, :func:`default_nav_height`, the fleet's largest Δh_min). A
    problem with predicted moving obstacles (its ``moving`` attribute, a
    :class:`~auvfleet.planning.moving.PredictedObstacles`) adds their footprints.
    """
    s = problem.settings
    if seamounts is None:
        seamounts = getattr(problem, "seamounts", None) or ()
    nav = default_nav_height(s) if nav_height is None else float(nav_height)
    altitude_min = float(np.max(s.altitude_min))
    obstacles = None
    moving = getattr(problem, "moving", None)
    if moving is not None:
        # Predicted moving obstacles are discs where the fleet would meet them (§3.1.3's
        # prediction–correction; auvfleet.planning.moving).
        names, centres, radii = moving.footprints(s.starts, s.goals, s.speeds)
        static = channel_obstacles(problem.env, seamounts, nav, altitude_min)
        obstacles = ChannelObstacles(
            static.names + names,
            static.kinds + ("cylinder",) * len(names),
            np.concatenate([static.centers, centres]),
            np.concatenate([static.half_sizes, np.stack([radii, radii], axis=1)]),
        )
    return critical_channels(
        problem.env,
        seamounts,
        default_w_safe(s) if w_safe is None else float(w_safe),
        nav_height=nav,
        altitude_min=altitude_min,
        obstacles=obstacles,
    )
