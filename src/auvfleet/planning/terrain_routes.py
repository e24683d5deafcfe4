"""Terrain routes: a shortest way round land and shoals, to seed the swarm with.

The critical channels of the paper's boundary injection (§3.1.3, :mod:`~auvfleet.planning.channels`)
are gaps between *listed* obstacles — solids and seamount tops. Real bathymetry lists
none: an island or a peninsula is only terrain, and a swarm seeded on and around the
straight line through it finds no way round (on ``salish-sea`` every plan broke the seabed
where the straight lines cross the Saanich Peninsula). This module finds, for every AUV
whose straight start–goal line is blocked, the shortest horizontal route through water deep
enough for it, and turns that route into knots.

Decisions:

- **Passable water.** A cell of a horizontal grid is passable when the water column above
  the highest point of its seabed (solid tops included: :meth:`Environment.elevation`)
  leaves the AUV room: surface margin + altitude band's lower edge + the planner's
  altitude margin + 1 m, at least. The grid is the terrain's, coarsened to at most
  ``max_cells`` nodes per side (the highest seabed of the merged cells is kept, so a
  coarse cell is never deeper than the water it stands for), and passable cells next to an
  impassable one are dropped too, so that a route keeps a cell's width off the shore.
- **Shortest route.** Dijkstra (:func:`scipy.sparse.csgraph.dijkstra`) on the 8-connected
  grid of passable cells, edge lengths the cells' distance. A start or goal in water too
  shallow for the grid joins it at the nearest passable cell. The grid route is then
  shortened by line of sight (a leg is kept only if every cell it crosses is passable).
- **Knots.** The D knots are spread evenly by arc length along the route; their depth
  follows start → goal, clamped into the band the water allows there.
- **Only blocked AUVs.** An AUV whose straight line stays in passable water keeps the
  channel seeding of §3.1.3 unchanged, so the paper's scenes plan as before.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage, sparse
from scipy.sparse.csgraph import dijkstra

__all__ = ["TerrainRoutes", "terrain_routes"]

#: Metres of water kept above the altitude band's lower edge and below the surface margin.
_SLACK = 1.0
#: Surface margin of a route's knots [m].
_SURFACE_MARGIN = 1.0


@dataclass(frozen=True)
class TerrainRoutes:
    """Per AUV: whether its straight line is blocked, and its route (K, 2) [m] if so."""

    blocked: NDArray[np.bool_]  # (M,)
    routes: tuple  # (M,) of (K, 2) arrays or None
    floor: NDArray[np.float64]  # (ny, nx) highest seabed of each grid cell [m]
    x: NDArray[np.float64]  # (nx,) cell centres
    y: NDArray[np.float64]  # (ny,)

    def floor_at(self, xy: NDArray) -> NDArray:
        """Highest seabed of the grid cell holding each point (..., 2) [m]."""
        ix = np.clip(np.rint((xy[..., 0] - self.x[0]) / _step(self.x)), 0, self.x.size - 1)
        iy = np.clip(np.rint((xy[..., 1] - self.y[0]) / _step(self.y)), 0, self.y.size - 1)
        return self.floor[iy.astype(np.int64), ix.astype(np.int64)]


def _step(axis: NDArray) -> float:
    return float(axis[1] - axis[0]) if axis.size > 1 else 1.0


def terrain_routes(env, settings, *, max_cells: int = 250) -> TerrainRoutes:
    """The shortest passable horizontal route of every AUV whose straight line is blocked.

    Parameters
    ----------
    env : Environment
    settings : FleetSettings
        Starts, goals, altitude bands and the planner's margins.
    max_cells : int
        Largest number of grid nodes per side.
    """
    terrain = env.terrain
    heights = np.asarray(env.elevation(), dtype=np.float64)
    factor = max(1, int(np.ceil(max(heights.shape) / max_cells)))
    floor, x, y = _coarsen_max(heights, terrain.x, terrain.y, factor)
    z_top = float(env.bounds[2, 1])
    need = (
        _SURFACE_MARGIN
        + float(np.max(settings.altitude_min))
        + float(settings.altitude_margin)
        + _SLACK
    )
    passable = (z_top - floor) >= need
    # A cell's width off the shore: the spline between knots cuts corners.
    passable &= ~ndimage.binary_dilation(~passable, structure=np.ones((3, 3), bool))
    M = settings.n_auvs
    blocked = np.zeros(M, dtype=bool)
    routes: list = [None] * M
    graph = None
    for m in range(M):
        a, b = settings.starts[m, :2], settings.goals[m, :2]
        if _line_passable(a, b, passable, x, y):
            continue
        blocked[m] = True
        if graph is None:
            graph = _grid_graph(passable, _step(x), _step(y))
        route = _shortest_route(graph, passable, x, y, a, b)
        routes[m] = None if route is None else _shortcut(route, passable, x, y)
    return TerrainRoutes(blocked, tuple(routes), floor, x, y)


def route_knots(
    routes: TerrainRoutes, settings, m: int, n_knots: int, z_top: float
) -> NDArray[np.float64] | None:
    """D knots (D, 3) [m] of AUV ``m`` along its terrain route, or None (not blocked, or
    no passable route)."""
    route = routes.routes[m]
    if route is None:
        return None
    seg = np.linalg.norm(np.diff(route, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    frac = np.arange(1, n_knots + 1) / (n_knots + 1)
    at = frac * arc[-1]
    xy = np.stack([np.interp(at, arc, route[:, k]) for k in range(2)], axis=1)
    z0, z1 = settings.starts[m, 2], settings.goals[m, 2]
    z = z0 + frac * (z1 - z0)
    high = z_top - _SURFACE_MARGIN
    low = _lowest_depth_profile(routes, settings, m, route, arc, at)
    return np.column_stack([xy, np.clip(z, np.minimum(low, high), high)])


def _lowest_depth_profile(routes, settings, m: int, route, arc, at) -> NDArray:
    """The least height at arc positions ``at`` that keeps AUV ``m``'s band above the
    seabed all along the route and, where the planner keeps to a climb limit c, climbs no
    steeper than c: the seabed's band, sampled every half cell along the route, lifted by
    cones of slope c (z_low(s) = max_j floor_j + band − c·|s − s_j|), so that a knot near a
    steep coast starts rising early instead of jumping up at it."""
    cell = 0.5 * min(float(routes.x[1] - routes.x[0]), float(routes.y[1] - routes.y[0]))
    s = np.linspace(0.0, arc[-1], max(int(np.ceil(arc[-1] / cell)) + 1, 2))
    pts = np.stack([np.interp(s, arc, route[:, k]) for k in range(2)], axis=1)
    band = routes.floor_at(pts) + settings.altitude_min[m] + settings.altitude_margin + _SLACK
    if settings.climb_limit is None:
        return np.interp(at, s, band)
    climb = float(settings.climb_ceiling[m])
    # The horizontal slope that climbs at |dz/ds| = c along the 3-D path.
    slope = climb / np.sqrt(max(1.0 - climb * climb, 1e-12))
    return np.max(band[None, :] - slope * np.abs(at[:, None] - s[None, :]), axis=1)


# --- grid ---------------------------------------------------------------------------------


def _coarsen_max(heights, x, y, factor: int):
    """The highest value of every factor × factor block, and the blocks' centres."""
    if factor == 1:
        return heights, np.asarray(x, np.float64), np.asarray(y, np.float64)
    ny, nx = heights.shape
    py, px = (-ny) % factor, (-nx) % factor
    padded = np.pad(heights, ((0, py), (0, px)), mode="edge")
    blocks = padded.reshape(padded.shape[0] // factor, factor, padded.shape[1] // factor, factor)
    # Uniform centres (the padded edge blocks are narrower): evenly spaced from the first
    # block's centre, the mean of its nodes.
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    step_x = (x[1] - x[0]) * factor if len(x) > 1 else 1.0
    step_y = (y[1] - y[0]) * factor if len(y) > 1 else 1.0
    xs = x[:factor].mean() + step_x * np.arange(blocks.shape[2])
    ys = y[:factor].mean() + step_y * np.arange(blocks.shape[0])
    return blocks.max(axis=(1, 3)), xs, ys


def _grid_graph(passable: NDArray[np.bool_], dx: float, dy: float) -> sparse.csr_matrix:
    """The 8-connected graph of passable cells, edge weights their centres' distance."""
    ny, nx = passable.shape
    index = np.arange(ny * nx).reshape(ny, nx)
    rows, cols, weights = [], [], []
    for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
        i0, i1 = 0, ny - di
        j0, j1 = max(0, -dj), nx - max(0, dj)
        ok = passable[i0:i1, j0:j1] & passable[i0 + di : i1 + di, j0 + dj : j1 + dj]
        rows.append(index[i0:i1, j0:j1][ok])
        cols.append(index[i0 + di : i1 + di, j0 + dj : j1 + dj][ok])
        weights.append(np.full(int(ok.sum()), float(np.hypot(di * dy, dj * dx))))
    r, c, w = (np.concatenate(v) for v in (rows, cols, weights))
    return sparse.coo_matrix((w, (r, c)), shape=(ny * nx, ny * nx)).tocsr()


def _nearest_passable(passable, x, y, p) -> int | None:
    """Flat index of the passable cell nearest to point ``p`` (2,)."""
    iy, ix = np.nonzero(passable)
    if iy.size == 0:
        return None
    d = (x[ix] - p[0]) ** 2 + (y[iy] - p[1]) ** 2
    k = int(np.argmin(d))
    return int(iy[k] * passable.shape[1] + ix[k])


def _shortest_route(graph, passable, x, y, a, b) -> NDArray | None:
    start = _nearest_passable(passable, x, y, a)
    goal = _nearest_passable(passable, x, y, b)
    if start is None or goal is None:
        return None
    dist, pred = dijkstra(graph, directed=False, indices=start, return_predecessors=True)
    if not np.isfinite(dist[goal]):
        return None
    cells = [goal]
    while cells[-1] != start:
        cells.append(int(pred[cells[-1]]))
    cells.reverse()
    nx = passable.shape[1]
    pts = np.array([[x[c % nx], y[c // nx]] for c in cells])
    return np.concatenate([np.asarray(a)[None], pts, np.asarray(b)[None]])


def _line_passable(a, b, passable, x, y) -> bool:
    """Whether every grid cell the segment a–b crosses is passable (its ends excepted:
    a start in a shallow bay still has to get out of it)."""
    length = float(np.hypot(*(np.asarray(b) - np.asarray(a))))
    n = max(2, int(np.ceil(length / (0.5 * min(_step(x), _step(y))))) + 1)
    f = np.linspace(0.0, 1.0, n)[1:-1, None]
    pts = np.asarray(a)[None] + f * (np.asarray(b) - np.asarray(a))[None]
    ix = np.clip(np.rint((pts[:, 0] - x[0]) / _step(x)), 0, x.size - 1).astype(np.int64)
    iy = np.clip(np.rint((pts[:, 1] - y[0]) / _step(y)), 0, y.size - 1).astype(np.int64)
    ok = passable[iy, ix]
    # The ends may lie in shallows; only the water between them decides.
    inner = ok[int(0.05 * ok.size) : max(int(0.95 * ok.size), 1)]
    return bool(inner.all()) if inner.size else True


def _shortcut(route: NDArray, passable, x, y) -> NDArray:
    """The route with every leg replaced by the farthest point in line of sight."""
    keep = [0]
    i = 0
    n = route.shape[0]
    while i < n - 1:
        j = n - 1
        while j > i + 1 and not _line_passable(route[i], route[j], passable, x, y):
            j -= 1
        keep.append(j)
        i = j
    return route[keep]
