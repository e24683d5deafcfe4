"""§4.3's speed correction acts: a vehicle slows for an obstacle predicted to cross its
course, on the same margin as admissibility (issue 13, point 2)."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.mission import dwa
from auvfleet.mission.vehicle import VehicleLimits, VehicleState
from test_mission import auv, build, open_water

GOAL = np.array([110.0, 40.0, 25.0])
SAFETY = dwa.Safety(5.0, 3.0, 0.5)


@pytest.fixture(scope="module")
def scene():
    scenario, env = build(open_water(auv("a", (10.0, 40.0, 25.0), tuple(GOAL))))
    return env, VehicleLimits.from_auv(scenario.auvs[0])


def crossing(cfg, x0=50.0, y0=30.0, vy=1.0, radius=2.0, sigma=0.3) -> dwa.Hazards:
    """An obstacle predicted to cross the vehicle's course (y = 40) northwards at x0."""
    t = 0.5 * np.arange(1, cfg.horizon + 1)
    pos = np.stack([np.full_like(t, x0), y0 + vy * t, np.full_like(t, 25.0)], -1)[:, None]
    return dwa.Hazards(
        pos, np.full((cfg.horizon, 1), sigma), np.array([radius]), np.array([[x0, y0, 25.0]])
    )


def step(env, limits, hazards, cfg=None):
    cfg = cfg or dwa.DWAConfig()
    state = VehicleState(np.array([40.0, 40.0, 25.0]), 0.0, speed=1.5)
    decision = dwa.dwa_step(
        env, 0.0, state, limits, GOAL, hazards, [], cfg, SAFETY, dt=0.5, progress=0.3
    )
    return state, decision


def test_vehicle_slows_for_an_obstacle_predicted_to_cross_its_course(scene):
    env, limits = scene
    cfg = dwa.DWAConfig()
    hazards = crossing(cfg)
    state, decision = step(env, limits, hazards)
    assert decision.speed_corrected
    assert decision.collision_probability > cfg.collision_threshold
    # It slows (at the deceleration limit) and keeps its heading: no swerve.
    assert decision.control[0] == pytest.approx(state.speed - limits.max_accel * 0.5)
    assert decision.control[1] == pytest.approx(0.0, abs=1e-9)
    # The corrected course keeps the admissibility margin to the predicted obstacle:
    # radius + σ + v·t_resp + δ_min at every step of the horizon.
    gap = np.linalg.norm(decision.rollout - hazards.positions[:, 0], axis=1) - 2.0 - 0.3
    assert decision.d_safe_dynamic == pytest.approx(1.25 * 0.5 + 3.0)
    assert gap.min() >= decision.d_safe_dynamic


def test_no_correction_without_a_conflict(scene):
    env, limits = scene
    cfg = dwa.DWAConfig()
    # The same obstacle, already past the course when the vehicle gets there.
    _, decision = step(env, limits, crossing(cfg, y0=46.0))
    assert not decision.speed_corrected
    assert decision.collision_probability <= cfg.collision_threshold
    assert decision.control[0] >= 1.5


def test_the_collision_threshold_gates_the_correction(scene):
    env, limits = scene
    _, decision = step(
        env, limits, crossing(dwa.DWAConfig()), dwa.DWAConfig(collision_threshold=1.0)
    )
    assert not decision.speed_corrected
    assert decision.collision_probability > 0.5
