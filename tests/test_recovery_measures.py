"""What a DWA recovery ranks its candidates by (mission/slack.py, docs/decisions.md
"Recovery"): the distance to contact — a solid's surface, the altitude floor, the domain's
walls, a moving obstacle's predicted surface inflated by σ, d_safe from a neighbour's
announced rollout, each held to "no farther" for a vehicle already past it — and the
probability of contact with a moving obstacle.

An independent numpy/scipy oracle measures the candidates' rollouts (the positions the
rollout kernel returns); each case puts the vehicle near one line only, so that it binds
for every candidate, once with the vehicle outside the line and once already past it.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.stats import ncx2

from auvfleet.mission import dwa
from auvfleet.mission.cooperation import Neighbour
from auvfleet.mission.dwa_candidates import dynamic_window, sample_controls
from auvfleet.mission.slack import contact_slack, fixed_contact_slack, obstacle_risk
from auvfleet.mission.vehicle import VehicleLimits, VehicleState
from test_dwa_admissibility import _inside, _recovery_candidates
from test_dwa_margins import DT, SAFETY, SCENE, SOLIDS, _env, _solid_clearance

SEABED = 2.0  # the flat seabed of SCENE [m]
FLOOR = 3.0  # the vehicle's altitude floor in these tests [m]


@pytest.fixture(scope="module")
def scene():
    scenario, env = _env(SCENE + SOLIDS)
    limits = dataclasses.replace(VehicleLimits.from_auv(scenario.auvs[0]), altitude_floor=FLOOR)
    return scenario, env, limits


def _rollouts(env, state, limits, hazards, cfg):
    """A recovery's candidates (a spread of targets over the window) rolled out."""
    lo, hi = dynamic_window(state, limits, DT, cfg.horizon)
    targets = sample_controls(lo, hi, cfg.samples, 5, cfg.yaw_resolution, (0.0, 1.0, 2.0), (0.0,))
    return dwa._roll(env, 0.0, state, limits, targets, DT, cfg.horizon, cfg, hazards)


def _oracle(scenario, env, state, P, cfg, obstacle=None, neighbour=None):
    """Distance to contact of each rollout P (C, T, 3) [m], and that of the known lines
    alone: the least over the steps of each line's distance, less the vehicle's own where
    it is already past the line."""
    p = state.position
    clear = _solid_clearance(scenario, P).min(axis=1)
    clear_now = float(_solid_clearance(scenario, p[None])[0])
    alt = (P[..., 2] - SEABED).min(axis=1)
    alt_now = p[2] - SEABED
    b = env.bounds
    box = _inside(P, b, max(b[2, 1] - cfg.surface_margin, p[2])).min(axis=1)
    box_now = min(float(np.min(p - b[:, 0])), float(np.min(b[:2, 1] - p[:2])))
    fixed = np.minimum.reduce(
        [clear - min(0.0, clear_now), alt - min(FLOOR, alt_now), box - min(0.0, box_now)]
    )
    if neighbour is not None:
        d = np.linalg.norm(P - neighbour.intent[None], axis=-1).min(axis=1)
        d_now = float(np.linalg.norm(neighbour.position - p))
        fixed = np.minimum(fixed, d - min(SAFETY.d_safe, d_now))
    contact = fixed
    if obstacle is not None:
        centres, radius, std = obstacle
        gap = (np.linalg.norm(P - centres[None], axis=-1) - radius - std).min(axis=1)
        gap_now = float(np.linalg.norm(centres[0] - p) - radius)
        contact = np.minimum(contact, gap - min(0.0, gap_now))
    return contact, fixed


def _obstacle(centre, velocity, radius, std, steps, now=None):
    k = np.arange(1, steps + 1)[:, None] * DT
    centres = np.asarray(centre, float) + k * np.asarray(velocity, float)
    now = centres[0] if now is None else np.asarray(now, float)
    hazards = dwa.Hazards(
        centres[:, None, :].copy(), np.full((steps, 1), std), np.array([radius]), now[None, :]
    )
    return hazards, (centres, radius, std)


# (position, heading): near one line each, outside it and already past it.
CASES = {
    "solid, outside": ((44.0, 45.5, 25.0), 0.0),  # 2.5 m short of the near cylinder
    "solid, inside": ((49.0, 44.0, 25.0), 0.0),  # 1 m inside it
    "floor, above": ((20.0, 20.0, 5.5), 0.0),  # 0.5 m above the floor
    "floor, below": ((20.0, 20.0, 4.0), 0.0),  # 1 m below it
    "wall, inside": ((1.5, 20.0, 25.0), np.pi),  # 1.5 m from the west wall, heading for it
    "wall, outside": ((-1.0, 20.0, 25.0), np.pi),  # 1 m beyond it
}


