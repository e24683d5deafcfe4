"""Terrain routes (issue 12, point 2): the way round land the boundary injection seeds."""

from __future__ import annotations

import numpy as np

from auvfleet.planning.problem import problem_from_scenario
from auvfleet.planning.terrain_routes import route_knots, terrain_routes

SURFACE = 40.0


def two_islands(terrain_scene, gap: float = 60.0):
    """400 m × 300 m of 30 m deep water, two islands side by side across the middle with
    a channel of ``gap`` metres between them; an AUV whose straight line crosses the
    western island, one whose line stays south of both."""
    x = np.arange(0.0, 400.0 + 1e-9, 5.0)
    y = np.arange(0.0, 300.0 + 1e-9, 5.0)
    gx, gy = np.meshgrid(x, y)
    heights = np.full(gx.shape, SURFACE - 30.0)
    west = (np.abs(gx - (200.0 - gap / 2 - 80.0)) <= 80.0) & (np.abs(gy - 150.0) <= 60.0)
    east = (np.abs(gx - (200.0 + gap / 2 + 80.0)) <= 80.0) & (np.abs(gy - 150.0) <= 60.0)
    heights[west | east] = SURFACE
    auvs = """
[[auvs]]
name = "across"
start = [120.0, 20.0, 25.0]
goal = [140.0, 280.0, 25.0]
[[auvs]]
name = "south"
start = [20.0, 30.0, 25.0]
goal = [380.0, 40.0, 25.0]
"""
    return terrain_scene(heights, 5.0, SURFACE, auvs)


def test_the_route_goes_through_the_channel_between_two_islands(terrain_scene):
    scenario, env = two_islands(terrain_scene)
    problem = problem_from_scenario(scenario, env)
    routes = terrain_routes(env, problem.settings)
    assert routes.blocked.tolist() == [True, False]  # only 'across' crosses land
    route = routes.routes[0]
    # Where it crosses the islands' latitude band it is in the channel, x in (170, 230).
    f = np.linspace(0.0, 1.0, 4001)[:, None]
    legs = [route[i] + f * (route[i + 1] - route[i]) for i in range(len(route) - 1)]
    line = np.concatenate(legs)
    band = np.abs(line[:, 1] - 150.0) <= 60.0
    assert band.any()
    assert np.all((line[band, 0] > 170.0) & (line[band, 0] < 230.0))
    # The route never stands on land, and its knots sit in water deep enough.
    assert np.all(env.terrain.height(np.column_stack([line, np.zeros(len(line))])) < SURFACE)
    knots = route_knots(routes, problem.settings, 0, problem.model.n_knots, SURFACE)
    assert knots.shape == (problem.model.n_knots, 3)
    altitude = knots[:, 2] - env.terrain.height(knots)
    assert np.all(altitude >= scenario.auvs[0].altitude[0])
    assert np.all(knots[:, 2] < SURFACE)


def test_seeded_particles_of_a_blocked_auv_follow_its_route(terrain_scene):
    scenario, env = two_islands(terrain_scene)
    problem = problem_from_scenario(scenario, env)
    X = problem.boundary_candidates(8, np.random.default_rng(0))
    knots = X.reshape(8, 2, problem.model.n_knots, 3)
    base = route_knots(problem.terrain_routes, problem.settings, 0, problem.model.n_knots, SURFACE)
    cell = float(problem.terrain_routes.x[1] - problem.terrain_routes.x[0])
    # Jittered by at most a quarter cell across and 2 m in depth, all different.
    assert np.all(np.abs(knots[:, 0, :, :2] - base[None, :, :2]) <= 0.25 * cell + 1e-9)
    assert np.all(np.abs(knots[:, 0, :, 2] - base[None, :, 2]) <= 2.0 + 1e-9)
    assert len({k.tobytes() for k in knots[:, 0]}) == 8


def test_a_closed_channel_sends_the_route_round_the_islands(terrain_scene):
    scenario, env = two_islands(terrain_scene, gap=0.0)
    problem = problem_from_scenario(scenario, env)
    routes = terrain_routes(env, problem.settings)
    # Round the islands' outer ends is still water: a longer route exists.
    route = routes.routes[0]
    assert route is not None
    assert np.max(np.abs(route[:, 0] - 200.0)) > 150.0


