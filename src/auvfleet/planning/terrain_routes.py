"""Terrain channels and routes: ways round land and shoals, to seed the swarm with.

The critical channels of the paper's boundary injection (§3.1.3, :mod:`~auvfleet.planning.channels`)
are the ridges of a Voronoi diagram between *listed* obstacles — solids and seamount tops.
Real bathymetry lists none: an island, a shoal or a ridge is only terrain, and a swarm
seeded on and around the straight line through it finds no way round (on ``salish-sea``
every plan broke the seabed where the straight lines cross the Saanich Peninsula). This
module generalises the diagram to the seabed: at the depths an AUV can reach, the terrain
that rises into its altitude band is an obstacle outline too, and the channels between
islands and round seamounts are found as the paper finds those between cylinders. For
every AUV whose straight start–goal line is blocked, the shortest route through the
channel graph seeds its injected particles.

Decisions:

- **Water an AUV can use** (per AUV). A cell of a horizontal grid is water for it when the
  AUV, climbing no steeper than its limit c from its start and towards its goal, can be
  there with its band's lower edge above the highest point of the cell's floor:
  floor + Δh_min + altitude margin + 1 m ≤ min(surface − 1 m, z_start + k·r_start,
  z_goal + k·r_goal), r the horizontal distance, k = c/√(1 − c²) the horizontal slope of
  a climb at |dz/ds| = c. A shoal the AUV cannot climb over in time is an obstacle to it,
  not only land. The floor is the seabed with the solids standing on it
  (:meth:`Environment.elevation`), a solid's top raised so that the band keeps d_safe +
  the clearance margin above it; the grid is the terrain's, coarsened to at most
  ``max_cells`` nodes per side (the highest floor of the merged cells is kept, so a coarse
  cell is never deeper than the water it stands for). A route keeps d_safe + the
  clearance margin off a solid, a cell off other shores and off the domain's edge.
- **Obstacle outlines, channel ridges.** The cells that are not water, split into
  8-connected components (islands, shoals, solids), are the obstacles; the centres of
  their cells that touch water are the Voronoi sites, each labelled with its obstacle, and
  the domain's walls are sampled one cell outside the grid as obstacle 0. Every Voronoi
  ridge that lies in the water a route may use is an edge of the channel graph — the
  medial axis of the water, as the ridges between cylinders are in the paper. A ridge
  between sites of two *different* obstacles is a channel between them
  (:meth:`TerrainChannels.between`); its width is the distance of its two sites less one
  cell. Ridges between two sites of one obstacle stay in the graph: round a peninsula the
  water between its two sides is one obstacle's.
- **Cheapest route.** Dijkstra (:func:`scipy.sparse.csgraph.dijkstra`) on the channel
  graph, a ridge costing its length × (1 + lift), lift being how far the band at the ridge
  rises above both ends' heights, in units of the band (so a way round a shoal beats a way
  over it the swarm would have to climb). The start and the goal join every one of their
  ``_NEIGHBOURS`` nearest graph vertices in line of sight; line of sight ignores the
  impassable cells within ``_ESCAPE`` cells of an end (a start in a shallow bay has to get
  out of it). The route is then shortened by line of sight. Where the band along the
  route rises above the height the AUV can have reached by then along the route (or must
  leave from in time for its goal) the route is unflyable: those cells are closed and the
  search repeated (``_REPAIRS`` times at most).
- **Knots.** The target is the route, sampled densely, at a depth that follows start →
  goal, clamped into what the water allows: above the seabed's band lifted by cones of
  half the climb limit (so the path rises early before a shoal and leaves the spline slack
  to round its kinks) and below the height reachable from the start and leaving time for
  the goal. The D knots are the least-squares fit of the path's spline to the target (see
  :func:`route_knots`).
- **Which AUVs.** An AUV gets a route when its straight line leaves its water (blocked),
  or stays in it but over ground that rises into its band (the route is then the straight
  line with that depth profile). The boundary injection seeds every particle of such an
  AUV along its route, except that where the paper's critical channels route it too, half
  the particles keep the channel seeding of §3.1.3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage, sparse
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import Voronoi, cKDTree

from auvfleet._polyline import arc_length, points_at
from auvfleet.planning.spline import spline_basis

__all__ = ["TerrainChannels", "TerrainRoutes", "route_knots", "terrain_routes"]

#: Metres of water kept above the altitude band's lower edge and below the surface margin.
_SLACK = 1.0
#: Surface margin of a route's knots [m].
_SURFACE_MARGIN = 1.0
#: Graph vertices nearest to a start or goal that are tried for a line of sight.
_NEIGHBOURS = 24
#: Cells next to a start or goal that line of sight may cross although impassable.
_ESCAPE = 3
#: Route searches per AUV, each after closing the shoals the last route could not climb.
_REPAIRS = 8
#: Least-squares fits of a route's knots, each raising the target where the last dipped.
_FITS = 6
#: Share of the climb limit the seeded depth profile climbs at, at most.
_FIT_CLIMB_SHARE = 0.5
#: … and the share it may rise at from its start and descend at to its goal (the fit's
#: overshoot at a kink stays within the limit).
_FIT_RISE_SHARE = 0.85


@dataclass(frozen=True)
class TerrainChannels:
    """The channel graph of one AUV's water: the Voronoi ridges a route may follow.

    Attributes
    ----------
    segments : ndarray, shape (R, 2, 2)
        Ridge end points (x, y) [m], every one in the water a route may use.
    owners : ndarray of int, shape (R, 2)
        The obstacles either side, ``owners[r, 0] <= owners[r, 1]``: 0 is the domain's
        edge, k ≥ 1 the obstacle of ``labels == k``. Equal owners: a ridge along one
        obstacle's water (round a peninsula); different: a channel between two.
    widths : ndarray, shape (R,)
        Free width across each ridge [m].
    labels : ndarray of int, shape (ny, nx)
        The obstacle each grid cell belongs to, 0 for water.
    """

    segments: NDArray[np.float64]
    owners: NDArray[np.int64]
    widths: NDArray[np.float64]
    labels: NDArray[np.int64]

    def between(self, a: int, b: int) -> NDArray[np.bool_]:
        """(R,) the ridges that separate obstacles ``a`` and ``b``."""
        lo, hi = min(a, b), max(a, b)
        return (self.owners[:, 0] == lo) & (self.owners[:, 1] == hi)


@dataclass(frozen=True)
class TerrainRoutes:
    """Per AUV: whether its straight line is blocked, its route (K, 2) [m] if so, and the
    channel ridges of its water (None where not blocked)."""

    blocked: NDArray[np.bool_]  # (M,)
    routes: tuple  # (M,) of (K, 2) arrays or None
    channels: tuple  # (M,) of TerrainChannels or None
    floor: NDArray[np.float64]  # (ny, nx) highest seabed of each grid cell [m]
    x: NDArray[np.float64]  # (nx,) cell centres
    y: NDArray[np.float64]  # (ny,)

    def floor_at(self, xy: NDArray) -> NDArray:
        """Highest seabed of the grid cell holding each point (..., 2) [m]."""
        iy, ix = _cell_of(xy, self.x, self.y)
        return self.floor[iy, ix]


def terrain_routes(env, settings, *, max_cells: int = 250) -> TerrainRoutes:
    """The channel route of every AUV whose straight line is blocked, and the straight
    line of those whose line crosses ground that rises into their band (module notes).

    Parameters
    ----------
    env : Environment
    settings : FleetSettings
        Starts, goals, altitude bands, climb limits and the planner's margins.
    max_cells : int
        Largest number of grid nodes per side.
    """
    terrain = env.terrain
    heights = np.asarray(env.elevation(), dtype=np.float64)
    factor = max(1, int(np.ceil(max(heights.shape) / max_cells)))
    floor, x, y = _coarsen_max(heights, terrain.x, terrain.y, factor)
    # A solid's top is kept d_safe + the clearance margin below the band, not only the
    # band's lower edge: the validator's clearance to solids is d_safe.
    seabed, _, _ = _coarsen_max(
        np.asarray(terrain.heights, np.float64), terrain.x, terrain.y, factor
    )
    band = float(np.min(settings.altitude_min)) + float(settings.altitude_margin)
    extra = max(0.0, float(settings.d_safe) + float(settings.clearance_margin) - band)
    solid = floor > seabed + 1e-9
    floor = floor + np.where(solid, extra, 0.0)
    z_top = float(env.bounds[2, 1])
    M = settings.n_auvs
    blocked = np.zeros(M, dtype=bool)
    routes: list = [None] * M
    channels: list = [None] * M
    for m in range(M):
        a, b = settings.starts[m, :2], settings.goals[m, :2]
        water = _water(floor, x, y, settings, m, z_top)
        passable = _route_water(water, solid, settings, x, y)
        if _visible(a, b[None], passable, x, y)[0]:
            # Clear, but over ground that rises into the band on the way: the straight
            # line is its route, with a depth profile that climbs over that ground in time.
            if _rises_into_band(a, b, floor, x, y, settings, m):
                routes[m] = np.stack([a, b])
            continue
        blocked[m] = True
        # Water shallower than both ends costs more, by the climb above them in units of
        # the band: a route round a shoal beats one over it that the swarm must climb.
        need = _band(settings, m)
        top = max(settings.starts[m, 2], settings.goals[m, 2])
        lift = np.clip(floor + need - top, 0.0, None) / need
        for _ in range(_REPAIRS):
            channels[m] = _channel_ridges(water, passable, x, y)
            route = _shortest_route(channels[m], passable, x, y, a, b, lift)
            if route is None:
                break
            route = _shortcut(route, passable, x, y)
            unclimbable = _unclimbable_cells(route, floor, x, y, settings, m, z_top)
            if unclimbable is None:
                break
            # A shoal the route reaches too soon to climb over: impassable, search again
            # (after the last search the route is kept as it is, the best seed there is).
            water[unclimbable] = False
            passable = _route_water(water, solid, settings, x, y)
        routes[m] = route
    return TerrainRoutes(blocked, tuple(routes), tuple(channels), floor, x, y)


def _rises_into_band(a, b, floor, x, y, settings, m: int) -> bool:
    """Whether the seabed's band rises above AUV ``m``'s straight start → goal line."""
    n = max(2, int(np.ceil(np.hypot(*(b - a)) / (0.5 * min(_step(x), _step(y))))))
    f = np.linspace(0.0, 1.0, n)
    iy, ix = _cell_of(a + f[:, None] * (b - a), x, y)
    need = _band(settings, m)
    z = settings.starts[m, 2] + f * (settings.goals[m, 2] - settings.starts[m, 2])
    return bool(np.any(floor[iy, ix] + need > z))


def _unclimbable_cells(route, floor, x, y, settings, m: int, z_top: float):
    """The cells along ``route`` whose seabed band lies higher than AUV ``m`` can climb
    to by then from its start along the route, or in time for its goal (index arrays), or
    None if there are none. (With the band b(s) ≤ h(s) = min(surface, z_start + k·s,
    z_goal + k·(L − s)) at every point, the knots' depth profile of :func:`route_knots` is
    within the band and the climb limit; the converse holds too, so these cells are
    exactly what makes the route unflyable.)"""
    if settings.climb_limit is None or not np.isfinite(settings.climb_ceiling[m]):
        return None
    arc = arc_length(route)
    s = np.linspace(0.0, arc[-1], max(int(np.ceil(arc[-1] / (0.5 * min(_step(x), _step(y))))), 2))
    pts = points_at(route, arc, s)
    iy, ix = _cell_of(pts, x, y)
    band = floor[iy, ix] + _band(settings, m)
    k = _horizontal_slope(float(settings.climb_ceiling[m]))
    z0, z1 = settings.starts[m, 2], settings.goals[m, 2]
    high = np.minimum(z_top - _SURFACE_MARGIN, np.minimum(z0 + k * s, z1 + k * (arc[-1] - s)))
    bad = band > high
    # The ends may stand in shallows the route has to leave.
    escape = _ESCAPE * min(_step(x), _step(y))
    bad &= (s > escape) & (s < arc[-1] - escape)
    if not bad.any():
        return None
    return iy[bad], ix[bad]


def route_knots(
    routes: TerrainRoutes, settings, m: int, n_knots: int, z_top: float
) -> NDArray[np.float64] | None:
    """D knots (D, 3) [m] of AUV ``m`` whose path follows its terrain route, or None (not
    blocked, or no passable route).

    The target is the route, sampled densely by arc length, at the depth of the module
    notes (start → goal, clamped into the band the water allows). The knots are the
    least-squares fit of the path's spline to it — the spline is linear in its knots — not
    points on the route: knots on the route would let the spline cut its corners and dip
    between them. Where the fitted path still passes lower than the seabed's band, the
    target is raised by the shortfall and the fit repeated (``_FITS`` times at most).
    """
    route = routes.routes[m]
    if route is None:
        return None
    arc = arc_length(route)
    n = max(
        4 * (n_knots + 1), int(np.ceil(arc[-1] / (0.5 * min(_step(routes.x), _step(routes.y)))))
    )
    n = min(n, 4000)
    u = np.linspace(0.0, 1.0, n)
    at = u * arc[-1]
    xy = points_at(route, arc, at)
    z0, z1 = settings.starts[m, 2], settings.goals[m, 2]
    high = np.full(n, z_top - _SURFACE_MARGIN)
    if settings.climb_limit is not None:
        k = _FIT_RISE_SHARE * _horizontal_slope(float(settings.climb_ceiling[m]))
        high = np.minimum(high, np.minimum(z0 + k * at, z1 + k * (arc[-1] - at)))
    low = _lowest_depth_profile(routes, settings, m, route, arc, at)
    target = np.column_stack([xy, np.clip(z0 + u * (z1 - z0), np.minimum(low, high), high)])
    basis = spline_basis(n_knots, n)
    ends = basis[:, :1] * settings.starts[m] + basis[:, -1:] * settings.goals[m]
    inner = basis[:, 1:-1]
    need = _band(settings, m)
    lift = np.zeros(n)
    for _ in range(_FITS):
        aim = target - ends
        aim[:, 2] += lift
        knots = np.linalg.lstsq(inner, aim, rcond=None)[0]
        path = inner @ knots + ends
        short = routes.floor_at(path[:, :2]) + need - path[:, 2]
        short[[0, -1]] = 0.0  # the ends are the scenario's
        if short.max() <= 0.05:
            break
        lift += np.clip(short, 0.0, None)
    knots[:, 2] = np.minimum(knots[:, 2], z_top - _SURFACE_MARGIN)
    return knots


def _lowest_depth_profile(routes, settings, m: int, route, arc, at) -> NDArray:
    """The least height at arc positions ``at`` that keeps AUV ``m``'s band above the
    seabed all along the route and, where the planner keeps to a climb limit c, climbs no
    steeper than c: the seabed's band, sampled every half cell along the route, lifted by
    cones of slope k (z_low(s) = max_j floor_j + band − k·|s − s_j|), so that a path near
    a steep coast starts rising early instead of jumping up at it."""
    cell = 0.5 * min(_step(routes.x), _step(routes.y))
    s = np.linspace(0.0, arc[-1], max(int(np.ceil(arc[-1] / cell)) + 1, 2))
    pts = points_at(route, arc, s)
    band = routes.floor_at(pts) + _band(settings, m)
    if settings.climb_limit is None:
        return np.interp(at, s, band)
    # Half the climb limit: the spline fitted to this profile rounds its kinks off and
    # needs the slack (at the full limit it overshot to 1.7 times it past a shoal).
    slope = _FIT_CLIMB_SHARE * _horizontal_slope(float(settings.climb_ceiling[m]))
    # The upper envelope of the cones, in chunks to bound the (len(at), len(s)) memory.
    out = np.empty(len(at))
    for i in range(0, len(at), 512):
        part = at[i : i + 512]
        out[i : i + 512] = np.max(
            band[None, :] - slope * np.abs(part[:, None] - s[None, :]), axis=1
        )
    return out


def _band(settings, m: int) -> float:
    """Height AUV ``m`` keeps above the floor: its band's lower edge, the planner's altitude
    margin and ``_SLACK`` [m]."""
    return float(settings.altitude_min[m]) + float(settings.altitude_margin) + _SLACK


def _horizontal_slope(climb: float) -> float:
    """dz per metre horizontal of a path climbing at |dz/ds| = ``climb`` along its length."""
    return climb / np.sqrt(max(1.0 - climb * climb, 1e-12))


# --- water ---------------------------------------------------------------------------------


def _water(floor, x, y, settings, m: int, z_top: float) -> NDArray[np.bool_]:
    """(ny, nx) the cells deep enough for AUV ``m`` in reach of its climb (module notes)."""
    need = _band(settings, m)
    high = np.full(floor.shape, z_top - _SURFACE_MARGIN)
    if settings.climb_limit is not None and np.isfinite(settings.climb_ceiling[m]):
        k = _horizontal_slope(float(settings.climb_ceiling[m]))
        gx, gy = np.meshgrid(x, y)
        for end in (settings.starts[m], settings.goals[m]):
            high = np.minimum(high, end[2] + k * np.hypot(gx - end[0], gy - end[1]))
    return floor + need <= high


def _route_water(water, solid, settings, x, y) -> NDArray[np.bool_]:
    """(ny, nx) the water a route may use: a cell off every shore (the spline between
    knots cuts corners), d_safe + the clearance margin off a solid (the validator's
    clearance), and a cell off the domain's edge (a spline near it bulges out)."""
    land = ~water
    reach = float(settings.d_safe) + float(settings.clearance_margin)
    r = max(1, int(np.ceil(reach / min(_step(x), _step(y)))))
    disc = np.hypot(*np.mgrid[-r : r + 1, -r : r + 1]) <= r + 0.5
    near = ndimage.binary_dilation(land & ~solid, structure=np.ones((3, 3), bool))
    near |= ndimage.binary_dilation(land & solid, structure=disc)
    passable = water & ~near
    passable[[0, -1], :] = False
    passable[:, [0, -1]] = False
    return passable


