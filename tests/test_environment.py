"""The Environment: batch queries of any leading shape, consistent with its parts."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.environment.build import build_environment
from auvfleet.scenario.load import parse_scenario


@pytest.fixture(scope="module")
def small_env(small_scenario_text):
    return build_environment(parse_scenario(small_scenario_text).scenario)


def test_water_seabed_and_box(small_env):
    env = small_env
    seabed = float(env.seabed(np.array([20.0, 20.0])))
    above = np.array([20.0, 20.0, seabed + 1.0])
    below = np.array([20.0, 20.0, seabed - 1.0])
    outside = np.array([-1.0, 20.0, 30.0])
    pts = np.stack([above, below, outside])
    np.testing.assert_array_equal(env.in_water(pts), [True, False, False])
    np.testing.assert_array_equal(env.in_domain(pts), [True, True, False])
    np.testing.assert_allclose(env.altitude(pts[:2]), [1.0, -1.0], atol=1e-12)


def test_solids_are_not_free(small_env):
    inside = np.array([60.0, 40.0, 30.0])  # in the cylinder 'sonar-1' (top z = 40)
    over = np.array([60.0, 40.0, 45.0])
    assert small_env.clearance(inside) == pytest.approx(-8.0)
    assert small_env.clearance(over) == pytest.approx(5.0)
    np.testing.assert_array_equal(small_env.is_free(np.stack([inside, over])), [False, True])


def test_queries_take_any_leading_shape(small_env):
    rng = np.random.default_rng(0)
    pts = rng.uniform([0, 0, 10], [100, 80, 45], size=(3, 2, 7, 3))
    t = rng.uniform(0, 100, size=(3, 2, 7))
    for query in (small_env.in_water, small_env.clearance, small_env.altitude, small_env.density):
        assert query(pts).shape == (3, 2, 7)
    cur = small_env.current(pts, t)
    assert cur.shape == (3, 2, 7, 3)
    np.testing.assert_allclose(cur[1, 0], small_env.current(pts[1, 0], t[1, 0]))
    np.testing.assert_array_equal(cur[..., 2], 0.0)


def test_elevation_forced_to_obstacle_heights(small_env):
    elev = small_env.elevation()
    ix = np.searchsorted(small_env.terrain.x, 60.0)
    iy = np.searchsorted(small_env.terrain.y, 40.0)
    assert elev[iy, ix] == 40.0
    jx = np.searchsorted(small_env.terrain.x, 80.0)
    jy = np.searchsorted(small_env.terrain.y, 16.0)
    assert elev[jy, jx] == 20.0
    # Elsewhere it is the seabed.
    assert elev[0, 0] == small_env.terrain.heights[0, 0]


def test_same_seed_identical_other_seed_different(small_text):
    scenario = parse_scenario(
        small_text.replace('mode = "frozen"', 'mode = "navier-stokes"').replace(
            "duration = 100.0", "duration = 20.0"
        )
    ).scenario
    a = build_environment(scenario)
    b = build_environment(scenario)
    c = build_environment(scenario, seed=scenario.seed + 1)
    np.testing.assert_array_equal(a.terrain.heights, b.terrain.heights)
    np.testing.assert_array_equal(a.current_field.u, b.current_field.u)
    np.testing.assert_array_equal(a.density_field.local_grid, b.density_field.local_grid)
    assert not np.array_equal(a.terrain.heights, c.terrain.heights)


def test_density_sees_the_scene(small_env):
    env = small_env
    assert 0.0 < env.global_density < 1.0
    rho = env.density(np.array([[60.0, 40.0, 30.0], [20.0, 70.0, 45.0]]))
    # At the axis of the 8 m cylinder the 10 m disc is (8/10)² blocked; open water is free.
    assert rho[0] == pytest.approx(0.64, abs=0.03)
    assert rho[1] == pytest.approx(0.0, abs=1e-9)
