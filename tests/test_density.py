"""Obstacle density ρ_obs (docs/model.md): occupancy discs and moving-sphere cross-sections."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.environment.density import DensityField, disc_overlap_area
from auvfleet.environment.obstacles import CylinderSolid, StaticObstacles


def test_disc_overlap_area_cases():
    r = 3.0
    assert disc_overlap_area(10.0, r, 2.0) == 0.0  # apart
    assert disc_overlap_area(0.5, r, 1.0) == pytest.approx(np.pi)  # contained
    d = 2.0  # two equal discs: 2 r² acos(d / 2r) − (d / 2) sqrt(4r² − d²)
    expected = 2 * r**2 * np.arccos(d / (2 * r)) - d / 2 * np.sqrt(4 * r**2 - d**2)
    assert disc_overlap_area(d, r, r) == pytest.approx(expected)
    # Against Monte Carlo for unequal discs.
    rng = np.random.default_rng(0)
    pts = rng.uniform(-4, 4, size=(400_000, 2))
    in_both = (np.hypot(*pts.T) < 3.0) & (np.hypot(pts[:, 0] - 2.5, pts[:, 1]) < 1.5)
    mc = in_both.mean() * 64.0
    assert disc_overlap_area(2.5, 3.0, 1.5) == pytest.approx(mc, rel=0.02)


@pytest.fixture(scope="module")
def field():
    # Flat seabed at z = 10 in a 100 × 100 × 50 box, one wide cylinder up to z = 40.
    obstacles = StaticObstacles([CylinderSolid("c", (50.0, 50.0), 20.0, 40.0)])

    def blocked(p):
        return (p[..., 2] < 10.0) | (obstacles.clearance(p) < 0)

    return DensityField.from_occupancy([[0, 100], [0, 100], [0, 50]], 1.0, blocked, radius=5.0)


def test_global_density_is_blocked_volume_fraction(field):
    seabed = 10.0 / 50.0
    column = np.pi * 20.0**2 * 30.0 / (100 * 100 * 50)
    assert field.global_density == pytest.approx(seabed + column, rel=0.01)


def test_local_density_values(field):
    open_water = np.array([10.0, 10.0, 30.0])
    in_column = np.array([50.0, 50.0, 30.0])
    on_edge = np.array([70.0, 50.0, 30.0])  # on the cylinder's side: about half the disc
    above = np.array([50.0, 50.0, 45.0])
    rho = field.local(np.stack([open_water, in_column, on_edge, above]))
    assert rho[0] == pytest.approx(0.0, abs=1e-9)
    assert rho[1] == pytest.approx(1.0, abs=1e-9)
    assert rho[2] == pytest.approx(0.5, abs=0.08)
    assert rho[3] == pytest.approx(0.0, abs=1e-9)
    assert field.local(np.zeros((2, 3, 4, 3))).shape == (2, 3, 4)


def test_moving_sphere_adds_its_cross_section(field):
    p = np.array([[10.0, 10.0, 30.0]])
    # A sphere of radius 3 centred 1 m below p: cross-section radius sqrt(8) inside the disc.
    rho = field.local(p, dynamic_positions=np.array([[10.0, 10.0, 29.0]]), dynamic_radii=[3.0])
    assert rho[0] == pytest.approx(8.0 / 25.0, rel=1e-6)
    # Out of vertical reach it adds nothing.
    far = field.local(p, dynamic_positions=np.array([[10.0, 10.0, 40.0]]), dynamic_radii=[3.0])
    assert far[0] == pytest.approx(0.0, abs=1e-9)