def _channel_ridges(water, passable, x, y) -> TerrainChannels:
    """The Voronoi ridges of the shores of passable water that lie in it (module notes)."""
    labels, _ = ndimage.label(~water, structure=np.ones((3, 3), bool))
    # The sites are the cells just outside the water a route may use — the obstacles
    # grown by the shore distance, and the domain's edge — so that the ridges run down
    # the middle of what a route may use; each is owned by its nearest obstacle.
    shore = ~passable & ndimage.binary_dilation(passable, structure=np.ones((3, 3), bool))
    iy, ix = np.nonzero(shore)
    if labels.max() > 0:
        _, (ny_, nx_) = ndimage.distance_transform_edt(labels == 0, return_indices=True)
        owner = labels[ny_[iy, ix], nx_[iy, ix]].astype(np.int64)
        edge = (iy == 0) | (iy == passable.shape[0] - 1) | (ix == 0) | (ix == passable.shape[1] - 1)
        grown = ndimage.binary_dilation(labels > 0, iterations=2) | (labels > 0)
        owner[edge & ~grown[iy, ix]] = 0
    else:
        owner = np.zeros(iy.size, np.int64)
    sites = np.column_stack([x[ix], y[iy]])
    empty = TerrainChannels(np.zeros((0, 2, 2)), np.zeros((0, 2), np.int64), np.zeros(0), labels)
    if len(sites) < 4:
        return empty
    vor = Voronoi(sites)
    pts = np.asarray(vor.ridge_points, dtype=np.int64)
    verts = np.asarray(vor.ridge_vertices, dtype=np.int64)
    keep = np.all(verts >= 0, axis=1)
    seg = vor.vertices[np.where(keep[:, None], verts, 0)]  # (R, 2, 2)
    # Ridges in passable water, ends and middle (most are about a cell long). Ridges
    # between two sites of one shore are kept too: round a peninsula the water between
    # its two sides is one obstacle's.
    probe = np.stack([seg[:, 0], 0.5 * (seg[:, 0] + seg[:, 1]), seg[:, 1]], axis=1)
    inside = (
        (probe[..., 0] >= x[0])
        & (probe[..., 0] <= x[-1])
        & (probe[..., 1] >= y[0])
        & (probe[..., 1] <= y[-1])
    )
    ci, cj = _cell_of(probe, x, y)
    keep &= np.all(inside & passable[ci, cj], axis=1)
    # The free width across a ridge: twice the distance from its middle to the nearest
    # cell that is not water, less a cell (the cells' centres stand for their edges).
    dx, dy = _step(x), _step(y)
    to_land = ndimage.distance_transform_edt(water, sampling=(dy, dx))
    mi, mj = _cell_of(probe[:, 1], x, y)
    width = 2.0 * to_land[mi, mj] - min(dx, dy)
    own = np.sort(owner[pts], axis=1)
    return TerrainChannels(seg[keep], own[keep], np.maximum(width[keep], 0.0), labels)


