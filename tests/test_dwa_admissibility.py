"""The local planner's admissibility where test_dwa_margins.py does not reach (issue 15
point 5): the cooperative window of §5.4 for a vehicle yielding to a neighbour in the
trigger band, an obstacle that is already too near, a seen obstacle whose prediction has
no σ, and the domain box's walls (a domain not starting at 0, a vehicle already outside).

As in test_dwa_margins.py, an independent numpy oracle judges ``dwa_step``'s own
candidates; each test asserts that a candidate breaking the margin is inadmissible (the
admissible count ``dwa_step`` reports is the oracle's) and that the rollout it chooses
keeps the margin.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auvfleet.mission import dwa
from auvfleet.mission.dwa_candidates import dynamic_window, sample_controls
from auvfleet.mission.vehicle import VehicleLimits, VehicleState
from test_dwa_margins import (
    DT,
    GOAL,
    SAFETY,
    SCENE,
    SOLIDS,
    START,
    _candidates,
    _env,
    _hazards,
    _obstacle_gap,
    _reaction,
    _solid_clearance,
    _state,
)


@pytest.fixture(scope="module")
def open_scene():
    return _env(SCENE)


@pytest.fixture(scope="module")
def solid_scene():
    return _env(SCENE + SOLIDS)


def _decide(env, state, limits, hazards, neighbours, cfg, goal=GOAL):
    return dwa.dwa_step(
        env, 0.0, state, limits, goal, hazards, neighbours, cfg, SAFETY, dt=DT, progress=0.2
    )


# --- the cooperative window (§5.4) ----------------------------------------------------------


def _window_oracle(state, first, neighbour, limits, theta_safe):
    """Per candidate, whether its first control keeps §5.4's window against a neighbour
    with priority: not converging on it, or converging no faster than a_max·t_resp/Δt at
    an angle of at least θ_safe to its velocity (a right angle when either has none). The
    velocity is the control's, at the heading half-way through the step."""
    heading = state.heading + 0.5 * first[:, 1] * DT
    v = np.stack(
        [first[:, 0] * np.cos(heading), first[:, 0] * np.sin(heading), first[:, 2]], axis=1
    )
    line_of_sight = neighbour.position - state.position
    line_of_sight = line_of_sight / np.linalg.norm(line_of_sight)
    closing = (v - neighbour.velocity) @ line_of_sight
    speeds = np.linalg.norm(v, axis=1) * np.linalg.norm(neighbour.velocity)
    cos = np.divide(v @ neighbour.velocity, speeds, out=np.zeros_like(speeds), where=speeds > 0)
    angle = np.arccos(np.clip(cos, -1.0, 1.0))
    max_closing = limits.max_accel * SAFETY.t_resp / DT
    ok = (closing <= 0.0) | ((closing <= max_closing) & (angle >= theta_safe))
    return ok, closing, angle, max_closing


def _held_oracle(r, neighbour, limits, theta_safe):
    """Per candidate, whether the window holds at the end of its rollout, where its target
    is held: the velocity of its last control at its last heading, against the
    neighbour's announced position and velocity (its intent's last step) there."""
    u, heading = r.controls[:, -1], r.headings[:, -1]
    v = np.stack([u[:, 0] * np.cos(heading), u[:, 0] * np.sin(heading), u[:, 2]], axis=1)
    steps = r.positions.shape[1]
    there = neighbour.intent[steps - 1]
    velocity = (there - neighbour.intent[steps - 2]) / DT
    line_of_sight = there - r.positions[:, -1]
    line_of_sight /= np.linalg.norm(line_of_sight, axis=1, keepdims=True)
    closing = np.sum((v - velocity) * line_of_sight, axis=1)
    speeds = np.linalg.norm(v, axis=1) * np.linalg.norm(velocity)
    cos = np.divide(v @ velocity, speeds, out=np.zeros_like(speeds), where=speeds > 0)
    angle = np.arccos(np.clip(cos, -1.0, 1.0))
    max_closing = limits.max_accel * SAFETY.t_resp / DT
    return (closing <= 0.0) | ((closing <= max_closing) & (angle >= theta_safe))


def _yielding_choices(admissible, keeps, held):
    """What the DWA chooses among: the window now and at the target held; failing that,
    now only."""
    both = admissible & keeps & held
    return both if both.any() else admissible & keeps


