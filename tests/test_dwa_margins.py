"""Every safety margin of the local planner, tested on ``dwa_step``'s own candidates (issue
15 point 5).

For each margin the scene puts some candidates inside it and some outside; an independent
numpy oracle measures each candidate's rollout (the positions the rollout kernel returns,
not the kernel's own minima) and the test asserts that a candidate is admissible exactly
when it keeps the margin — so dropping the margin, or any part of it, admits candidates the
oracle rejects — and that the control ``dwa_step`` chooses keeps it. The candidates are the
ones ``dwa_step`` samples (same window, same sampler), rolled out and judged by the same
helpers it calls.
"""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.environment.build import build_environment
from auvfleet.mission import dwa
from auvfleet.mission.dwa_candidates import dynamic_window, sample_controls
from auvfleet.mission.vehicle import VehicleLimits, VehicleState
from auvfleet.scenario.load import parse_scenario

DT = 0.5
SAFETY = dwa.Safety(d_safe=5.0, delta_min=3.0, t_resp=0.5)
START = np.array([40.0, 40.0, 25.0])
GOAL = np.array([110.0, 40.0, 25.0])

SCENE = """
name = "margins"
seed = 3
[domain]
x = [0.0, 120.0]
y = [0.0, 80.0]
z = [0.0, 50.0]
[terrain]
resolution = 2.0
[terrain.procedural]
amplitude = 0.0
scale = 10.0
offset = 2.0
noise_std = 0.0
noise_length = 4.0
roughness_std = 0.0
[current]
mode = "frozen"
duration = 100.0
snapshot_dt = 10.0
grid = 32
margin = 10.0
[[current.layers]]
z = 25.0
background = [0.0, 0.0]
[[auvs]]
name = "a"
start = [40.0, 40.0, 25.0]
goal = [110.0, 40.0, 25.0]
"""

# Solids for the static test: a far one listed first, the one in the way last, so that a
# loop that stops one short of the last solid misses the one that matters.
SOLIDS = """
[[cylinders]]
name = "far-cylinder"
center = [10.0, 70.0]
radius = 3.0
height = 40.0
[[cylinders]]
name = "near-cylinder"
center = [49.0, 45.5]
radius = 2.5
height = 40.0
[[cuboids]]
name = "far-cuboid"
corner = [100.0, 5.0]
size = [5.0, 5.0]
height = 40.0
[[cuboids]]
name = "near-cuboid"
corner = [46.0, 31.0]
size = [6.0, 4.5]
height = 40.0
"""


def _env(text: str):
    loaded = parse_scenario(text)
    return loaded.scenario, build_environment(loaded.scenario)


@pytest.fixture(scope="module")
def open_scene():
    return _env(SCENE)


@pytest.fixture(scope="module")
def solid_scene():
    return _env(SCENE + SOLIDS)


def _state(speed=1.5):
    return VehicleState(START.copy(), 0.0, speed=speed)


def _candidates(env, state, limits, hazards, neighbours, cfg):
    """The candidates ``dwa_step`` samples, their rollouts and their admissibility."""
    lo, hi = dynamic_window(state, limits, DT, cfg.horizon)
    targets = sample_controls(
        lo, hi, cfg.samples, cfg.vertical_levels, cfg.yaw_resolution, (limits.cruise_speed,), (0.0,)
    )
    r = dwa._roll(env, 0.0, state, limits, targets, DT, cfg.horizon, cfg, hazards)
    slack = dwa._slack(env, state, r, hazards, neighbours, cfg, SAFETY, limits)
    return r, slack.total >= 0.0


def _step(env, state, limits, hazards, neighbours, cfg):
    return dwa.dwa_step(
        env, 0.0, state, limits, GOAL, hazards, neighbours, cfg, SAFETY, dt=DT, progress=0.2
    )


def _reaction(r) -> np.ndarray:
    """v·t_resp of each candidate at its fastest step [m]."""
    return r.controls[..., 0].max(axis=1) * SAFETY.t_resp


def _hazards(centres, radius, std, now):
    """One moving obstacle with the predicted centres ``centres`` (T, 3)."""
    centres = np.asarray(centres, dtype=np.float64)
    t = centres.shape[0]
    return dwa.Hazards(
        positions=centres[:, None, :].copy(),
        std=np.full((t, 1), std),
        radii=np.array([radius]),
        now=np.asarray(now, dtype=np.float64)[None, :],
    )