@pytest.mark.parametrize("case", CASES)
def test_the_distance_to_contact_of_solids_floor_and_walls(scene, case):
    scenario, env, limits = scene
    cfg = dwa.DWAConfig()
    position, heading = CASES[case]
    state = VehicleState(np.array(position), heading, speed=1.0)
    r = _rollouts(env, state, limits, dwa.Hazards.none(cfg.horizon), cfg)
    contact, fixed = _oracle(scenario, env, state, r.positions, cfg)
    none = dwa.Hazards.none(cfg.horizon)
    got = contact_slack(env, state, r, none, [], SAFETY, limits)
    np.testing.assert_allclose(got, contact, atol=1e-9)
    np.testing.assert_allclose(fixed_contact_slack(env, state, r, [], SAFETY, limits), fixed,
                               atol=1e-9)  # fmt: skip
    # The line is near (every other is 10 m away or more) and the candidates differ on it.
    assert contact.max() < 3.0 and np.ptp(contact) > 0.05


@pytest.mark.parametrize("gap_now", [3.0, -0.5])
def test_the_distance_to_contact_of_a_moving_obstacle(scene, gap_now):
    scenario, env, limits = scene
    cfg = dwa.DWAConfig()
    state = VehicleState(np.array([20.0, 20.0, 25.0]), 0.0, speed=1.0)
    radius, std = 1.5, 0.4
    # Coming at the vehicle head-on from gap_now + radius ahead, at 0.5 m/s.
    start = state.position + np.array([radius + gap_now + 0.25, 0.0, 0.0])
    now = state.position + np.array([radius + gap_now, 0.0, 0.0])
    hazards, obstacle = _obstacle(start, (-0.5, 0.0, 0.0), radius, std, cfg.horizon, now=now)
    r = _rollouts(env, state, limits, hazards, cfg)
    contact, fixed = _oracle(scenario, env, state, r.positions, cfg, obstacle=obstacle)
    np.testing.assert_allclose(contact_slack(env, state, r, hazards, [], SAFETY, limits), contact,
                               atol=1e-9)  # fmt: skip
    # The obstacle is what binds; the known lines alone leave the vehicle far from contact.
    np.testing.assert_allclose(fixed_contact_slack(env, state, r, [], SAFETY, limits), fixed,
                               atol=1e-9)  # fmt: skip
    assert fixed.min() > contact.max()


@pytest.mark.parametrize("d_now", [7.0, 3.5])
def test_the_distance_to_contact_of_a_neighbours_announced_rollout(scene, d_now):
    scenario, env, limits = scene
    cfg = dwa.DWAConfig()
    state = VehicleState(np.array([20.0, 20.0, 25.0]), 0.0, speed=1.0)
    # A neighbour d_now ahead, announcing it comes back towards the vehicle at 0.5 m/s.
    k = np.arange(1, cfg.horizon + 1)[:, None] * DT
    here = state.position + np.array([d_now, 0.0, 0.0])
    intent = here + k * np.array([-0.5, 0.0, 0.0])
    neighbour = Neighbour("b", here, np.array([-0.5, 0.0, 0.0]), intent, holds=True)
    r = _rollouts(env, state, limits, dwa.Hazards.none(cfg.horizon), cfg)
    contact, fixed = _oracle(scenario, env, state, r.positions, cfg, neighbour=neighbour)
    none = dwa.Hazards.none(cfg.horizon)
    np.testing.assert_allclose(contact_slack(env, state, r, none, [neighbour], SAFETY, limits),
                               contact, atol=1e-9)  # fmt: skip
    np.testing.assert_allclose(fixed_contact_slack(env, state, r, [neighbour], SAFETY, limits),
                               fixed, atol=1e-9)  # fmt: skip
    assert contact.max() < 3.0 and np.ptp(contact) > 0.05
    # Fewer candidates than steps: the neighbour's rollout is still read over the horizon.
    few = dataclasses.replace(r, positions=r.positions[:3], least=r.least[:3])
    np.testing.assert_allclose(fixed_contact_slack(env, state, few, [neighbour], SAFETY, limits),
                               fixed[:3], atol=1e-9)  # fmt: skip


def _risk_oracle(P, centres, radius, std):
    """Largest probability over the steps that the centre N(μ, σ²I) is within radius (σ
    a number or one per step; σ = 0: contact or not)."""
    d = np.linalg.norm(P - centres[None], axis=-1)
    std = np.broadcast_to(np.asarray(std, float), d.shape[1:])
    if not std.any():
        return (d <= radius).astype(float).max(axis=1)
    return ncx2.cdf((radius / std) ** 2, 3, (d / std) ** 2).max(axis=1)