def _polar(distance, bearing_deg):
    b = math.radians(bearing_deg)
    return np.array([distance * math.cos(b), distance * math.sin(b), 0.0])


# Neighbours with priority in the band (closer than 2·d_safe), each with the θ_safe
# [deg] it is judged with:
# - alongside: abreast to the north on a parallel course, slower; a candidate straight on
#   neither closes in nor diverges (closing speed exactly 0) at an angle of 0°;
# - crossing: ahead to the north-east, on a course 17° off this one; an agile vehicle
#   (±2 rad/s) has candidates converging slowly at a wide angle, slowly at a narrow one,
#   and fast at a narrow one;
# - closing in: almost abeam, coming straight at this vehicle: every angle is wide, and the
#   candidates converge slower and faster than a_max·t_resp/Δt; judged with θ_safe = 94°
#   too (past a right angle, as at high density), where some obtuse angles are too narrow;
# - at θ_safe: ahead to the north-east, heading north, θ_safe = 90°: every candidate without
#   a turn is at exactly 90° to it, which the window admits (the bound is inclusive);
# - very close: 0.8 m to the north, coming south: the line of sight is a unit vector
#   however close it is;
# - holding still, ahead to the north-north-east: no velocity to be at an angle to, so
#   converging slowly enough is allowed;
# - ahead, turning: dead ahead and slower; an agile vehicle's hard turns (half a radian
#   of heading in the step) converge slowly enough, and at enough of an angle (20°);
# - at the closing limit: dead ahead at 1 m/s; straight on at 1.5 m/s closes at exactly
#   a_max·t_resp/Δt = 0.5 m/s, which the window admits (the bound is inclusive), at the
#   angle of a climb or dive (θ_safe = 3°).
AGILE = {"max_yaw_rate": 2.0, "max_yaw_accel": 4.0}
WINDOW_SCENES = {
    "alongside": (_polar(8.0, 90.0), _polar(0.45, 0.0), {}, 30.0),
    "crossing": (_polar(8.0, 60.0), _polar(0.41, 17.2), AGILE, 30.0),
    "closing in": (_polar(8.0, 80.0), _polar(0.3, -100.0), AGILE, 30.0),
    "closing in, wide window": (_polar(8.0, 80.0), _polar(0.3, -100.0), AGILE, 94.0),
    "at theta_safe": (_polar(8.0, 60.0), _polar(0.45, 90.0), {}, 90.0),
    "very close": (_polar(0.8, 90.0), _polar(0.6, -90.0), {}, 30.0),
    "holding still": (_polar(8.0, 70.0), np.zeros(3), {}, 30.0),
    "ahead, turning": (_polar(9.5, 0.0), _polar(0.8, 0.0), AGILE, 20.0),
    "at the closing limit": (_polar(9.5, 0.0), _polar(1.0, 0.0), {}, 3.0),
}