def _obstacle_gap(rollouts: np.ndarray, centres: np.ndarray, radius: float, std: float):
    """Least distance from each rollout (C, T, 3) to the obstacle's predicted surface less
    one σ, step by step [m]."""
    d = np.linalg.norm(rollouts - centres[None], axis=-1)
    return (d - radius - std).min(axis=1)


# --- moving obstacles: radius, σ, δ_min, the candidate's reaction distance ----------------


@pytest.mark.parametrize("std", [0.0, 0.4])
def test_moving_obstacle_margin_is_radius_sigma_and_dynamic_safety_distance(open_scene, std):
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    radius = 3.0
    centre = START + np.array([11.0, 0.0, 0.0])  # in the way, held over the horizon
    centres = np.broadcast_to(centre, (cfg.horizon, 3))
    hazards = _hazards(centres, radius, std, now=centre)
    r, admissible = _candidates(env, _state(), limits, hazards, [], cfg)

    gap = _obstacle_gap(r.positions, centres, radius, std)
    need = _reaction(r) + SAFETY.delta_min  # d = v·t_resp + δ_min, per candidate
    keeps = gap >= need
    np.testing.assert_array_equal(admissible, keeps)
    # The scene tests every part of the margin: some candidates break it only by the
    # radius, only by δ_min, only by the reaction distance, (with σ) only by σ.
    assert np.any(~keeps & (gap + radius >= need))
    assert np.any(~keeps & (gap >= need - SAFETY.delta_min))
    assert np.any(~keeps & (gap >= SAFETY.delta_min))
    if std:
        assert np.any(~keeps & (gap + std >= need))
    assert keeps.any()

    decision = _step(env, _state(), limits, hazards, [], cfg)
    assert not decision.recovery
    kept = _obstacle_gap(decision.rollout[None], centres, radius, std)[0]
    assert kept >= decision.d_safe_dynamic
    assert decision.d_safe_dynamic >= SAFETY.delta_min + decision.control[0] * SAFETY.t_resp


def test_moving_obstacles_bind_admissibility_not_only_the_cost(open_scene):
    # Head-on and the goal right behind: the cost alone would happily pass close by
    # (the goal term pulls straight on); admissibility must still hold the margin.
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig(influence_distance=0.5)  # the obstacle cost almost switched off
    radius = 3.0
    centres = START + np.array([[16.0 - 0.8 * DT * (k + 1), 0.0, 0.0] for k in range(cfg.horizon)])
    hazards = _hazards(centres, radius, 0.0, now=START + np.array([16.0, 0.0, 0.0]))
    r, admissible = _candidates(env, _state(), limits, hazards, [], cfg)
    gap = _obstacle_gap(r.positions, centres, radius, 0.0)
    keeps = gap >= _reaction(r) + SAFETY.delta_min
    assert np.any(~keeps) and keeps.any()
    np.testing.assert_array_equal(admissible, keeps)
    decision = _step(env, _state(), limits, hazards, [], cfg)
    assert not decision.recovery
    kept = _obstacle_gap(decision.rollout[None], centres, radius, 0.0)[0]
    assert kept >= SAFETY.delta_min + decision.control[0] * SAFETY.t_resp


def test_an_obstacle_met_only_at_the_last_rollout_step_is_seen(open_scene):
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    radius = 2.0
    # Far above the route at every step but the last, where it sits on the end points
    # of the straight-ahead candidates.
    centres = np.tile(START + np.array([0.0, 0.0, 200.0]), (cfg.horizon, 1))
    centres[-1] = START + np.array([1.5 * DT * cfg.horizon, 0.0, 0.0])
    hazards = _hazards(centres, radius, 0.0, now=centres[0])
    r, admissible = _candidates(env, _state(), limits, hazards, [], cfg)
    gap = _obstacle_gap(r.positions, centres, radius, 0.0)
    keeps = gap >= _reaction(r) + SAFETY.delta_min
    np.testing.assert_array_equal(admissible, keeps)
    # Only the last step breaks the margin for the rejected ones.
    at_last = np.linalg.norm(r.positions[:, -1] - centres[-1], axis=-1) - radius
    assert np.any(~keeps) and np.all(at_last[~keeps] < _reaction(r)[~keeps] + SAFETY.delta_min)
    decision = _step(env, _state(), limits, hazards, [], cfg)
    assert not decision.recovery
    assert _obstacle_gap(decision.rollout[None], centres, radius, 0.0)[0] >= SAFETY.delta_min