@pytest.mark.parametrize("std", [0.5, 2.0, 0.0])
def test_the_risk_of_contact_is_the_largest_probability_over_steps_and_obstacles(scene, std):
    _, env, limits = scene
    cfg = dwa.DWAConfig()
    state = VehicleState(np.array([20.0, 20.0, 25.0]), 0.0, speed=1.0)
    steps = cfg.horizon
    # Two obstacles crossing ahead, one to the left, one to the right, and a third that
    # nobody sees (NaN now) sitting on the vehicle's course.
    a, oa = _obstacle(state.position + np.array([3.0, -4.0, 0.0]), (0.0, 1.0, 0.0), 1.0, std, steps)
    b, ob = _obstacle(state.position + np.array([4.0, 4.0, 0.0]), (0.0, -1.0, 0.0), 1.5, std, steps)
    unseen = state.position + np.array([2.0, 0.0, 0.0])
    hazards = dwa.Hazards(
        positions=np.concatenate(
            [a.positions, b.positions, np.broadcast_to(unseen, (steps, 1, 3))], axis=1
        ),
        std=np.concatenate([a.std, b.std, np.zeros((steps, 1))], axis=1),
        radii=np.array([1.0, 1.5, 3.0]),
        now=np.vstack([a.now, b.now, np.full((1, 3), np.nan)]),
    )
    r = _rollouts(env, state, limits, hazards, cfg)
    want = np.maximum(_risk_oracle(r.positions, *oa), _risk_oracle(r.positions, *ob))
    np.testing.assert_allclose(obstacle_risk(r, hazards), want, atol=1e-9)
    assert want.min() < 0.5 * want.max()  # the candidates differ
    # No obstacle in sight: no risk.
    assert not obstacle_risk(r, dwa.Hazards.none(steps)).any()


def test_a_seen_obstacle_without_a_forecast_or_a_sigma(scene):
    """A NaN σ counts as none (as in the inflation): contact is then certain or not; a
    seen obstacle whose predicted centres are NaN adds no risk."""
    _, env, limits = scene
    cfg = dwa.DWAConfig()
    state = VehicleState(np.array([20.0, 20.0, 25.0]), 0.0, speed=1.0)
    steps = cfg.horizon
    ahead = state.position + np.array([3.0, 0.0, 0.0])
    hazards, (centres, radius, _) = _obstacle(ahead, (0.0, 0.0, 0.0), 1.0, np.nan, steps)
    r = _rollouts(env, state, limits, hazards, cfg)
    want = _risk_oracle(r.positions, centres, radius, 0.0)
    np.testing.assert_array_equal(obstacle_risk(r, hazards), want)
    assert want.min() == 0.0 and want.max() == 1.0
    lost = dataclasses.replace(hazards, positions=np.full_like(hazards.positions, np.nan))
    assert not obstacle_risk(r, lost).any()


# --- the recovery's choice --------------------------------------------------------------------


def _expected_choice(scenario, env, state, limits, hazards, obstacles, neighbours, cfg):
    """The candidates, the index of the one the recovery must take, and what decided: (1) out of
    contact with the known lines where any candidate is; (2) within recovery_risk_tie of
    the least risk of contact with a moving obstacle; (3) contact first — among those
    keeping hard_clearance from contact, the largest slack over the hard constraints, else
    the largest distance to contact; brake and climb unless another candidate is more
    than recovery_tie better."""
    r, n_brake = _recovery_candidates(env, state, limits, cfg, hazards), 7
    P = r.positions
    contact, fixed = _oracle(scenario, env, state, P, cfg)
    for nb in neighbours:
        _, fixed_nb = _oracle(scenario, env, state, P, cfg, neighbour=nb)
        fixed = np.minimum(fixed, fixed_nb)
    contact = fixed.copy()
    risk = np.zeros(P.shape[0])
    for centres, radius, std in obstacles:
        gap = (np.linalg.norm(P - centres[None], axis=-1) - radius - std).min(axis=1)
        gap_now = float(np.linalg.norm(centres[0] - state.position) - radius)
        contact = np.minimum(contact, gap - min(0.0, gap_now))
        risk = np.maximum(risk, _risk_oracle(P, centres, radius, std))
    risk = np.where(fixed >= min(0.0, fixed.max()), risk, np.inf)
    near = risk <= risk.min() + max(cfg.recovery_risk_tie * risk.min(), 1e-6)
    keep = np.where(near, np.minimum(contact, cfg.hard_clearance), -np.inf)
    slack = dwa._slack(env, state, r, hazards, neighbours, cfg, SAFETY, limits).total
    if keep.max() >= cfg.hard_clearance:
        score = np.where(keep >= cfg.hard_clearance, slack, -np.inf)
    else:
        score = keep
    brake, best = int(np.argmax(score[:n_brake])), int(np.argmax(score))
    chosen = best if score[best] > score[brake] + cfg.recovery_tie else brake
    # What decided: whether the risk narrowed the choice, whether some kept clear.
    how = {"risk": not near.all(), "keepers": keep.max() >= cfg.hard_clearance}
    return r, chosen, how


