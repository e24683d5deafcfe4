"""Terrain: bilinear height queries and the procedural model of Sun & Lv 2025 §2.1."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.environment._grid import bilinear, bilinear_reference
from auvfleet.environment.terrain import SeamountShape, Terrain, smoothed_noise
from auvfleet.scenario.terrain_grid import grid_axis


@pytest.fixture
def grid_terrain():
    rng = np.random.default_rng(1)
    x = np.linspace(0.0, 50.0, 26)
    y = np.linspace(-10.0, 30.0, 21)
    return Terrain(x, y, rng.normal(10.0, 3.0, (21, 26)))


def test_exact_on_grid_nodes(grid_terrain):
    t = grid_terrain
    gx, gy = np.meshgrid(t.x, t.y)
    np.testing.assert_allclose(t.height(np.stack([gx, gy], -1)), t.heights, rtol=0, atol=1e-12)


def test_linear_between_nodes(grid_terrain):
    t = grid_terrain
    # Along x between two nodes the height is a straight line between their values.
    s = np.linspace(0.0, 1.0, 11)
    xs = t.x[3] + s * (t.x[4] - t.x[3])
    got = t.height(np.stack([xs, np.full_like(xs, t.y[5])], -1))
    np.testing.assert_allclose(got, (1 - s) * t.heights[5, 3] + s * t.heights[5, 4], atol=1e-12)
    # At a cell centre the height is the mean of the four corners.
    cx, cy = 0.5 * (t.x[7] + t.x[8]), 0.5 * (t.y[2] + t.y[3])
    corners = t.heights[2:4, 7:9].mean()
    assert float(t.height(np.array([cx, cy]))) == pytest.approx(corners, abs=1e-12)


def test_kernel_matches_reference_and_clamps(grid_terrain):
    t = grid_terrain
    rng = np.random.default_rng(2)
    q = rng.uniform([-20, -30], [70, 50], size=(5000, 2))  # many outside the grid
    fast = bilinear(t.heights, t.x, t.y, q[:, 0], q[:, 1])
    ref = bilinear_reference(t.heights, t.x, t.y, q[:, 0], q[:, 1])
    np.testing.assert_allclose(fast, ref, atol=1e-12)
    # Outside the grid the edge value holds.
    assert float(t.height(np.array([-100.0, t.y[4]]))) == pytest.approx(t.heights[4, 0])


def test_any_leading_shape(grid_terrain):
    pts = np.random.default_rng(3).uniform(0, 30, size=(4, 3, 5, 3))
    h = grid_terrain.height(pts)
    assert h.shape == (4, 3, 5)
    np.testing.assert_allclose(h[1, 2], grid_terrain.height(pts[1, 2]))


def test_grid_axis_covers_domain():
    ax = grid_axis(0.0, 200.0, 1.0)
    assert ax.size == 201 and ax[0] == 0.0 and ax[-1] == 200.0


def test_smoothed_noise_statistics():
    rng = np.random.default_rng(4)
    noise = smoothed_noise((200, 200), 1.0, 4.0, rng)
    assert noise.std() == pytest.approx(1.0, rel=1e-9)
    # Correlated over the kernel length: neighbours nearly equal, far cells independent.
    lag1 = np.corrcoef(noise[:, :-1].ravel(), noise[:, 1:].ravel())[0, 1]
    lag40 = np.corrcoef(noise[:, :-40].ravel(), noise[:, 40:].ravel())[0, 1]
    assert lag1 > 0.9
    assert abs(lag40) < 0.1


def _procedural(seed, mounts=()):
    x = grid_axis(0, 100, 1.0)
    y = grid_axis(0, 80, 1.0)
    return Terrain.procedural(
        x,
        y,
        amplitude=2.0,
        scale=10.0,
        offset=8.0,
        noise_std=1.0,
        noise_length=4.0,
        roughness_std=0.5,
        seamounts=mounts,
        rng=np.random.default_rng(seed),
    )


def test_procedural_is_deterministic():
    a, b, c = _procedural(5), _procedural(5), _procedural(6)
    np.testing.assert_array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, c.heights)


def test_seamount_rises_to_its_height():
    mount = SeamountShape(center=(50.0, 40.0), height=40.0, sigma=(10.0, 6.0))
    t = _procedural(5, [mount])
    flat = _procedural(5)
    peak = float(t.height(np.array([50.0, 40.0])))
    # The peak is max(base, 40) plus roughness of std 0.5.
    assert peak == pytest.approx(40.0, abs=2.5)
    # Far from the seamount the terrain is the base terrain plus the same roughness draw.
    assert float(t.height(np.array([5.0, 5.0]))) == pytest.approx(
        float(flat.height(np.array([5.0, 5.0]))), abs=1e-9
    )
    # The seamount is elongated along x (σx > σy): at equal offsets, higher along x.
    assert t.height(np.array([62.0, 40.0])) > t.height(np.array([50.0, 52.0]))
