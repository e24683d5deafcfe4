"""Placing the fleet and the moving obstacles: AUVs whose straight start–goal lines are
blocked, with room at their ends, and obstacles crossing those lines in open water."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from auvfleet.environment.random_scenes.scales import _Scales
from auvfleet.environment.random_scenes.world import _World
from auvfleet.environment.terrain import Terrain

# Retries: each AUV's draw, each moving obstacle's draw.
_AUV_ATTEMPTS = 400
_OBSTACLE_ATTEMPTS = 200


# ---------------------------------------------------------------------------------------
# The fleet


@dataclass(frozen=True)
class _AUV:
    start: NDArray[np.float64]
    """(x, y, z) [m], as the scenario resolves it."""
    goal: NDArray[np.float64]
    start_geo: tuple[float, float, float] | None = None
    goal_geo: tuple[float, float, float] | None = None


def _near_seabed(terrain: Terrain, xy: NDArray, radius: float) -> float:
    """The highest seabed [m] at ``xy`` and at 8 points ``radius`` [m] around it."""
    angles = np.arange(8) * (np.pi / 4.0)
    ring = xy + radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    return float(terrain.height(np.vstack([xy[None], ring])).max())


def _z_range(world: _World, s: _Scales, xy: NDArray, ceiling: float) -> tuple[float, float]:
    """The heights z [m] an endpoint at ``xy`` may have: room above the seabed, below the
    surface and within the altitude band; (lo, hi), empty when lo > hi."""
    lo = _near_seabed(world.terrain, xy, s.d_safe) + s.alt_need
    seabed = float(world.terrain.height(xy))
    hi = min(s.depth - s.surface_pad, seabed + s.altitude[1] - s.altitude_margin, ceiling)
    return lo, hi


def _endpoint_ok(world: _World, s: _Scales, p: NDArray) -> bool:
    """A start or goal in the water with room: away from the faces, above the seabed,
    below the surface, clear of every solid and its threat band."""
    L = s.size
    if not (s.xy_margin <= p[0] <= L - s.xy_margin and s.xy_margin <= p[1] <= L - s.xy_margin):
        return False
    lo, hi = _z_range(world, s, p[:2], s.depth)
    if not lo <= p[2] <= hi:
        return False
    if len(world.solids):
        need = s.delta_min + s.clearance_margin + s.d_safe
        if float(world.solids.clearance(p)) < need:
            return False
    return True


def _block_depth(world: _World, s: _Scales, a: NDArray, b: NDArray) -> float:
    """How deep [m] the straight segment a→b runs into the seabed or a solid, at most;
    negative when it stays clear (the least clearance, negated)."""
    n = math.ceil(float(np.linalg.norm(b[:2] - a[:2])) / (0.5 * s.resolution)) + 2
    pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
    depth = float(np.max(world.terrain.height(pts) - pts[:, 2]))
    if len(world.solids):
        depth = max(depth, float(np.max(-world.solids.clearance(pts))))
    return depth


def _round_point(p: NDArray, decimals: int) -> NDArray:
    return np.round(np.asarray(p, dtype=np.float64), decimals)


#: Share of the vehicle's climb limit a connection between start and goal may use.
_CLIMB_SHARE = 0.8
#: Largest side of the grid the flyable connection is judged on (cells).
_REACH_CELLS = 200


def _flyable_connection(world: _World, s: _Scales, auv: _AUV) -> bool:
    """Whether water links ``auv``'s start and goal that it can fly through: deep enough
    for its band (``alt_need`` above the highest seabed of each cell) and, climbing at
    most ``_CLIMB_SHARE`` of its limit, reachable from its start and leaving time to
    reach its goal (height ≤ z_end + k·r from each end, k the climb's horizontal slope,
    r the horizontal distance), one cell off every shore. The straight line is blocked;
    without this a scene may have no flyable plan at all (a shoal the AUV cannot climb
    over in time between two bodies of deep water)."""
    t = world.terrain
    heights = t.heights if world.heights is None else world.heights
    factor = max(1, math.ceil(max(heights.shape) / _REACH_CELLS))
    ny, nx = heights.shape
    pad = np.pad(heights, ((0, (-ny) % factor), (0, (-nx) % factor)), mode="edge")
    floor = pad.reshape(pad.shape[0] // factor, factor, -1, factor).max(axis=(1, 3))
    x = t.x[0] + (t.x[1] - t.x[0]) * (factor * np.arange(floor.shape[1]) + 0.5 * (factor - 1))
    y = t.y[0] + (t.y[1] - t.y[0]) * (factor * np.arange(floor.shape[0]) + 0.5 * (factor - 1))
    climb = _CLIMB_SHARE * s.max_vertical_speed / s.speed
    k = climb / math.sqrt(1.0 - climb * climb)
    gx, gy = np.meshgrid(x, y)
    high = np.full(floor.shape, s.depth - s.surface_pad)
    for end in (auv.start, auv.goal):
        high = np.minimum(high, end[2] + k * np.hypot(gx - end[0], gy - end[1]))
    water = floor + s.alt_need <= high
    if len(world.solids):
        z = np.clip(high, 0.0, None)
        pts = np.column_stack([gx.ravel(), gy.ravel(), z.ravel()])
        water &= (world.solids.clearance(pts) >= s.d_safe).reshape(water.shape)
    water &= ~ndimage.binary_dilation(~water, structure=np.ones((3, 3), bool))
    labels, _ = ndimage.label(water, structure=np.ones((3, 3), bool))

    def body(p: NDArray) -> NDArray:
        # The bodies of water within two cells of an end (an end may lie near a shore).
        i = int(np.clip(np.rint((p[1] - y[0]) / (y[1] - y[0])), 0, y.size - 1))
        j = int(np.clip(np.rint((p[0] - x[0]) / (x[1] - x[0])), 0, x.size - 1))
        near = labels[max(i - 2, 0) : i + 3, max(j - 2, 0) : j + 3]
        return np.unique(near[near > 0])

    return bool(np.intersect1d(body(auv.start), body(auv.goal)).size)


def _auv_ok(world: _World, s: _Scales, auv: _AUV, ends: list[NDArray]) -> bool:
    """Whether ``auv`` may join a fleet whose starts and goals are ``ends``: endpoints with
    room, 2·d_safe from every other endpoint, in one body of water, its line blocked, and
    a flyable connection round what blocks it."""
    if not (_endpoint_ok(world, s, auv.start) and _endpoint_ok(world, s, auv.goal)):
        return False
    if np.linalg.norm(auv.goal - auv.start) < 4.0 * s.d_safe:
        return False
    if any(np.linalg.norm(p - e) < 2.0 * s.d_safe for e in ends for p in (auv.start, auv.goal)):
        return False
    label = world.component(auv.start[:2])
    if label == 0 or label != world.component(auv.goal[:2]):
        return False
    if _block_depth(world, s, auv.start, auv.goal) < s.block_margin:
        return False
    return _flyable_connection(world, s, auv)


def _place_fleet(
    rng: np.random.Generator, world: _World, s: _Scales, count: int
) -> list[_AUV] | None:
    """``count`` AUVs with blocked straight lines, or None when the draws run out.

    Each draw is checked as drawn, then again as the scenario file will give it (rounded,
    and for a geo scene through latitude, longitude and depth and back)."""
    fleet: list[_AUV] = []
    ends: list[NDArray] = []
    for _ in range(count):
        for _ in range(_AUV_ATTEMPTS):
            proposal = world.propose(rng)
            if proposal is None:
                continue
            start_xy, goal_xy, ceiling = proposal
            zs, zg = _z_range(world, s, start_xy, ceiling), _z_range(world, s, goal_xy, ceiling)
            if zs[0] > zs[1] or zg[0] > zg[1]:
                continue
            # The goal's depth near the start's: at most a tenth of the distance between them
            # apart, a third of a cruise climb, so that the depth change is no task of its own.
            z_start = rng.uniform(*zs)
            rise = 0.1 * float(np.linalg.norm(goal_xy - start_xy))
            zg = (max(zg[0], z_start - rise), min(zg[1], z_start + rise))
            if zg[0] > zg[1]:
                continue
            drawn = _AUV(np.r_[start_xy, z_start], np.r_[goal_xy, rng.uniform(*zg)])
            if not _auv_ok(world, s, drawn, ends):
                continue
            auv = _resolve(world, s, drawn.start, drawn.goal)
            if not _auv_ok(world, s, auv, ends):
                continue
            fleet.append(auv)
            ends += [auv.start, auv.goal]
            break
        else:
            return None
    return fleet


def _resolve(world: _World, s: _Scales, start: NDArray, goal: NDArray) -> _AUV:
    """Round the endpoints as the TOML writes them, and resolve geo ones as the loader does."""
    if world.frame is None:
        return _AUV(_round_point(start, s.decimals), _round_point(goal, s.decimals))
    geo = [
        (round(float(g[0]), 5), round(float(g[1]), 5), round(float(g[2]), 1))
        for g in world.frame.points_geodetic(np.stack([start, goal]))
    ]
    local = world.frame.points_local(geo)
    return _AUV(local[0], local[1], geo[0], geo[1])


# ---------------------------------------------------------------------------------------
# Moving obstacles


@dataclass(frozen=True)
class _Mover:
    start: NDArray[np.float64]
    end: NDArray[np.float64]
    velocity: NDArray[np.float64]


def _room(world: _World, s: _Scales, pts: NDArray, z: float) -> NDArray[np.bool_]:
    """Where a moving sphere centred at (x, y) of ``pts`` and height ``z`` has room: in the
    box, below the surface, above the floor by its margin, clear of solids."""
    r = s.obstacle_radius
    pad = 0.1 * r
    lo, hi = r + s.xy_margin, s.size - r - s.xy_margin
    ok = np.all((pts[:, :2] >= lo) & (pts[:, :2] <= hi), axis=1)
    ok &= world.terrain.floor_height(pts[:, :2]) + r + s.terrain_margin + pad <= z
    ok &= z <= s.depth - r - pad
    if len(world.solids):
        p3 = np.column_stack([pts[:, :2], np.full(len(pts), z)])
        ok &= world.solids.clearance(p3) >= r
    return ok


def _free_run(world: _World, s: _Scales, c: NDArray, u: NDArray, z: float, most: float) -> float:
    """How far [m] a sphere at height ``z`` can go from ``c`` along ``u`` with room."""
    steps = np.arange(1, int(most / s.resolution) + 1) * s.resolution
    if steps.size == 0:
        return 0.0
    ok = _room(world, s, c[None, :2] + steps[:, None] * u[None], z)
    bad = np.flatnonzero(~ok)
    if bad.size == 0:
        return float(steps[-1])
    return float(steps[bad[0] - 1]) if bad[0] > 0 else 0.0


def _place_movers(
    rng: np.random.Generator, world: _World, s: _Scales, fleet: list[_AUV]
) -> list[_Mover] | None:
    """Moving obstacles whose tracks cross the AUVs' straight lines in open water."""
    count = min(8, int(rng.integers(2, 4)) + len(fleet) // 3)
    order = rng.permutation(len(fleet))
    r, nd = s.obstacle_radius, s.decimals
    cruise = s.tendency_gain / s.damping  # terminal speed [m/s] of the linear model
    ends = [p for a in fleet for p in (a.start, a.goal)]
    movers: list[_Mover] = []
    for k in range(count):
        for attempt in range(_OBSTACLE_ATTEMPTS):
            # Its own AUV's line first, then any line with room.
            pick = k if attempt < _OBSTACLE_ATTEMPTS // 4 else int(rng.integers(len(fleet)))
            auv = fleet[int(order[pick % len(fleet)])]
            c = auv.start + rng.uniform(0.1, 0.9) * (auv.goal - auv.start)
            floor = float(world.terrain.floor_height(c[:2]))
            z = float(np.clip(c[2], floor + r + s.terrain_margin + 0.2 * r, s.depth - r - 0.2 * r))
            if not _room(world, s, c[None], z)[0]:
                continue
            best = None
            for theta in rng.uniform(0.0, 2.0 * math.pi, 6):
                u = np.array([math.cos(theta), math.sin(theta)])
                back = _free_run(world, s, c, -u, z, 0.3 * s.size)
                ahead = _free_run(world, s, c, u, z, 0.3 * s.size)
                if min(back, ahead) >= 2.0 * r and (best is None or back + ahead > best[0]):
                    best = (back + ahead, u, back, ahead)
            if best is None:
                continue
            _, u, back, ahead = best
            a = rng.uniform(max(2.0 * r, 0.5 * back), back)
            b = rng.uniform(max(2.0 * r, 0.5 * ahead), ahead)
            p0 = np.r_[c[:2] - a * u, z]
            p1 = np.r_[c[:2] + b * u, z]
            if rng.random() < 0.5:
                p0, p1, u = p1, p0, -u
            p0, p1 = _round_point(p0, nd), _round_point(p1, nd)
            if any(np.linalg.norm(p0 - e) < r + 2.0 * s.d_safe for e in ends):
                continue
            if not np.all(_room(world, s, np.vstack([p0, p1]), float(p0[2]))):
                continue
            v = _round_point(np.r_[0.5 * cruise * u, 0.0], 3)
            movers.append(_Mover(p0, p1, v))
            break
        else:
            return None
    return movers
