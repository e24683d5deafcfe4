"""Static solids: exact signed clearance against brute-force sampling of their surfaces."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.environment._grid import PARALLEL_MIN_POINTS
from auvfleet.environment.obstacles import CuboidSolid, CylinderSolid, StaticObstacles

Z_FLOOR = -40.0  # the columns are unbounded below; sample their sides down to here


def cylinder_surface(c: CylinderSolid, n: int = 400) -> np.ndarray:
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    zs = np.linspace(Z_FLOOR, c.height, n // 2)
    side = np.stack(
        np.broadcast_arrays(
            c.center[0] + c.radius * np.cos(th)[:, None],
            c.center[1] + c.radius * np.sin(th)[:, None],
            zs[None, :],
        ),
        -1,
    ).reshape(-1, 3)
    r = np.linspace(0, c.radius, n // 4)
    top = np.stack(
        np.broadcast_arrays(
            c.center[0] + r[:, None] * np.cos(th)[None],
            c.center[1] + r[:, None] * np.sin(th)[None],
            np.full((r.size, th.size), c.height),
        ),
        -1,
    ).reshape(-1, 3)
    return np.concatenate([side, top])


def cuboid_surface(c: CuboidSolid, step: float = 0.1) -> np.ndarray:
    x0, y0 = c.corner
    x1, y1 = x0 + c.size[0], y0 + c.size[1]
    xs = np.arange(x0, x1 + step / 2, step)
    ys = np.arange(y0, y1 + step / 2, step)
    zs = np.arange(Z_FLOOR, c.height + step / 2, step)
    faces = []
    for xv in (x0, x1):
        yy, zz = np.meshgrid(ys, zs)
        faces.append(np.stack([np.full_like(yy, xv), yy, zz], -1).reshape(-1, 3))
    for yv in (y0, y1):
        xx, zz = np.meshgrid(xs, zs)
        faces.append(np.stack([xx, np.full_like(xx, yv), zz], -1).reshape(-1, 3))
    xx, yy = np.meshgrid(xs, ys)
    faces.append(np.stack([xx, yy, np.full_like(xx, c.height)], -1).reshape(-1, 3))
    return np.concatenate(faces)


def brute_force_distance(points: np.ndarray, surface: np.ndarray) -> np.ndarray:
    out = np.empty(len(points))
    for i, p in enumerate(points):
        out[i] = np.sqrt(((surface - p) ** 2).sum(axis=1)).min()
    return out


CYL = CylinderSolid("sonar", (10.0, -5.0), 6.0, 12.0)
CUB = CuboidSolid("reef", (20.0, 0.0), (8.0, 5.0), 7.0)


def inside_solid(solid, p: np.ndarray) -> np.ndarray:
    """Strictly inside ``solid`` (an independent membership test for the sign check)."""
    if isinstance(solid, CylinderSolid):
        radial = np.hypot(p[:, 0] - solid.center[0], p[:, 1] - solid.center[1])
        return (radial < solid.radius) & (p[:, 2] < solid.height)
    (x0, y0), (lx, ly) = solid.corner, solid.size
    return (
        (p[:, 0] > x0)
        & (p[:, 0] < x0 + lx)
        & (p[:, 1] > y0)
        & (p[:, 1] < y0 + ly)
        & (p[:, 2] < solid.height)
    )


@pytest.mark.parametrize("solid", [CYL, CUB], ids=["cylinder", "cuboid"])
def test_clearance_matches_brute_force(solid):
    if isinstance(solid, CylinderSolid):
        obstacles, surface, tol = StaticObstacles([solid]), cylinder_surface(solid), 0.12
        lo, hi = np.array([0.0, -15.0, -10.0]), np.array([20.0, 5.0, 25.0])
    else:
        obstacles, surface, tol = StaticObstacles(cuboids=[solid]), cuboid_surface(solid), 0.1
        lo, hi = np.array([14.0, -6.0, -10.0]), np.array([34.0, 11.0, 15.0])
    pts = np.random.default_rng(0).uniform(lo, hi, size=(300, 3))
    exact = obstacles.clearance(pts)
    brute = brute_force_distance(pts, surface)
    # Sign: negative exactly inside.
    np.testing.assert_array_equal(exact < 0, inside_solid(solid, pts))
    # Magnitude: the distance to the surface, up to the sampling spacing.
    assert np.all(brute >= np.abs(exact) - 1e-9)
    assert np.max(brute - np.abs(exact)) < tol


def test_fused_kernel_matches_numpy_reference():
    obstacles = StaticObstacles(
        [CYL, CylinderSolid("s2", (40.0, 10.0), 3.0, 30.0)],
        [CUB, CuboidSolid("r2", (-10.0, -10.0), (4.0, 30.0), 2.0)],
    )
    pts = np.random.default_rng(1).uniform(-20, 50, size=(20000, 3))
    each = obstacles.clearance_each(pts)
    got, nearest = obstacles.clearance_and_nearest(pts)
    np.testing.assert_allclose(got, each.min(axis=1), atol=1e-12)
    np.testing.assert_array_equal(nearest, each.argmin(axis=1))


def test_known_values_and_shapes():
    obstacles = StaticObstacles([CYL], [CUB])
    # Beside the cylinder's side, at mid height: radial gap.
    assert obstacles.clearance(np.array([10.0 + 9.0, -5.0, 5.0])) == pytest.approx(3.0)
    # Above the cylinder's top edge, diagonally: hypot of both gaps.
    assert obstacles.clearance(np.array([10.0 + 9.0, -5.0, 16.0])) == pytest.approx(5.0)
    # Deep inside the cuboid: minus the distance to the nearest face.
    assert obstacles.clearance(np.array([24.0, 2.5, 6.0])) == pytest.approx(-1.0)
    assert obstacles.clearance(np.zeros((2, 3, 4, 3))).shape == (2, 3, 4)
    assert np.isinf(StaticObstacles().clearance(np.zeros((5, 3)))).all()


def test_footprint_heights():
    obstacles = StaticObstacles([CYL], [CUB])
    gx, gy = np.meshgrid(np.arange(0.0, 35.0), np.arange(-15.0, 10.0))
    top = obstacles.footprint_heights(gx, gy)
    assert top[np.where((gx == 10) & (gy == -5))] == 12.0
    assert top[np.where((gx == 24) & (gy == 2))] == 7.0
    assert np.isneginf(top[np.where((gx == 0) & (gy == 9))]).all()


# Exact values on every side of each solid, through the kernel and the numpy reference alike:
# a face measured from the wrong corner, or a sign slip, moves one of them.
CYL_SIDES = [
    ((10.0, -5.0 + 9.0, 5.0), 3.0),  # beyond the side, along +y
    ((10.0 - 9.0, -5.0, 5.0), 3.0),  # beyond the side, along -x
    ((10.0, -5.0, 15.0), 3.0),  # above the top, over the centre
    ((10.0 + 5.0, -5.0, 0.0), -1.0),  # inside, nearest the side
    ((10.0, -5.0, 11.0), -1.0),  # inside, nearest the top
]
CUB_SIDES = [
    ((17.0, 2.5, 3.0), 3.0),  # west of x0
    ((30.0, 2.5, 3.0), 2.0),  # east of x1
    ((24.0, -1.5, 3.0), 1.5),  # south of y0
    ((24.0, 5.5, 3.0), 0.5),  # north of y1
    ((24.0, 2.5, 9.0), 2.0),  # above the top
    ((31.0, 9.0, 7.0), 5.0),  # beyond a vertical edge, level with the top
    ((31.0, 9.0, 19.0), 13.0),  # beyond a corner of the top
    ((27.5, 2.5, 0.0), -0.5),  # inside, nearest the east face
    ((24.0, 0.25, 0.0), -0.25),  # inside, nearest the south face
    ((24.0, 2.5, 6.5), -0.5),  # inside, nearest the top
]


@pytest.mark.parametrize(("solids", "cases"), [(([CYL], []), CYL_SIDES), (([], [CUB]), CUB_SIDES)])
def test_clearance_on_every_side(solids, cases):
    obstacles = StaticObstacles(*solids)
    pts = np.array([p for p, _ in cases])
    expected = np.array([d for _, d in cases])
    np.testing.assert_allclose(obstacles.clearance(pts), expected, atol=1e-12)
    np.testing.assert_allclose(obstacles.clearance_each(pts)[:, 0], expected, atol=1e-12)


def test_nearest_solid_is_indexed_cylinders_first():
    obstacles = StaticObstacles(
        [CYL, CylinderSolid("buoy", (-30.0, 40.0), 2.0, 20.0)],
        [CUB, CuboidSolid("wreck", (60.0, 60.0), (4.0, 4.0), 3.0)],
    )
    assert len(obstacles) == 4
    assert obstacles.names == ("sonar", "buoy", "reef", "wreck")
    assert obstacles.kinds == ("cylinder", "cylinder", "cuboid", "cuboid")
    pts = np.array([[19.0, -5.0, 5.0], [-30.0, 45.0, 0.0], [24.0, 5.5, 3.0], [62.0, 62.0, 5.0]])
    clearance, nearest = obstacles.clearance_and_nearest(pts)
    np.testing.assert_array_equal(nearest, [0, 1, 2, 3])
    np.testing.assert_allclose(clearance, [3.0, 3.0, 0.5, 2.0], atol=1e-12)
    each = obstacles.clearance_each(pts)
    assert each.shape == (4, 4)
    np.testing.assert_allclose(each[np.arange(4), nearest], clearance, atol=1e-12)
    # Points in any batch shape, as the planner queries (swarm, AUV, sample, 3).
    np.testing.assert_array_equal(
        obstacles.clearance_each(pts.reshape(2, 2, 3)), each.reshape(2, 2, 4)
    )
    # Equally near two solids: the first in scenario order, so reports name the same one.
    assert StaticObstacles([CYL, CYL]).clearance_and_nearest(np.array([19.0, -5.0, 5.0]))[1] == 0
    north_of_reef = np.array([24.0, 8.0, 3.0])  # 3 m from the reef, and from "bell" below
    assert StaticObstacles([], [CUB, CUB]).clearance_and_nearest(north_of_reef)[1] == 0
    bell = CylinderSolid("bell", (24.0, 14.0), 3.0, 9.0)
    clearance, nearest = StaticObstacles([bell], [CUB]).clearance_and_nearest(north_of_reef)
    assert clearance == 3.0 and nearest == 0


def test_solids_are_frozen():
    """StaticObstacles packs the solids' numbers once: a solid cannot change under it."""
    for solid, field in ((CYL, "radius"), (CUB, "height")):
        with pytest.raises(AttributeError):
            setattr(solid, field, 1.0)