def _cloud(centre, spacing, radius, hole_xy, hole, steps, std=0.0, top=np.inf, extent=12.0):
    """Obstacles on a grid within ``extent`` of ``centre`` holding still, none within
    ``hole`` of ``hole_xy`` horizontally nor above ``top``, far away now."""
    g = np.arange(-extent, extent + 0.5 * spacing, spacing)
    cloud = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3) + centre
    cloud = cloud[(np.hypot(*(cloud[:, :2] - hole_xy).T) > hole) & (cloud[:, 2] <= top)]
    n = cloud.shape[0]
    hazards = dwa.Hazards(np.broadcast_to(cloud, (steps, n, 3)).copy(), np.full((steps, n), std),
                          np.full(n, radius), cloud + 100.0)  # fmt: skip
    return hazards, [(np.broadcast_to(c, (steps, 3)), radius, std) for c in cloud]


def _recovery_scene(name, scenario, env, limits, cfg):
    """(state, limits, hazards, obstacles for the oracle, neighbours) of each case."""
    steps = cfg.horizon
    if name == "solids and a cloud":  # contact first: the cylinder against the cloud
        state = VehicleState(np.array([44.0, 45.5, 25.0]), 0.0, speed=1.5)
        hazards, obstacles = _cloud(state.position, 2.0, 0.5, (49.0, 45.5), 5.0, steps)
        return state, limits, hazards, obstacles, []
    if name == "an uncertain crosser":  # the risk decides
        state = VehicleState(np.array([20.0, 20.0, 25.0]), 0.0, speed=1.5)
        hazards, obstacle = _obstacle(state.position + np.array([6.0, -8.0, 0.0]),
                                      (0.0, 2.0, 0.0), 2.0, 0.0, steps)  # fmt: skip
        std = np.linspace(0.2, 30.0, steps)[:, None]
        hazards = dataclasses.replace(hazards, std=std)
        return state, limits, hazards, [(obstacle[0], 2.0, std[:, 0])], []
    if name in CLIMBS:  # brake and climb
        # Obstacles all round at its depth and below, none above: climbing is the way out.
        z, w_now, vertical_accel, _ = CLIMBS[name]
        slow = dataclasses.replace(
            limits, max_vertical_speed=0.3, max_vertical_accel=vertical_accel
        )
        state = VehicleState(np.array([20.0, 20.0, z]), 0.3, speed=1.5, vertical_speed=w_now)
        hazards, obstacles = _cloud(state.position, 1.0, 0.4, (20.0, 20.0), 0.0, steps,
                                    top=state.position[2], extent=6.0)  # fmt: skip
        return state, slow, hazards, obstacles, []
    if name in RINGS:  # contact first: the slack among the keepers
        speed, radius, count, opening, std = RINGS[name]
        state = VehicleState(np.array([43.0, 45.5, 25.0]), 0.0, speed=speed)
        a = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
        a = a[np.abs(np.angle(np.exp(1j * a))) > opening]  # open towards the near cylinder
        ring = np.stack([radius * np.cos(a), radius * np.sin(a), np.zeros(a.size)], axis=1)
        ring = state.position + np.vstack([ring, [[0.0, 0.0, radius], [0.0, 0.0, -radius]]])
        n = ring.shape[0]
        hazards = dwa.Hazards(np.broadcast_to(ring, (steps, n, 3)).copy(),
                              np.full((steps, n), std), np.full(n, 0.5), ring + 100.0)  # fmt: skip
        obstacles = [(np.broadcast_to(c, (steps, 3)), 0.5, std) for c in ring]
        return state, limits, hazards, obstacles, []
    if name == "a solid before the risk":  # the known lines gate the risk
        # An uncertain obstacle overtaking from behind: the least risk is ahead, in the
        # near cylinder.
        state = VehicleState(np.array([44.0, 45.5, 25.0]), 0.0, speed=1.5)
        hazards, obstacle = _obstacle(state.position + np.array([-2.0, 1.0, 0.0]),
                                      (2.0, 0.0, 0.0), 1.5, 0.0, steps)  # fmt: skip
        std = np.linspace(0.2, 2.0, steps)[:, None]
        hazards = dataclasses.replace(hazards, std=std)
        return state, limits, hazards, [(obstacle[0], 1.5, std[:, 0])], []
    if name == "a neighbour head-on":  # the neighbour's d_safe among the known lines
        state = VehicleState(np.array([20.0, 20.0, 25.0]), 0.0, speed=1.5)
        k = np.arange(1, steps + 1)[:, None] * DT
        here = state.position + np.array([6.0, 0.5, 0.0])
        nb = Neighbour("b", here, np.array([-1.5, 0.0, 0.0]), here + k * np.array([-1.5, 0, 0]),
                       holds=True)  # fmt: skip
        hazards, obstacles = _cloud(state.position, 2.5, 0.5, (20.0, 26.0), 3.0, steps)
        return state, limits, hazards, obstacles, [nb]
    raise KeyError(name)