# --- routes --------------------------------------------------------------------------------


def _shortest_route(
    channels: TerrainChannels, passable, x, y, a, b, lift: NDArray | None = None
) -> NDArray | None:
    """The cheapest way a → b along the channel ridges, as a polyline (K, 2) [m]: a
    ridge costs its length × (1 + ``lift``), ``lift`` (ny, nx) per cell (0: shortest)."""
    seg = channels.segments
    if seg.shape[0] == 0:
        return None
    # Ridge ends shared by two ridges are one graph vertex: merge them to the nanometre.
    ends = seg.reshape(-1, 2)
    vertices, index = np.unique(np.round(ends, 6), axis=0, return_inverse=True)
    index = index.reshape(-1, 2)
    n = len(vertices)
    length = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
    if lift is not None:
        length = length * (1.0 + lift[_cell_of(seg.mean(axis=1), x, y)])
    rows, cols, weights = [index[:, 0]], [index[:, 1]], [np.maximum(length, 1e-9)]
    tree = cKDTree(vertices)
    for node, p in ((n, a), (n + 1, b)):
        k = min(_NEIGHBOURS, n)
        d, near = tree.query(p, k=k)
        d, near = np.atleast_1d(d), np.atleast_1d(near)
        seen = _visible(p, vertices[near], passable, x, y)
        rows.append(np.full(int(seen.sum()), node))
        cols.append(near[seen])
        weights.append(np.maximum(d[seen], 1e-9))
    r, c, w = (np.concatenate(v) for v in (rows, cols, weights))
    graph = sparse.coo_matrix((w, (r, c)), shape=(n + 2, n + 2)).tocsr()
    dist, pred = dijkstra(graph, directed=False, indices=n, return_predecessors=True)
    if not np.isfinite(dist[n + 1]):
        return None
    nodes = [n + 1]
    while nodes[-1] != n:
        nodes.append(int(pred[nodes[-1]]))
    inner = [vertices[v] for v in reversed(nodes[1:-1])]
    return np.vstack([np.asarray(a)[None], *inner, np.asarray(b)[None]])


