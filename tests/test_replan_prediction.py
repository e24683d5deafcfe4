"""Re-planning with prediction (§3.1.3, issue 13 point 1): a re-plan sees the moving
obstacles' forecast and routes round where they will be; the channel weights adapt
between an AUV's re-plans."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.environment.build import build_environment
from auvfleet.mission.replan import adapt_replan_weights, replan_remaining
from auvfleet.mission.simulate import run_mission
from auvfleet.mission.tracking import ObstacleTracker
from auvfleet.planning.channel_injection import DEFAULT_WEIGHTS
from auvfleet.planning.problem import problem_from_scenario
from auvfleet.scenario import load_scenario
from test_mission import auv, build, open_water, straight_plan

CROSSER = """
[dynamic]
radius = 4.0
accel_noise_var = [0.0, 0.0, 0.0]

[[dynamic.obstacles]]
name = "crosser"
start = [62.0, 8.0, 25.0]
velocity = [0.0, 1.0, 0.0]
waypoints = [[62.0, 78.0, 25.0]]
"""
START, GOAL = (10.0, 40.0, 25.0), (110.0, 40.0, 25.0)
HERE = np.array([40.0, 40.0, 25.0])  # where the AUV re-plans from


@pytest.fixture(scope="module")
def crossing():
    """The scene, and the obstacle observed for 10 s by the mission's own tracker."""
    scenario, env = build(open_water(auv("a", START, GOAL), extra=CROSSER))
    dyn = env.dynamic
    dt = scenario.mission.dt
    tracker = ObstacleTracker(dyn, dt, 10, alpha=scenario.mission.prediction_blend)
    rng = np.random.default_rng(0)
    state = dyn.initial_state()
    for _ in range(20):
        tracker.observe(state, HERE[None], np.array([200.0]), rng)
        state = dyn.step(state, dt, rng)
    return scenario, env, tracker, state


def true_gap(env, state, dt, t, points) -> float:
    """Least distance [m] from the timed path to the obstacle's real surface as it moves
    on from ``state``."""
    rng = np.random.default_rng(1)
    steps = int(np.ceil(t[-1] / dt)) + 1
    centres = [state.positions[0]]
    for _ in range(steps):
        state = env.dynamic.step(state, dt, rng)
        centres.append(state.positions[0])
    grid = dt * np.arange(len(centres))
    track = np.stack([np.interp(t, grid, np.asarray(centres)[:, c]) for c in range(3)], -1)
    return float(np.min(np.linalg.norm(points - track, axis=1)) - env.dynamic.radii[0])


def test_predicted_replan_avoids_the_obstacle_a_static_replan_crosses(crossing):
    scenario, env, tracker, state = crossing
    ms = scenario.mission
    budget = {"particles": 40, "iterations": 40, "algorithm": "imopso", "seed": 3}
    static = replan_remaining(scenario, env, 0, HERE, **budget)
    forecast = tracker.forecast(
        state, round(ms.replan_horizon / ms.dt), margin=scenario.safety.delta_min, alpha=0.7
    )
    predicted = replan_remaining(scenario, env, 0, HERE, forecast=forecast, **budget)
    assert static.feasible and predicted.feasible
    # The static re-plan flies into the crossing obstacle; the predicted one keeps clear
    # of it with the margin, and the validator found no predicted conflict.
    assert true_gap(env, state, ms.dt, static.t, static.points) < 0.0
    assert true_gap(env, state, ms.dt, predicted.t, predicted.points) > 1.0
    assert predicted.predicted_conflicts == 0


def test_channel_weights_adapt_by_the_papers_rule():
    scenario = load_scenario("default").scenario
    problem = problem_from_scenario(scenario, build_environment(scenario))
    w = adapt_replan_weights(problem, DEFAULT_WEIGHTS, eta=0.8)
    assert w.sum() == pytest.approx(1.0) and (w >= 0).all()
    # The scene's channels score differently under different weights: they move, and
    # not at all with η = 0 (the rule, not a fixed change).
    assert np.abs(w - np.array(DEFAULT_WEIGHTS)).max() > 1e-3
    np.testing.assert_allclose(adapt_replan_weights(problem, DEFAULT_WEIGHTS, eta=0.0), 1 / 3)


@pytest.mark.slow
def test_mission_replans_on_a_predicted_conflict_and_stays_safe():
    # Crossing where the AUV, on schedule, would meet it (2.9 m between centres).
    extra = CROSSER.replace("[62.0, 8.0, 25.0]", "[45.0, 12.0, 25.0]").replace(
        "[[62.0, 78.0", "[[45.0, 78.0"
    )
    scenario, env = build(open_water(auv("a", START, GOAL), extra=extra))
    result = run_mission(scenario, env, straight_plan(scenario), seed=2)
    replans = [e for e in result.events if e["event"] == "replan"]
    assert any("predicted conflict with crosser" in e["detail"] for e in replans)
    assert result.metrics["predicted_replans"] >= 1
    assert result.metrics["weight_adaptations"] == result.metrics["replans"]
    assert result.collisions == [] and result.reached == {"a": True}
    off = scenario.model_copy(
        update={"mission": scenario.mission.model_copy(update={"replan_prediction": False})}
    )
    plain = run_mission(off, env, straight_plan(off), seed=2)
    assert plain.metrics["predicted_replans"] == 0
    assert not any("predicted" in e["detail"] for e in plain.events)