@pytest.mark.parametrize("scene", WINDOW_SCENES)
def test_the_cooperative_window_binds_a_vehicle_yielding_in_the_band(open_scene, scene):
    scenario, env = open_scene
    offset, velocity, agility, theta_deg = WINDOW_SCENES[scene]
    limits = dataclasses.replace(VehicleLimits.from_auv(scenario.auvs[0]), **agility)
    cfg = dwa.DWAConfig(theta_safe=math.radians(theta_deg))
    state = _state()
    intent = START + offset + velocity * DT * np.arange(1, cfg.horizon + 1)[:, None]
    nb = dwa.Neighbour("b", START + offset, velocity, intent, holds=True)
    hazards = dwa.Hazards.none(cfg.horizon)
    r, admissible = _candidates(env, state, limits, hazards, [nb], cfg)
    keeps, closing, angle, max_closing = _window_oracle(state, r.first, nb, limits, cfg.theta_safe)
    window, band = dwa._cooperative_ok(state, r, [nb], limits, cfg, SAFETY, DT, cfg.theta_safe)
    assert band == [nb]
    np.testing.assert_array_equal(window, keeps)
    # The scene tests each part of the window, among candidates the distances admit.
    slow, wide = closing <= max_closing, angle >= cfg.theta_safe
    if scene == "alongside":
        assert np.any(admissible & (closing == 0.0) & ~wide)  # not converging: allowed
        assert np.any(admissible & (closing > 0.0) & slow & ~wide)  # rejected: the angle
    if scene == "crossing":
        assert np.any(admissible & (closing > 0.0) & slow & wide)  # allowed
        assert np.any(admissible & (closing > 0.0) & slow & ~wide)  # rejected: the angle
        assert np.any(admissible & ~slow & ~wide)
        assert np.any(admissible & (closing < 0.0) & wide)
    if scene == "closing in":
        assert np.all(wide)
        assert np.any(admissible & (closing > 0.0) & slow)  # allowed
        assert np.any(admissible & ~slow)  # rejected: converging too fast
    if scene == "closing in, wide window":
        assert np.any(admissible & (closing > 0.0) & slow & wide & (angle > np.pi / 2))
        assert np.any(admissible & (closing > 0.0) & slow & ~wide & (angle > np.pi / 2))
    if scene == "at theta_safe":
        assert np.any(admissible & keeps & (closing > 0.0) & (angle == cfg.theta_safe))
    if scene == "holding still":
        assert np.any(admissible & keeps & (closing > 0.0))
        assert np.any(admissible & ~slow)
    if scene == "ahead, turning":
        assert np.any(admissible & keeps & (closing > 0.0) & (np.abs(r.first[:, 1]) >= 1.5))
    if scene == "at the closing limit":
        assert np.any(admissible & keeps & (closing == max_closing))
    if scene == "very close":
        assert np.any(admissible & (closing > 0.5 * max_closing) & slow)  # allowed
        assert np.any(admissible & ~slow & (closing < 1.25 * max_closing))  # rejected
    assert np.any(admissible & keeps) and np.any(admissible & ~keeps)

    held = _held_oracle(r, nb, limits, cfg.theta_safe)
    decision = _decide(env, state, limits, hazards, [nb], cfg)
    assert decision.cooperative and not decision.cooperation_relaxed and not decision.recovery
    assert decision.admissible == int(np.sum(_yielding_choices(admissible, keeps, held)))
    chosen, *_ = _window_oracle(state, decision.control[None], nb, limits, cfg.theta_safe)
    assert chosen[0]
    kept = np.linalg.norm(decision.rollout - intent, axis=-1).min()
    assert kept >= min(SAFETY.d_safe + cfg.auv_margin, np.linalg.norm(offset))


def test_a_vehicle_ahead_of_a_faster_neighbour_keeps_the_window_where_its_target_is_held(
    open_scene,
):
    """At 2.0 m/s, 8 m ahead of a neighbour with priority coming up at 1.7 m/s: slowing
    towards cruise (1.5) keeps the window for its first step (1.75 m/s) but not once at
    cruise. The DWA took such candidates and sped up again at the next step (the default
    mission's auv-1, 1.75 / 2.0 m/s every step); they are out while a candidate keeps the
    window at its target too."""
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    state = _state(speed=2.0)
    behind, velocity = _polar(8.0, 180.0), _polar(1.7, 0.0)
    intent = START + behind + velocity * DT * np.arange(1, cfg.horizon + 1)[:, None]
    nb = dwa.Neighbour("b", START + behind, velocity, intent, holds=True)
    hazards = dwa.Hazards.none(cfg.horizon)
    r, admissible = _candidates(env, state, limits, hazards, [nb], cfg)
    keeps = _window_oracle(state, r.first, nb, limits, cfg.theta_safe)[0]
    held = _held_oracle(r, nb, limits, cfg.theta_safe)
    slowing = r.targets[:, 0] < 1.7
    assert np.any(admissible & keeps & ~held & slowing)  # now yes, at the target no
    assert not np.any(admissible & keeps & held & slowing & (np.abs(r.targets[:, 1]) < 1e-9))
    decision = _decide(env, state, limits, hazards, [nb], cfg)
    assert decision.cooperative and not decision.cooperation_relaxed
    assert decision.admissible == int(np.sum(admissible & keeps & held))
    chosen = int(np.argmin(np.abs(r.positions - decision.rollout).max(axis=(1, 2))))
    np.testing.assert_allclose(r.positions[chosen], decision.rollout)
    assert admissible[chosen] and keeps[chosen] and held[chosen]


