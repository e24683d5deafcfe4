"""Static solids: exact signed clearance against brute-force sampling of their surfaces."""

from __future__ import annotations

import numpy as np
import pytest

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
