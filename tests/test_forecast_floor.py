"""The mission's forecast of a moving obstacle keeps it where the obstacle model does:
above the floor, in the box (found by the reliability campaign: in a canyon scene an
obstacle slid up the rising seabed at ~4 m/s, its velocity's z still 0; the forecast
saw it stay low, and it rose into an AUV)."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.environment.build import build_loaded
from auvfleet.environment.random_scenes import SCENARIO_FILE, random_scenario, write_scene
from auvfleet.mission.simulate import run_mission
from auvfleet.mission.tracking import ObstacleTracker
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario.load import load_scenario
from test_mission import auv, build, open_water

RAMP = """
[[seamounts]]
center = [90.0, 40.0]
height = 30.0
sigma = [18.0, 18.0]

[dynamic]
radius = 3.0
accel_noise_var = [0.0, 0.0, 0.0]

[[dynamic.obstacles]]
name = "climber"
start = [30.0, 40.0, 8.0]
velocity = [1.5, 0.0, 0.0]
waypoints = [[115.0, 40.0, 8.0]]
"""


def _lowest(dyn, centres):
    """floor(x, y) + R + Δh_safe at each centre (..., N, 3)."""
    ground = dyn.floor(centres.reshape(-1, 3)[:, :2]).reshape(centres.shape[:-1])
    return ground + dyn.radii + dyn.model.terrain_margin


def _ramp_scene():
    return build(open_water(auv("a", (10.0, 20.0, 25.0), (110.0, 60.0, 25.0)), extra=RAMP))


def test_keep_inside_is_the_simulators_clamp():
    _, env = _ramp_scene()
    dyn = env.dynamic
    rng = np.random.default_rng(0)
    state = dyn.initial_state()
    rose = 0.0
    for _ in range(80):
        new = dyn.step(state, 0.5, rng)
        np.testing.assert_array_equal(dyn.keep_inside(new.positions), new.positions)
        rose = max(rose, float(new.positions[0, 2] - state.positions[0, 2]) / 0.5)
        state = new
    assert rose > 1.0  # it climbs the ramp...
    assert abs(state.velocities[0, 2]) < 1e-12  # ...with no vertical velocity of its own
    low = state.positions.copy()
    low[0, 2] = -5.0
    lifted = dyn.keep_inside(low)
    assert lifted[0, 2] == pytest.approx(_lowest(dyn, low)[0])
    nan = np.full((2, 1, 3), np.nan)
    assert np.isnan(dyn.keep_inside(nan)).all()


def test_the_forecast_of_an_obstacle_climbing_a_slope_stays_above_the_floor():
    scenario, env = _ramp_scene()
    dyn = env.dynamic
    dt, horizon = scenario.mission.dt, 10
    tracker = ObstacleTracker(dyn, dt, horizon, alpha=scenario.mission.prediction_blend)
    rng = np.random.default_rng(0)
    state = dyn.initial_state()
    truth = []
    for _ in range(60):
        tracker.observe(state, np.array([[60.0, 40.0, 25.0]]), np.array([200.0]), rng)
        state = dyn.step(state, dt, rng)
        truth.append(state.positions[0].copy())
    hazards = tracker.predict(state)
    assert np.all(hazards.positions[..., 2] >= _lowest(dyn, hazards.positions) - 1e-9)
    # On the ramp, the floor is what lifts the forecast: it is above the unclamped one.
    assert hazards.positions[-1, 0, 2] > state.positions[0, 2] + 0.5
    forecast = tracker.forecast(state, 40, margin=3.0, alpha=0.7)
    assert np.all(forecast.centres[..., 2] >= _lowest(dyn, forecast.centres) - 1e-9)


def test_the_canyon_mission_of_the_campaign_is_safe(tmp_path):
    """The campaign's mission 18 (canyon, seed 4): auv-2 came within −0.24 m of contact-1
    as it rose with the ground; 0.74 m before the speed changes of 2026-12-22."""
    write_scene(random_scenario(4, "canyon", 2, size=300.0, max_current=0.5), tmp_path)
    loaded = load_scenario(tmp_path / SCENARIO_FILE)
    scenario, env = loaded.scenario, build_loaded(loaded)
    plan = plan_fleet(scenario, env, seed=4, params={"particles": 20, "iterations": 10})
    assert plan.feasible
    result = run_mission(scenario, env, plan, seed=4)
    assert result.collisions == []
    assert result.metrics["min_obstacle_distance"] > 1.0