def test_the_window_where_the_target_is_held_is_judged_at_the_horizons_end(open_scene):
    """A sluggish vehicle (0.1 m/s², 0.3 rad/s²) is still changing speed and yaw rate at the
    horizon's last step: the held window is judged on that step's control and heading,
    which for some candidates gives another verdict than the step before."""
    scenario, env = open_scene
    limits = dataclasses.replace(
        VehicleLimits.from_auv(scenario.auvs[0]), max_accel=0.1, max_yaw_rate=2.0,
        max_yaw_accel=0.3,
    )  # fmt: skip
    cfg = dwa.DWAConfig()
    state = _state()
    offset, velocity = _polar(8.0, 60.0), _polar(0.41, 17.2)
    intent = START + offset + velocity * DT * np.arange(1, cfg.horizon + 1)[:, None]
    nb = dwa.Neighbour("b", START + offset, velocity, intent, holds=True)
    r, _ = _candidates(env, state, limits, dwa.Hazards.none(cfg.horizon), [nb], cfg)
    assert np.any(np.abs(r.controls[:, -1] - r.controls[:, -2]).max(axis=1) > 1e-3)
    held = dwa._held_window_ok(r, [nb], limits, SAFETY, DT, cfg.theta_safe)
    np.testing.assert_array_equal(held, _held_oracle(r, nb, limits, cfg.theta_safe))
    before = dataclasses.replace(r, controls=r.controls[:, :-1], headings=r.headings[:, :-1])
    assert np.any(_held_oracle(before, nb, limits, cfg.theta_safe) != held)


def test_a_neighbour_at_the_same_point_leaves_the_window_open(open_scene):
    # No line of sight to close along: the window rejects nothing (and turns nothing NaN).
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    state = _state()
    intent = np.broadcast_to(START, (cfg.horizon, 3)).copy()
    nb = dwa.Neighbour("b", START.copy(), _polar(0.45, 0.0), intent, holds=True)
    r, _ = _candidates(env, state, limits, dwa.Hazards.none(cfg.horizon), [nb], cfg)
    window, band = dwa._cooperative_ok(state, r, [nb], limits, cfg, SAFETY, DT, cfg.theta_safe)
    assert band == [nb] and window.all()


@pytest.mark.parametrize(
    ("distance", "holds", "parked", "in_band"),
    [
        (9.9, True, False, True),
        (5.5, True, False, True),
        (10.0, True, False, False),  # the band is open: 2·d_safe itself is outside
        (10.5, True, False, False),
        (8.0, False, False, False),  # this vehicle has priority: the other one yields
        (8.0, True, True, False),  # an arrived neighbour is a static obstacle
    ],
)
def test_the_trigger_band_is_a_moving_neighbour_with_priority_within_two_d_safe(
    open_scene, distance, holds, parked, in_band
):
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    state = _state()
    other = START + _polar(distance, 90.0)
    intent = np.broadcast_to(other, (cfg.horizon, 3)).copy()
    nb = dwa.Neighbour("b", other, _polar(0.45, 0.0), intent, holds=holds, parked=parked)
    hazards = dwa.Hazards.none(cfg.horizon)
    r, admissible = _candidates(env, state, limits, hazards, [nb], cfg)
    window, band = dwa._cooperative_ok(state, r, [nb], limits, cfg, SAFETY, DT, cfg.theta_safe)
    assert band == ([nb] if in_band else [])
    assert (window is not None) == in_band
    decision = _decide(env, state, limits, hazards, [nb], cfg)
    assert decision.cooperative == in_band
    expected = admissible
    if in_band:
        keeps = _window_oracle(state, r.first, nb, limits, cfg.theta_safe)[0]
        expected = _yielding_choices(admissible, keeps, _held_oracle(r, nb, limits, cfg.theta_safe))
        assert expected.sum() < admissible.sum()  # the window rejects some here
    assert decision.admissible == int(expected.sum())


# --- an obstacle already too near ------------------------------------------------------------


def test_an_obstacle_already_too_near_may_not_be_closed_on(open_scene):
    # 3 m from the surface of an obstacle to the north, less than the distance the vehicle
    # needs at its speed (v·t_resp + δ_min = 3.75 m): a candidate may not come nearer than
    # it is short of that distance now, however far inside the margin it already is.
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    state = _state()
    radius = 2.0
    centre = START + np.array([0.0, 5.0, 0.0])
    centres = np.broadcast_to(centre, (cfg.horizon, 3))
    hazards = _hazards(centres, radius, 0.0, now=centre)
    r, admissible = _candidates(env, state, limits, hazards, [], cfg)
    gap = _obstacle_gap(r.positions, centres, radius, 0.0)
    d_dyn = _reaction(r) + SAFETY.delta_min
    gap_now = 5.0 - radius
    d_now = state.speed * SAFETY.t_resp + SAFETY.delta_min
    assert gap_now < d_now
    shortfall = gap_now - d_now  # -0.75 m
    keeps = gap - d_dyn >= shortfall
    np.testing.assert_array_equal(admissible, keeps)
    assert np.any(keeps & (gap < d_dyn))  # inside the margin, not closing in: admitted
    assert np.any(~keeps)
    decision = _decide(env, state, limits, hazards, [], cfg)
    assert not decision.recovery
    assert decision.admissible == int(keeps.sum())
    kept = _obstacle_gap(decision.rollout[None], centres, radius, 0.0)[0]
    assert kept >= decision.d_safe_dynamic + shortfall


