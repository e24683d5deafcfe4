"""A re-plan is no worse than the plain ways on, and two AUVs do not swap priority every
step (issue 14: found while chasing the speed's chatter; an AUV in open water re-planned
onto a 369 m path for 12 m to go and never reached its goal)."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.mission import fleet
from auvfleet.mission.fleet import FleetSimulation
from auvfleet.mission.replan import replan_remaining
from auvfleet.mission.simulate import run_mission
from test_mission import auv, build, open_water, straight_plan

BUDGET = {"particles": 40, "iterations": 40, "algorithm": "imopso"}


def _length(points) -> float:
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_short_replan_in_open_water_is_about_straight(seed):
    """12–35 m from the goal: the optimizer's swarm, spread over the whole box, returned
    paths of 300–500 m; the straight line is now a candidate."""
    scenario, env = build(open_water(auv("a", (10.0, 32.0, 25.0), (110.0, 48.0, 25.0))))
    here = np.array([92.0, 31.0, 25.0])
    replan = replan_remaining(scenario, env, 0, here, seed=seed, **BUDGET)
    straight = float(np.linalg.norm(np.array(scenario.auvs[0].goal) - here))
    assert replan.feasible
    assert _length(replan.points) <= 1.02 * straight
    np.testing.assert_allclose(replan.points[0], here, atol=1e-6)
    np.testing.assert_allclose(replan.points[-1], scenario.auvs[0].goal, atol=1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_replan_can_follow_the_rest_of_the_route(seed):
    """Round a solid the straight line crosses, the rest of the route (given) wins: the
    optimizer alone found 58.8–60.6 m here, the route's shape through the knots 58.0 m."""
    solid = """
[[cylinders]]
name = "post"
center = [80.0, 40.0]
radius = 6.0
height = 60.0
"""
    scenario, env = build(
        open_water(auv("a", (10.0, 40.0, 25.0), (110.0, 40.0, 25.0)), extra=solid)
    )
    here = np.array([60.0, 40.0, 25.0])
    route = np.array([[60.0, 40.0, 25.0], [80.0, 55.0, 25.0], [110.0, 40.0, 25.0]])
    replan = replan_remaining(scenario, env, 0, here, seed=seed, route=route, **BUDGET)
    assert replan.feasible
    assert _length(replan.points) <= _length(route)


def test_priority_swaps_only_past_the_hysteresis():
    text = open_water(
        auv("a", (10.0, 30.0, 25.0), (110.0, 30.0, 25.0))
        + auv("b", (10.0, 50.0, 25.0), (110.0, 50.0, 25.0))
        + auv("c", (10.0, 70.0, 25.0), (60.0, 70.0, 25.0))
    )
    scenario, env = build(text)
    sim = FleetSimulation(scenario, env, straight_plan(scenario), seed=0)
    active = np.ones(3, dtype=bool)
    a, b, c = sim.auvs
    assert sim._priority_order(active) == [0, 1, 2]  # equal routes: fleet order; c last
    h = fleet.PRIORITY_HYSTERESIS
    a.progress_arc = b.progress_arc + 0.9 * h  # b has a little more route left
    assert sim._priority_order(active) == [0, 1, 2]
    a.progress_arc = b.progress_arc + 1.1 * h
    assert sim._priority_order(active) == [1, 0, 2]
    b.progress_arc = a.progress_arc + 0.5 * h  # now a has more, but not by enough
    assert sim._priority_order(active) == [1, 0, 2]
    active[1] = False  # b arrived: the others keep their order
    assert sim._priority_order(active) == [0, 2]
    c.progress_arc = -60.0  # c has far more left than a: it goes first
    assert sim._priority_order(active) == [2, 0]


def test_auvs_crossing_at_a_shallow_angle_keep_their_priority_and_reach():
    """Two AUVs crossing at 18°, with equal routes: each slowed while it yielded, which
    gave it more route left and priority, and they swapped every step (12 cooperation
    episodes, 11 speed changes undone within a second)."""
    text = open_water(
        auv("a", (10.0, 32.0, 25.0), (110.0, 48.0, 25.0))
        + auv("b", (10.0, 48.0, 25.0), (110.0, 32.0, 25.0)),
        mission="max_departure_delay = 0.0",
    )
    scenario, env = build(text)
    result = run_mission(scenario, env, straight_plan(scenario), seed=0)
    assert result.reached == {"a": True, "b": True}
    assert result.collisions == []
    assert result.metrics["min_separation"] >= scenario.safety.d_safe
    episodes = sum(1 for e in result.events if e["event"] == "cooperation")
    assert episodes <= 6