def test_zero_radius_obstacle_is_a_point_kept_at_the_dynamic_distance(open_scene):
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    centre = START + np.array([8.0, 0.0, 0.0])
    centres = np.broadcast_to(centre, (cfg.horizon, 3))
    hazards = _hazards(centres, 0.0, 0.0, now=centre)
    r, admissible = _candidates(env, _state(), limits, hazards, [], cfg)
    gap = _obstacle_gap(r.positions, centres, 0.0, 0.0)
    keeps = gap >= _reaction(r) + SAFETY.delta_min
    assert np.any(~keeps)
    np.testing.assert_array_equal(admissible, keeps)


def test_scenario_obstacle_radius_zero_is_rejected(cli, write_scenario, small_text):
    text = small_text.replace('name = "fish-1"', 'name = "fish-1"\nradius = 0.0')
    result = cli("scenario", "validate", write_scenario(text))
    assert result.returncode == 2
    assert result.stderr.startswith("dynamic.obstacles[0].radius: must be > 0 (got 0.0)")


# --- neighbours: d_safe + reaction, and the yielding vehicle's extra margin -----------------


@pytest.mark.parametrize("holds", [True, False])
def test_neighbour_margin_includes_reaction_and_the_yielding_margin(open_scene, holds):
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig(auv_margin=1.5)
    other = START + np.array([12.0, 0.0, 0.0])  # beyond 2·d_safe: no cooperative window
    intent = np.broadcast_to(other, (cfg.horizon, 3)).copy()
    nb = dwa.Neighbour("b", other, np.zeros(3), intent, holds=holds)
    r, admissible = _candidates(env, _state(), limits, dwa.Hazards.none(cfg.horizon), [nb], cfg)
    d = np.linalg.norm(r.positions - intent[None], axis=-1).min(axis=1)
    want = SAFETY.d_safe + (cfg.auv_margin if holds else 0.0) + _reaction(r)
    keeps = d >= want
    np.testing.assert_array_equal(admissible, keeps)
    assert keeps.any()
    assert np.any(~keeps & (d >= want - _reaction(r)))  # the reaction distance matters
    if holds:  # and so does the yielding margin
        assert np.any(~keeps & (d >= want - cfg.auv_margin))
    decision = _step(env, _state(), limits, dwa.Hazards.none(cfg.horizon), [nb], cfg)
    assert not decision.recovery
    kept = np.linalg.norm(decision.rollout - intent, axis=-1).min()
    assert kept >= SAFETY.d_safe + (cfg.auv_margin if holds else 0.0)


def test_a_neighbour_met_only_at_the_last_step_is_kept_clear_of(open_scene):
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    intent = np.tile(START + np.array([0.0, 30.0, 0.0]), (cfg.horizon, 1))
    intent[-1] = START + np.array([1.5 * DT * cfg.horizon, 0.0, 0.0])
    nb = dwa.Neighbour("b", intent[0], np.zeros(3), intent, holds=True)
    r, admissible = _candidates(env, _state(), limits, dwa.Hazards.none(cfg.horizon), [nb], cfg)
    d = np.linalg.norm(r.positions - intent[None], axis=-1).min(axis=1)
    keeps = d >= SAFETY.d_safe + cfg.auv_margin + _reaction(r)
    assert np.any(~keeps)
    np.testing.assert_array_equal(admissible, keeps)


# --- static solids and the seabed: the hard clearance, every solid, every step ------------


def _cylinder_sdf(p, cx, cy, r, h):
    dr = np.hypot(p[..., 0] - cx, p[..., 1] - cy) - r
    dz = p[..., 2] - h
    return np.hypot(np.maximum(dr, 0), np.maximum(dz, 0)) + np.minimum(np.maximum(dr, dz), 0)


def _cuboid_sdf(p, x0, y0, x1, y1, h):
    q = np.stack(
        [np.maximum(x0 - p[..., 0], p[..., 0] - x1), np.maximum(y0 - p[..., 1], p[..., 1] - y1),
         p[..., 2] - h], axis=-1,
    )  # fmt: skip
    return np.linalg.norm(np.maximum(q, 0), axis=-1) + np.minimum(q.max(axis=-1), 0)