# --- a seen obstacle without a σ, and an unseen one --------------------------------------------


def test_a_seen_obstacle_with_no_sigma_is_kept_at_its_radius_and_the_dynamic_distance(
    open_scene,
):
    # The predictor has no spread for this obstacle (NaN σ): the margin is the radius and
    # the dynamic safety distance, neither dropped (NaN compares false) nor inflated.
    # A second obstacle in the way is not observed (NaN now): it binds nothing.
    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    state = _state()
    radius = 3.0
    seen = START + np.array([11.0, 0.0, 0.0])
    unseen = START + np.array([5.0, 1.0, 0.0])
    centres = np.stack([np.broadcast_to(seen, (cfg.horizon, 3))] * 2, axis=1).copy()
    centres[:, 1] = unseen
    hazards = dwa.Hazards(
        positions=centres,
        std=np.full((cfg.horizon, 2), np.nan),
        radii=np.array([radius, radius]),
        now=np.array([seen, [np.nan] * 3]),
    )
    r, admissible = _candidates(env, state, limits, hazards, [], cfg)
    gap = _obstacle_gap(r.positions, centres[:, 0], radius, 0.0)
    need = _reaction(r) + SAFETY.delta_min
    keeps = gap >= need
    np.testing.assert_array_equal(admissible, keeps)
    assert np.any(~keeps) and keeps.any()
    assert np.any(keeps & (gap < need + 0.5))  # one more metre of margin would reject these
    assert np.any(keeps & (_obstacle_gap(r.positions, centres[:, 1], radius, 0.0) < 0.0))
    decision = _decide(env, state, limits, hazards, [], cfg)
    assert not decision.recovery
    assert decision.admissible == int(keeps.sum())
    kept = _obstacle_gap(decision.rollout[None], centres[:, 0], radius, 0.0)[0]
    assert kept >= decision.d_safe_dynamic


# --- the domain box ---------------------------------------------------------------------------

# The open scene moved to a domain that does not start at 0: x in [-60, 60], y in [-40, 40].
SHIFTED = (
    SCENE.replace("x = [0.0, 120.0]", "x = [-60.0, 60.0]")
    .replace("y = [0.0, 80.0]", "y = [-40.0, 40.0]")
    .replace("start = [40.0, 40.0, 25.0]", "start = [-20.0, 0.0, 25.0]")
    .replace("goal = [110.0, 40.0, 25.0]", "goal = [50.0, 0.0, 25.0]")
)
assert SHIFTED.count("-60.0") == 1 and SHIFTED.count("-40.0") == 1


@pytest.fixture(scope="module")
def shifted_scene():
    return _env(SHIFTED)


# (position, heading): 6.5 m inside the west and the north wall heading at it; 1 m outside
# the north and the east wall heading along it, slightly inwards.
BOX_CASES = {
    "west wall": ((-53.5, 0.0), math.pi),
    "north wall": ((0.0, 33.5), 0.5 * math.pi),
    "outside north": ((0.0, 41.0), math.pi + 0.05),
    "outside east": ((61.0, 0.0), 0.5 * math.pi + 0.05),
}


def _inside(points, bounds, top):
    """Distance inside the box (the surface lowered to ``top``) of points (..., 3) [m]."""
    lo, hi = bounds[:, 0], np.array([bounds[0, 1], bounds[1, 1], top])
    return np.minimum(points - lo, hi - points).min(axis=-1)


