"""The DWA's last metres: a vehicle near its last goal moves on to it (found while
smoothing the speed, issue 14: at rest 2.7 m from its goal, it stayed at rest for good)."""

from __future__ import annotations

import numpy as np

from auvfleet.mission import dwa
from auvfleet.mission.fleet import dwa_config
from auvfleet.mission.vehicle import VehicleLimits, VehicleState
from test_mission import auv, build, open_water


def test_a_vehicle_at_rest_near_its_last_goal_heads_on_to_it():
    goal = np.array([110.0, 40.0, 12.0])
    scenario, env = build(open_water(auv("a", (10.0, 40.0, 36.0), tuple(goal))))
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    s = scenario.safety
    # 2.1 m short of the goal, 1.7 m above it, at rest: every rollout that moves passes
    # the goal within the horizon, and read at its end it sees the goal behind it.
    state = VehicleState(np.array([107.97, 39.65, 13.69]), -0.2, speed=0.0)
    decision = dwa.dwa_step(
        env, 100.0, state, limits, goal, dwa.Hazards.none(dwa_config(scenario).horizon), [],
        dwa_config(scenario), dwa.Safety(s.d_safe, s.delta_min, s.t_resp),
        dt=scenario.mission.dt, progress=0.99,
    )  # fmt: skip
    assert decision.control[0] > 0.0  # it moves
    now = np.linalg.norm(state.position - goal)
    closest = np.linalg.norm(decision.rollout - goal, axis=1).min()
    assert closest < now - 0.1  # towards the goal
