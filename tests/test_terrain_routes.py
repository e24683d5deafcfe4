"""Terrain routes (issue 12, point 2): the way round land the boundary injection seeds."""

from __future__ import annotations

import numpy as np

from auvfleet.environment.build import build_environment
from auvfleet.planning.problem import problem_from_scenario
from auvfleet.planning.terrain_routes import route_knots, terrain_routes
from auvfleet.scenario.load import parse_scenario

SURFACE = 40.0


def two_islands(tmp_path, gap: float = 60.0):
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
    np.save(tmp_path / "islands.npy", heights)
    text = f"""
name = "two-islands"
[domain]
x = [0.0, 400.0]
y = [0.0, 300.0]
z = [0.0, {SURFACE}]
[terrain]
resolution = 5.0
file = "islands.npy"
[current]
mode = "frozen"
duration = 100.0
snapshot_dt = 10.0
grid = 32
margin = 10.0
[[current.layers]]
z = 20.0
background = [0.0, 0.0]
[[auvs]]
name = "across"
start = [120.0, 20.0, 25.0]
goal = [140.0, 280.0, 25.0]
[[auvs]]
name = "south"
start = [20.0, 30.0, 25.0]
goal = [380.0, 40.0, 25.0]
"""
    (tmp_path / "s.toml").write_text(text, "utf-8")
    loaded = parse_scenario(text, base_dir=tmp_path)
    return loaded.scenario, build_environment(
        loaded.scenario, terrain_heights=loaded.terrain_heights
    )


def test_the_route_goes_through_the_channel_between_two_islands(tmp_path):
    scenario, env = two_islands(tmp_path)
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


def test_seeded_particles_of_a_blocked_auv_follow_its_route(tmp_path):
    scenario, env = two_islands(tmp_path)
    problem = problem_from_scenario(scenario, env)
    X = problem.boundary_candidates(8, np.random.default_rng(0))
    knots = X.reshape(8, 2, problem.model.n_knots, 3)
    base = route_knots(problem.terrain_routes, problem.settings, 0, problem.model.n_knots, SURFACE)
    cell = float(problem.terrain_routes.x[1] - problem.terrain_routes.x[0])
    # Jittered by at most a quarter cell across and 2 m in depth, all different.
    assert np.all(np.abs(knots[:, 0, :, :2] - base[None, :, :2]) <= 0.25 * cell + 1e-9)
    assert np.all(np.abs(knots[:, 0, :, 2] - base[None, :, 2]) <= 2.0 + 1e-9)
    assert len({k.tobytes() for k in knots[:, 0]}) == 8


def test_a_closed_channel_sends_the_route_round_the_islands(tmp_path):
    scenario, env = two_islands(tmp_path, gap=0.0)
    problem = problem_from_scenario(scenario, env)
    routes = terrain_routes(env, problem.settings)
    # Round the islands' outer ends is still water: a longer route exists.
    route = routes.routes[0]
    assert route is not None
    assert np.max(np.abs(route[:, 0] - 200.0)) > 150.0