@pytest.mark.parametrize("case", BOX_CASES)
def test_the_domain_box_binds_on_every_wall_and_a_vehicle_outside_may_not_go_farther(
    shifted_scene, case
):
    scenario, env = shifted_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    (x, y), heading = BOX_CASES[case]
    state = VehicleState(np.array([x, y, 25.0]), heading, speed=1.5)
    hazards = dwa.Hazards.none(cfg.horizon)
    r, admissible = _candidates(env, state, limits, hazards, [], cfg)
    top = env.bounds[2, 1] - cfg.surface_margin
    inside = _inside(r.positions, env.bounds, top).min(axis=1)
    now = float(_inside(state.position, env.bounds, np.inf))  # the surface is not a wall here
    assert (now < 0.0) == case.startswith("outside")
    keeps = inside >= min(0.0, now)
    np.testing.assert_array_equal(admissible, keeps)
    assert np.any(~keeps) and keeps.any()
    decision = _decide(env, state, limits, hazards, [], cfg, goal=np.array([0.0, 0.0, 25.0]))
    assert not decision.recovery
    assert decision.admissible == int(keeps.sum())
    assert _inside(decision.rollout, env.bounds, top).min() >= min(0.0, now)


# --- the obstacle cost's distance -------------------------------------------------------------


def test_the_obstacle_cost_sees_the_nearest_of_solids_seabed_and_moving_obstacles():
    # Low over the seabed (3 m) beside the solids, a moving obstacle ahead: the distance
    # C_obs = 1 / (d_min + ε) is charged on is each candidate's least clearance to any of
    # them, and each of the three is the nearest for some candidates.
    scenario, env = _env(SCENE + SOLIDS)
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig(vertical_levels=5)
    state = VehicleState(np.array([40.0, 40.0, 5.0]), 0.0, speed=1.5)
    centre = np.array([52.0, 40.0, 5.0])
    centres = np.broadcast_to(centre, (cfg.horizon, 3))
    hazards = _hazards(centres, 1.0, 0.2, now=centre)
    r, _ = _candidates(env, state, limits, hazards, [], cfg)
    slack = dwa._slack(env, state, r, hazards, [], cfg, SAFETY, limits)
    solids = _solid_clearance(scenario, r.positions).min(axis=1)
    seabed = (r.positions[..., 2] - 2.0).min(axis=1)
    moving = _obstacle_gap(r.positions, centres, 1.0, 0.2)
    np.testing.assert_allclose(slack.d_min, np.minimum(np.minimum(solids, seabed), moving),
                               atol=1e-9)  # fmt: skip
    nearest = np.argmin(np.stack([solids, seabed, moving]), axis=0)
    assert set(nearest.tolist()) == {0, 1, 2}


# --- recovery: contact first ------------------------------------------------------------------


def _cloud_around(position, spacing, radius, hole_xy, hole_radius, steps):
    """Predicted obstacles of ``radius`` on a grid around ``position``, none within
    ``hole_radius`` (horizontally) of ``hole_xy``, holding still over the horizon, far away
    now (so no allowance for an obstacle that is already near)."""
    g = np.arange(-16.0, 16.5, spacing)
    cloud = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3) + position
    cloud = cloud[np.hypot(*(cloud[:, :2] - hole_xy).T) > hole_radius]
    n = cloud.shape[0]
    return dwa.Hazards(
        positions=np.broadcast_to(cloud, (steps, n, 3)).copy(),
        std=np.zeros((steps, n)),
        radii=np.full(n, radius),
        now=cloud + 100.0,
    ), cloud


def _recovery_candidates(env, state, limits, cfg, hazards=None):
    """The rollouts ``dwa._recover`` chooses among: brake and climb over seven yaw rates,
    and the sampled targets with cruise and top speed (rolled out with ``hazards``, none
    by default: only the rollouts' least gap to an obstacle depends on them)."""
    lo, hi = dynamic_window(state, limits, DT, cfg.horizon)
    w_top = (env.bounds[2, 1] - cfg.surface_margin - state.position[2]) / (cfg.horizon * DT)
    omegas = np.linspace(lo[1], hi[1], 7)
    w = float(np.clip(w_top, lo[2], hi[2]))
    brake = np.stack([np.zeros_like(omegas), omegas, np.full_like(omegas, w)], axis=1)
    sampled = sample_controls(
        lo, hi, cfg.samples, cfg.vertical_levels, cfg.yaw_resolution,
        extra_speeds=(limits.cruise_speed, limits.max_speed), extra_yaw=(0.0,),
    )  # fmt: skip
    targets = np.concatenate([brake, sampled])
    steps = cfg.horizon
    hazards = dwa.Hazards.none(steps) if hazards is None else hazards
    return dwa._roll(env, 0.0, state, limits, targets, DT, steps, cfg, hazards)


