"""Stepping a mission from user code: FleetSimulation.reset()/step() is run_mission."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from auvfleet.mission.fleet import FleetSimulation
from auvfleet.mission.simulate import run_mission
from auvfleet.scenario.load import parse_scenario
from test_mission import auv, build, open_water, straight_plan

CROSSER = """
[dynamic]
radius = 3.0
accel_noise_var = [0.01, 0.01, 0.0]

[[dynamic.obstacles]]
name = "crosser"
start = [60.0, 75.0, 25.0]
velocity = [0.0, -1.0, 0.0]
waypoints = [[60.0, 2.0, 25.0]]
"""


@pytest.fixture(scope="module")
def mission():
    scenario, env = build(
        open_water(
            auv("a", (10.0, 30.0, 25.0), (110.0, 30.0, 25.0))
            + auv("b", (10.0, 50.0, 25.0), (110.0, 50.0, 25.0)),
            extra=CROSSER,
        )
    )
    plan = straight_plan(scenario)
    return scenario, env, plan, run_mission(scenario, env, plan, seed=2)


def assert_same_mission(a, b):
    for f in dataclasses.fields(a.trace):
        np.testing.assert_array_equal(getattr(a.trace, f.name), getattr(b.trace, f.name))
    for name in ("executed_paths", "executed_times", "segmentation_points", "deviation_markers"):
        for x, y in zip(getattr(a, name), getattr(b, name), strict=True):
            np.testing.assert_array_equal(x, y)
    assert a.reached == b.reached
    assert a.arrival_times == b.arrival_times
    assert a.collisions == b.collisions
    assert a.events == b.events
    timeless = {k: v for k, v in a.metrics.items() if k != "wall_time"}
    assert timeless == {k: v for k, v in b.metrics.items() if k != "wall_time"}


def test_stepping_to_the_end_gives_run_missions_result(mission):
    scenario, env, plan, expected = mission
    sim = FleetSimulation(scenario, env, plan, seed=2)
    sim.reset()
    steps = 0
    while not sim.done:
        sim.step()
        steps += 1
    stepped = sim.result()
    assert stepped.metrics["steps"] == steps == sim.steps
    assert all(stepped.reached.values())
    assert_same_mission(stepped, expected)
    with pytest.raises(RuntimeError, match="mission is over"):
        sim.step()


def test_state_can_be_read_and_the_mission_restarted_between_steps(mission):
    scenario, env, plan, expected = mission
    dt = scenario.mission.dt
    sim = FleetSimulation(scenario, env, plan, seed=2)
    a = sim.auvs[0]
    assert sim.t == 0.0 and a.departed and not a.reached
    np.testing.assert_array_equal(a.position, a.start)
    for k in range(1, 21):
        before = sim.auvs[0].position.copy()
        sim.step()
        a = sim.auvs[0]
        assert sim.t == pytest.approx(k * dt)
        # In still water an AUV moves by its commanded speed for one period.
        moved = np.hypot(*(a.position - before)[:2])
        assert moved == pytest.approx(a.speed * dt, rel=1e-9, abs=1e-12)
    assert a.speed > 0.5 * a.limits.cruise_speed
    assert a.position[0] > a.start[0] + 5.0  # under way towards its goal at x = 110 m
    assert len(sim.recorder) == sim.steps + 1 == 21
    # A reset flies the same mission again from the start.
    sim.reset()
    assert sim.t == 0.0 and sim.steps == 0 and len(sim.recorder) == 1
    np.testing.assert_array_equal(sim.auvs[0].position, sim.auvs[0].start)
    while not sim.done:
        sim.step()
    assert_same_mission(sim.result(), expected)


def test_a_watcher_sees_every_decision_and_changes_nothing(mission):
    """``on_decision`` is called once per AUV under way per step, with the AUV's state
    before the step, the step's hazards and the decision that moved it; the mission is the
    same as without it."""
    scenario, env, plan, expected = mission
    sim = FleetSimulation(scenario, env, plan, seed=2)
    seen = []

    def watch(simulation, m, state, hazards, decision):
        assert simulation is sim
        seen.append((sim.steps, m, state.position.copy(), hazards.seen.copy(),
                     decision.control.copy()))  # fmt: skip

    sim.on_decision = watch
    under_way = []
    while not sim.done:
        under_way.append([m for m, a in enumerate(sim.auvs) if not a.reached])
        before = [a.position.copy() for a in sim.auvs]
        k = sim.steps
        sim.step()
        now = [x for x in seen if x[0] == k]
        assert [x[1] for x in sorted(now, key=lambda x: x[1])] == under_way[-1]
        for _, m, position, _, control in now:
            np.testing.assert_array_equal(position, before[m])
            # The control applied is the decision's: its speed is the AUV's now (unless it
            # arrived in the step, and stopped).
            if not sim.auvs[m].reached:
                assert sim.auvs[m].speed == pytest.approx(control[0], abs=1e-12)
    assert any(x[3].any() for x in seen)  # the crosser was in sight at some decisions
    assert_same_mission(sim.result(), expected)


def test_energy_after_a_replan_is_counted_on_the_new_routes_segments():
    # The plan starts 15 m to the side of the AUV: it strays from its route at once
    # (replan_deviation 12 m) and re-plans; the new route's local goals get the columns
    # after the first route's in the energy matrix.
    goal = (110.0, 40.0, 25.0)
    budget = "replan_particles = 20\nreplan_iterations = 20"
    scenario, env = build(open_water(auv("a", (10.0, 40.0, 25.0), goal), mission=budget))
    aside = parse_scenario(open_water(auv("a", (10.0, 55.0, 25.0), goal))).scenario
    sim = FleetSimulation(scenario, env, straight_plan(aside), seed=0)
    a = sim.auvs[0]
    route, route_start = a.route, 0  # the route flown and its first column
    first_route = len(route.seg_idx)
    spent_after_replan = spent_total = 0.0
    while not sim.done:
        pursued = route_start + a.segment
        before = np.array(sim.metrics.energy[0])
        sim.step()
        row = np.array(sim.metrics.energy[0])
        spent = row[: before.size] - before
        # The step's energy is counted against the local goal pursued while it flew.
        assert set(np.flatnonzero(spent)) <= {pursued}
        spent_total += spent.sum()
        spent_after_replan += spent.sum() if route_start else 0.0
        if a.route is not route:  # a re-plan was adopted: its goals follow the old ones
            route_start += len(route.seg_idx)
            route = a.route
            assert row.size == route_start + len(route.seg_idx)
            assert not row[route_start:].any()
    result = sim.result()
    assert result.reached == {"a": True} and result.metrics["replans"] >= 1
    matrix = result.metrics["energy_matrix"][0]
    assert len(matrix) == route_start + len(route.seg_idx)
    # What it flew after the re-plan sits past the first route's columns, along its goals.
    assert sum(matrix[first_route:]) == pytest.approx(spent_after_replan) and spent_after_replan > 0
    assert np.count_nonzero(matrix[route_start:]) > 1
    # Every step's energy is in the matrix, and the matrix is the mission's energy.
    assert sum(matrix) == pytest.approx(spent_total)
    assert result.metrics["energy"] == pytest.approx(spent_total)