def test_terrain_channels_are_found_between_the_two_islands(terrain_scene):
    scenario, env = two_islands(terrain_scene)
    routes = terrain_routes(env, problem_from_scenario(scenario, env).settings)
    channels = routes.channels[0]
    iy, ix = (np.abs(routes.y - 150.0)).argmin(), (np.abs(routes.x - 110.0)).argmin()
    west = int(channels.labels[iy, ix])
    east = int(channels.labels[iy, (np.abs(routes.x - 290.0)).argmin()])
    assert west > 0 and east > 0 and west != east  # two islands, two obstacles
    gap = channels.between(west, east)
    assert gap.any()
    mid = channels.segments[gap].mean(axis=1)
    # The ridges between them run down the channel's middle, the whole of its length ...
    assert np.all(np.abs(mid[:, 0] - 200.0) < 10.0)
    inside = np.abs(mid[:, 1] - 150.0) <= 60.0
    assert np.ptp(mid[inside, 1]) > 100.0
    # ... and measure its width there, 60 m less a cell (cell centres stand for edges),
    # wider past its mouths.
    assert np.allclose(channels.widths[gap][inside], 55.0, atol=2.5)
    assert np.all(channels.widths[gap][~inside] > 55.0)


def shoal_bar(terrain_scene):
    """400 m × 300 m of 30 m deep water crossed at y = 150 by a bar of shoals 8 m under
    the surface from x = 0 to 300; deep water round its eastern end. One AUV 15 m above
    the seabed either side of the bar, 40 m from it: climbing at its limit (0.2) it cannot
    rise the 20 m over the bar straight ahead in time."""
    x = np.arange(0.0, 400.0 + 1e-9, 5.0)
    y = np.arange(0.0, 300.0 + 1e-9, 5.0)
    gx, gy = np.meshgrid(x, y)
    heights = np.full(gx.shape, SURFACE - 30.0)
    heights[(np.abs(gy - 150.0) <= 10.0) & (gx <= 300.0)] = SURFACE - 8.0
    auvs = """
[[auvs]]
name = "deep"
start = [150.0, 100.0, 25.0]
goal = [150.0, 200.0, 25.0]
speed = 1.5
max_vertical_speed = 0.3
"""
    return terrain_scene(heights, 5.0, SURFACE, auvs)


def test_a_shoal_is_crossed_only_where_the_auv_can_climb_over_it_in_time(terrain_scene):
    scenario, env = shoal_bar(terrain_scene)
    problem = problem_from_scenario(scenario, env)
    s = problem.settings
    routes = terrain_routes(env, s)
    # The water over the bar is deep enough for the band, but not straight ahead at 0.2.
    assert routes.blocked.tolist() == [True]
    route = routes.routes[0]
    f = np.linspace(0.0, 1.0, 2001)[:, None]
    line = np.concatenate([route[i] + f * (route[i + 1] - route[i]) for i in range(len(route) - 1)])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(line, axis=0), axis=1))])
    over = (np.abs(line[:, 1] - 150.0) <= 10.0) & (line[:, 0] <= 300.0)
    if over.any():  # where it crosses the bar, it has had the run to climb 20 m, both ways
        k = s.climb_ceiling[0] / np.sqrt(1.0 - s.climb_ceiling[0] ** 2)
        rise = (SURFACE - 8.0) + s.altitude_floor[0] + 1.0 - 25.0
        assert np.all(np.minimum(arc[over], arc[-1] - arc[over]) * k >= rise)
    # The seeded knots' path keeps the band and the climb limit.
    knots = route_knots(routes, problem.settings, 0, problem.model.n_knots, SURFACE)
    path = problem.paths(knots.reshape(1, -1))[0, 0]
    altitude = path[:, 2] - env.terrain.height(path)
    assert altitude.min() >= scenario.auvs[0].altitude[0]
    climb = np.abs(np.diff(path[:, 2])) / np.linalg.norm(np.diff(path, axis=0), axis=1)
    assert climb.max() <= scenario.auvs[0].climb_limit