@pytest.mark.parametrize(
    ("rho", "hole"), [(4.0, 4.5), (5.0, 5.0), (5.0, 5.5), (6.0, 6.5)]
)  # fmt: skip
def test_a_recovery_keeps_farthest_from_contact_whatever_the_obstacles_safety_distance(
    solid_scene, rho, hole
):
    """Nothing admissible: predicted obstacles 2 m apart everywhere but around the near
    cylinder, which the vehicle heads for from ``rho`` m off its axis. Farthest from the
    obstacles' dynamic safety distance (v·t_resp + δ_min) is towards the cylinder; the
    recovery must instead keep its rollout's distance to contact (a solid's surface, an
    obstacle's) at the best any of its candidates reaches, or at least the hard clearance
    (an independent oracle measures the candidates' rollouts)."""
    scenario, env = solid_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    state = VehicleState(np.array([49.0 - rho, 45.5, 25.0]), 0.0, speed=1.5)
    radius = 0.5
    hazards, cloud = _cloud_around(state.position, 2.0, radius, (49.0, 45.5), hole, cfg.horizon)
    decision = _decide(env, state, limits, hazards, [], cfg)
    assert decision.recovery and decision.admissible == 0

    def contact(rollouts):  # (..., T, 3) → least distance to contact [m]
        clearance = _solid_clearance(scenario, rollouts).min(axis=-1)
        gap = np.linalg.norm(rollouts[..., None, :] - cloud, axis=-1).min(axis=(-2, -1)) - radius
        return np.minimum(clearance, gap)

    best = contact(_recovery_candidates(env, state, limits, cfg).positions).max()
    chosen = contact(decision.rollout)
    assert chosen >= min(best, cfg.hard_clearance) - 1e-9


# --- recovery: the least risk of contact with an uncertain obstacle -------------------------


@pytest.mark.parametrize(
    ("offset", "speed", "std_end"),
    [(-8.0, 2.0, 30.0), (-10.0, 2.5, 40.0), (-6.0, 1.5, 20.0), (-8.0, 2.0, 15.0)],
)
def test_a_recovery_takes_the_least_risk_of_contact_with_an_uncertain_obstacle(
    open_scene, offset, speed, std_end
):
    """An obstacle crosses the vehicle's course ahead, its prediction's σ growing to tens
    of metres by the horizon's end (as a fast obstacle's does, predicted far ahead): its
    inflated surface covers every rollout, so nothing is admissible, and the distance to
    it is decided at the last step, where the prediction says least. The recovery must
    take a candidate whose probability of contact (the obstacle's centre within its
    radius, under the prediction's Gaussian error; an independent oracle with scipy's
    non-central χ²) is within ``recovery_risk_tie`` of the least any candidate reaches
    — and so keep clear of the predicted track, which ranking by the inflated surface
    alone crossed 0.2–0.3 m from it."""
    from scipy.stats import ncx2

    scenario, env = open_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    cfg = dwa.DWAConfig()
    state = VehicleState(np.array([40.0, 40.0, 25.0]), 0.0, speed=1.5)
    radius = 2.0
    steps = np.arange(1, cfg.horizon + 1) * DT
    now = np.array([46.0, 40.0 + offset, 25.0])
    centres = now + np.outer(steps, [0.0, speed, 0.0])
    std = np.linspace(0.2, std_end, cfg.horizon)
    hazards = dwa.Hazards(centres[:, None, :], std[:, None], np.array([radius]), now[None, :])
    decision = _decide(env, state, limits, hazards, [], cfg)
    assert decision.recovery and decision.admissible == 0

    def risk(rollouts):  # (..., T, 3) → the largest probability of contact over the steps
        d = np.linalg.norm(rollouts - centres, axis=-1)
        return ncx2.cdf((radius / std) ** 2, 3, (d / std) ** 2).max(axis=-1)

    least = risk(_recovery_candidates(env, state, limits, cfg).positions).min()
    assert risk(decision.rollout) <= least * (1.0 + cfg.recovery_risk_tie) + 1e-6
    gap = np.linalg.norm(decision.rollout - centres, axis=-1).min() - radius
    assert gap >= 2.0