def _solid_clearance(scenario, points):
    """Least signed distance [m] from points (..., 3) to the scenario's solids."""
    d = [_cylinder_sdf(points, *c.center, c.radius, c.height) for c in scenario.cylinders]
    d += [
        _cuboid_sdf(points, *c.corner, c.corner[0] + c.size[0], c.corner[1] + c.size[1], c.height)
        for c in scenario.cuboids
    ]
    return np.min(d, axis=0)


@pytest.mark.parametrize("hard_clearance", [1.0, 2.0])
def test_static_solids_keep_the_hard_clearance(solid_scene, hard_clearance):
    scenario, env = solid_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig(hard_clearance=hard_clearance)
    state = _state()
    r, admissible = _candidates(env, state, limits, dwa.Hazards.none(cfg.horizon), [], cfg)
    clearance = _solid_clearance(scenario, r.positions).min(axis=1)
    # Flat seabed 2 m below z = 0... far below: only the solids bind.
    assert r.positions[..., 2].min() > 2.0 + hard_clearance + limits.altitude_floor + 1.0
    keeps = clearance >= hard_clearance
    np.testing.assert_array_equal(admissible, keeps)
    assert np.any(~keeps & (clearance >= 0.0))  # clear of the solid, inside the margin
    # Both solids in the way (the last cylinder and the last cuboid) reject candidates.
    near_cyl = _cylinder_sdf(r.positions, 49.0, 45.5, 2.5, 40.0).min(axis=1)
    near_cub = _cuboid_sdf(r.positions, 46.0, 31.0, 52.0, 35.5, 40.0).min(axis=1)
    assert np.any(~keeps & (near_cyl < hard_clearance) & (near_cub >= hard_clearance))
    assert np.any(~keeps & (near_cub < hard_clearance) & (near_cyl >= hard_clearance))
    assert keeps.any()
    decision = _step(env, state, limits, dwa.Hazards.none(cfg.horizon), [], cfg)
    assert not decision.recovery
    assert _solid_clearance(scenario, decision.rollout).min() >= hard_clearance


def test_seabed_keeps_the_altitude_floor_and_margin(open_scene):
    scenario, env = open_scene
    # The mission's limits: the altitude band's floor (3 m less 0.5 m tolerance).
    limits = VehicleLimits.from_auv(scenario.auvs[0], altitude_tolerance=0.5)
    assert limits.altitude_floor == pytest.approx(2.5)
    cfg = dwa.DWAConfig(vertical_levels=9)
    # Low over the flat seabed (z = 2 m), diving candidates among the samples.
    floor = max(cfg.hard_clearance, limits.altitude_floor + cfg.floor_margin)
    state = VehicleState(np.array([40.0, 40.0, 2.0 + floor + 1.0]), 0.0, speed=1.5)
    r, admissible = _candidates(env, state, limits, dwa.Hazards.none(cfg.horizon), [], cfg)
    altitude = (r.positions[..., 2] - 2.0).min(axis=1)
    keeps = altitude >= floor - 1e-9
    assert np.any(~keeps) and keeps.any()
    # Some candidates are above the floor itself but inside the margin.
    assert np.any(~keeps & (altitude >= limits.altitude_floor))
    np.testing.assert_array_equal(admissible, keeps)
    decision = _step(env, state, limits, dwa.Hazards.none(cfg.horizon), [], cfg)
    assert (decision.rollout[:, 2] - 2.0).min() >= floor - 1e-9


def test_the_domain_box_binds_admissibility(open_scene):
    """Heading at the east wall (x = 120 m) from 6.5 m away: a candidate is admissible
    exactly when its rollout stays inside the domain."""
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    state = VehicleState(np.array([113.5, 40.0, 25.0]), 0.0, speed=1.5)
    r, admissible = _candidates(env, state, limits, dwa.Hazards.none(cfg.horizon), [], cfg)
    keeps = r.positions[..., 0].max(axis=1) <= 120.0 + 1e-9
    assert np.any(~keeps) and keeps.any()
    np.testing.assert_array_equal(admissible, keeps)
    decision = _step(env, state, limits, dwa.Hazards.none(cfg.horizon), [], cfg)
    assert decision.rollout[:, 0].max() <= 120.0 + 1e-9