# Brake and climb under the surface margin (z = 49.5 m): (depth z [m], vertical speed now
# [m/s], vertical acceleration [m/s²], the climb rate held [m/s]). 1 m under it the rate
# that reaches it at the horizon's end is 0.2 m/s; 2 m under it 0.4 m/s, beyond the
# vehicle's 0.3 m/s; 0.6 m under it 0.12 m/s, below the 0.2 m/s a vehicle climbing at
# 0.3 m/s can slow to at 0.02 m/s².
CLIMBS = {
    "under the surface": (48.5, 0.0, 0.25, 0.2),
    "the climb clipped": (47.5, 0.0, 0.25, 0.3),
    "the climb clipped from below": (48.9, 0.3, 0.02, 0.2),
}
# Obstacles of radius 0.5 m on a ring round the vehicle and above and below it, before the
# near cylinder: (speed [m/s], ring radius [m], obstacles, opening towards the cylinder
# [rad], σ [m]). Some candidates keep a metre from contact and the slack chooses among
# them; with σ = 1 m no brake-and-climb candidate is among them, though one has a slack
# within the brake tie of the best.
RINGS = {
    "keepers in a ring": (1.5, 5.0, 16, 0.6, 0.0),
    "keepers in an uncertain ring": (1.5, 4.5, 8, 0.0, 1.0),
}
RECOVERIES = [
    "solids and a cloud",
    *RINGS,
    "an uncertain crosser",
    "a solid before the risk",
    *CLIMBS,
    "a neighbour head-on",
]


@pytest.mark.parametrize("name", RECOVERIES)
def test_a_recovery_takes_the_candidate_its_rule_names(scene, name):
    """Nothing admissible: ``dwa_step`` recovers, and its control and rollout are those of
    the candidate an independent oracle of the documented rule names."""
    scenario, env, limits = scene
    cfg = dwa.DWAConfig()
    state, limits, hazards, obstacles, neighbours = _recovery_scene(
        name, scenario, env, limits, cfg
    )
    goal = state.position + np.array([30.0, 0.0, 0.0])
    decision = dwa.dwa_step(env, 0.0, state, limits, goal, hazards, neighbours, cfg, SAFETY,
                            dt=DT, progress=0.2)  # fmt: skip
    assert decision.recovery and decision.admissible == decision.candidates == 0
    r, chosen, how = _expected_choice(
        scenario, env, state, limits, hazards, obstacles, neighbours, cfg
    )
    np.testing.assert_array_equal(decision.control, r.first[chosen])
    np.testing.assert_array_equal(decision.rollout, r.positions[chosen])
    if name == "an uncertain crosser":
        assert how["risk"]
    if name in RINGS:  # some keep clear, and the slack chose among them
        assert how["keepers"]
    if name == "keepers in an uncertain ring":  # ... and no brake-and-climb candidate does
        assert chosen >= 7
    if name == "a solid before the risk":
        _, fixed = _oracle(scenario, env, state, r.positions, cfg)
        risk = _risk_oracle(r.positions, obstacles[0][0], 1.5, obstacles[0][2])
        assert fixed[chosen] >= 0.0 and risk[fixed < 0.0].min() < risk[chosen]
    if name in CLIMBS:
        assert chosen < 7  # a brake-and-climb candidate, at the climb rate that reaches
        # the surface margin, clipped to the window
        assert r.controls[chosen, -1, 2] == pytest.approx(CLIMBS[name][3])