def test_no_solids_no_nearest():
    clearance, nearest = StaticObstacles().clearance_and_nearest(np.zeros((3, 3)))
    assert np.isposinf(clearance).all()
    np.testing.assert_array_equal(nearest, [-1, -1, -1])
    assert StaticObstacles().clearance_each(np.zeros((2, 5, 3))).shape == (2, 5, 0)
    assert StaticObstacles().clearance_each(np.zeros((4, 3))).shape == (4, 0)


def test_large_queries_give_the_same_clearance():
    """A query big enough for the parallel kernel answers as the small one does."""
    obstacles = StaticObstacles([CYL], [CUB])
    pts = np.array([p for p, _ in CYL_SIDES + CUB_SIDES])
    small, small_nearest = obstacles.clearance_and_nearest(pts)
    reps = -(-PARALLEL_MIN_POINTS // len(pts))
    big, big_nearest = obstacles.clearance_and_nearest(np.tile(pts, (reps, 1)))
    np.testing.assert_array_equal(big, np.tile(small, reps))
    np.testing.assert_array_equal(big_nearest, np.tile(small_nearest, reps))
    np.testing.assert_array_equal(small_nearest, [0] * len(CYL_SIDES) + [1] * len(CUB_SIDES))


def test_footprint_includes_the_edges_and_keeps_the_tallest():
    shorter = CylinderSolid("pinnacle", (24.0, 2.0), 1.0, 3.0)
    taller = CylinderSolid("mast", (21.0, 1.0), 1.0, 10.0)
    obstacles = StaticObstacles([CYL, shorter, taller], [CUB])
    # On the cylinder's rim; on the cuboid's corners; inside both; just outside each edge.
    gx = np.array([16.0, 4.0, 10.0, 20.0, 28.0, 28.0, 24.0, 21.0, 19.5, 28.5, 24.0, 24.0])
    gy = np.array([-5.0, -5.0, 1.0, 0.0, 5.0, 0.0, 2.0, 1.0, 2.0, 2.0, -0.5, 5.5])
    top = obstacles.footprint_heights(gx, gy)
    np.testing.assert_array_equal(top[:8], [12.0, 12.0, 12.0, 7.0, 7.0, 7.0, 7.0, 10.0])
    assert np.isneginf(top[8:]).all()