def _visible(a, targets, passable, x, y) -> NDArray[np.bool_]:
    """(T,) whether every grid cell the segment from ``a`` to each of ``targets`` (T, 2)
    crosses is passable, bar the first and last ``_ESCAPE`` cells (a start in a shallow bay
    still has to get out of it)."""
    a = np.asarray(a, np.float64)
    targets = np.atleast_2d(np.asarray(targets, np.float64))
    step = 0.5 * min(_step(x), _step(y))
    length = np.linalg.norm(targets - a, axis=1)
    n = max(2, int(np.ceil(length.max(initial=0.0) / step)) + 1)
    f = np.linspace(0.0, 1.0, n)
    pts = a + f[None, :, None] * (targets - a)[:, None, :]  # (T, n, 2)
    iy, ix = _cell_of(pts, x, y)
    along = f[None, :] * length[:, None]
    escape = _ESCAPE * 2.0 * step
    ends = (along <= escape) | (along >= length[:, None] - escape)
    return np.all(passable[iy, ix] | ends, axis=1)


def _shortcut(route: NDArray, passable, x, y) -> NDArray:
    """The route with every leg replaced by the farthest point in line of sight."""
    keep = [0]
    i = 0
    n = route.shape[0]
    while i < n - 1:
        seen = _visible(route[i], route[i + 1 :], passable, x, y)
        # The farthest visible point (the next one always counts: it was a graph edge).
        j = i + 1 + int(np.flatnonzero(seen).max(initial=0))
        keep.append(j)
        i = j
    return route[keep]


# --- grid ----------------------------------------------------------------------------------


def _step(axis: NDArray) -> float:
    return float(axis[1] - axis[0]) if axis.size > 1 else 1.0


def _cell_of(xy: NDArray, x: NDArray, y: NDArray) -> tuple[NDArray, NDArray]:
    """Row and column indices of the grid cell holding each point (..., 2)."""
    xy = np.asarray(xy, np.float64)
    ix = np.clip(np.rint((xy[..., 0] - x[0]) / _step(x)), 0, x.size - 1).astype(np.int64)
    iy = np.clip(np.rint((xy[..., 1] - y[0]) / _step(y)), 0, y.size - 1).astype(np.int64)
    return iy, ix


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
