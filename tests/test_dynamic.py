"""Moving obstacles: the Newtonian model of §2.2.2 of the paper, its clamps, waypoint cycling."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.environment.build import build_dynamic, build_terrain
from auvfleet.environment.dynamic import DynamicModel, DynamicObstacles
from auvfleet.scenario import load_scenario


@pytest.fixture(scope="module")
def default_scene():
    scenario = load_scenario("default", check=False).scenario
    terrain = build_terrain(scenario)
    return terrain, build_dynamic(scenario, terrain), scenario


def flat(floor_z: float = 0.0):
    return lambda xy: np.full(np.shape(xy)[:-1], floor_z)


BOX = [[-1000.0, 1000.0], [-1000.0, 1000.0], [-1000.0, 1000.0]]


def test_stays_above_base_terrain_for_10000_steps(default_scene):
    terrain, dynamic, scenario = default_scene
    track = dynamic.simulate(10_000 * 0.5, 0.5, np.random.default_rng(0))
    assert track.positions.shape == (10_001, 4, 3)
    xy = track.positions[..., :2]
    base = _base(terrain, xy)
    margin = scenario.dynamic.terrain_margin
    assert np.all(track.positions[..., 2] >= base + margin - 1e-9)
    # ... and inside the box, below the surface.
    lo, hi = dynamic.bounds[:, 0], dynamic.bounds[:, 1]
    assert np.all(track.positions >= lo) and np.all(track.positions <= hi)


def _base(terrain, xy):
    from auvfleet.environment._grid import bilinear

    return bilinear(terrain.base, terrain.x, terrain.y, xy[..., 0], xy[..., 1])


def test_drift_towards_goal_on_average():
    # Noise on, a far goal: the mean over many noisy runs closes in along the goal line.
    n = 200
    obstacles = DynamicObstacles(
        [f"o{i}" for i in range(n)],
        np.full(n, 1.0),
        np.zeros((n, 3)),
        np.zeros((n, 3)),
        [np.array([[500.0, 0.0, 0.0]])] * n,
        DynamicModel(),
        flat(-1000.0),
        BOX,
    )
    track = obstacles.simulate(60.0, 0.5, np.random.default_rng(1))
    progress = track.positions[:, :, 0].mean(axis=1)
    assert np.all(np.diff(progress[::10]) > 0)  # steadily towards the goal
    # With linear damping the terminal speed is κ/γ; the mean x-velocity approaches it.
    m = DynamicModel()
    assert track.velocities[-20:, :, 0].mean() == pytest.approx(
        m.tendency_gain / m.damping, rel=0.1
    )
    # The noise spreads the obstacles across the goal line without a net bias.
    assert abs(track.positions[-1, :, 1].mean()) < 3 * track.positions[-1, :, 1].std() / np.sqrt(n)


def test_quadratic_damping_terminal_speed():
    quiet = DynamicModel(
        damping_model="quadratic",
        damping=0.3,
        accel_noise_var=(0, 0, 0),
        velocity_noise=0.0,
        position_noise=0.0,
    )
    obstacles = DynamicObstacles(
        ["o"], [1.0], [[0, 0, 0]], [[0, 0, 0]], [np.array([[1e4, 0, 0]])], quiet, flat(-1e3), BOX
    )
    track = obstacles.simulate(100.0, 0.1, np.random.default_rng(0))
    assert np.linalg.norm(track.velocities[-1, 0]) == pytest.approx(np.sqrt(0.3 / 0.3), rel=1e-3)


def test_waypoints_cycle():
    quiet = DynamicModel(accel_noise_var=(0, 0, 0), velocity_noise=0.0, position_noise=0.0)
    waypoints = np.array([[20.0, 0.0, 0.0], [20.0, 20.0, 0.0], [0.0, 0.0, 0.0]])
    obstacles = DynamicObstacles(
        ["o"], [2.0], [[0, 0, 0]], [[0, 0, 0]], [waypoints], quiet, flat(-1e3), BOX
    )
    rng = np.random.default_rng(0)
    state = obstacles.initial_state()
    visited = [int(state.targets[0])]
    for _ in range(2000):
        state = obstacles.step(state, 0.2, rng)
        if state.targets[0] != visited[-1]:
            visited.append(int(state.targets[0]))
    # It works through its list in order and starts over: 0, 1, 2, 0, 1, ...
    assert visited[:5] == [0, 1, 2, 0, 1]


def test_clamp_to_floor_and_surface():
    quiet = DynamicModel(
        accel_noise_var=(0, 0, 0), velocity_noise=0.0, position_noise=0.0, terrain_margin=1.0
    )
    box = [[0.0, 100.0], [0.0, 100.0], [0.0, 30.0]]
    obstacles = DynamicObstacles(
        ["down", "up"],
        [2.0, 2.0],
        [[50, 50, 15], [50, 50, 15]],
        [[0, 0, 0], [0, 0, 0]],
        [np.array([[50.0, 50.0, -50.0]]), np.array([[50.0, 50.0, 500.0]])],
        quiet,
        flat(5.0),
        box,
    )
    track = obstacles.simulate(60.0, 0.5, np.random.default_rng(0))
    assert track.positions[-1, 0, 2] == pytest.approx(5.0 + 2.0 + 1.0)
    assert track.positions[-1, 1, 2] == pytest.approx(30.0 - 2.0)


def test_same_seed_same_track(default_scene):
    _, dynamic, _ = default_scene
    a = dynamic.simulate(50.0, 0.5, np.random.default_rng(9))
    b = dynamic.simulate(50.0, 0.5, np.random.default_rng(9))
    c = dynamic.simulate(50.0, 0.5, np.random.default_rng(10))
    np.testing.assert_array_equal(a.positions, b.positions)
    assert not np.array_equal(a.positions, c.positions)
