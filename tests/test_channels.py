"""Critical channels, the channel score, channel-routed particles and the weight adaptation."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.environment.build import build_environment
from auvfleet.planning.channel_injection import (
    adapt_weights,
    channel_particles,
    channel_score,
    route_through_channels,
)
from auvfleet.planning.channels import (
    ChannelObstacles,
    channel_obstacles,
    critical_channels,
    default_nav_height,
    default_w_safe,
    problem_channels,
)
from auvfleet.planning.problem import problem_from_scenario
from auvfleet.scenario import load_scenario
from auvfleet.scenario.load import parse_scenario

# Two more cylinders on the small scene's line x = 60: sonar-1 (60, 40, R 8) and sonar-2
# (60, 15, R 5) leave a gap of 25 − 8 − 5 = 12 m; sonar-3 (60, 68, R 5) one of 15 m.
EXTRA_CYLINDERS = """
[[cylinders]]
name = "sonar-2"
center = [60.0, 15.0]
radius = 5.0
height = 40.0

[[cylinders]]
name = "sonar-3"
center = [60.0, 68.0]
radius = 5.0
height = 40.0
"""


def _with_scene_attributes(problem, scenario):
    """The attributes the lead adds to FleetPathProblem, set here where still missing."""
    if not hasattr(problem, "seamounts"):
        problem.seamounts = tuple(scenario.seamounts)
    if not hasattr(problem, "density_max"):
        problem.density_max = scenario.density_max
    return problem


@pytest.fixture(scope="module")
def default_scene():
    """The default scenario, its environment and planning problem (built once)."""
    scenario = load_scenario("default").scenario
    env = build_environment(scenario)
    problem = _with_scene_attributes(problem_from_scenario(scenario, env), scenario)
    return scenario, env, problem


@pytest.fixture(scope="module")
def column_scene(small_scenario_text):
    """The small test scene (frozen currents) with three cylinders in a column at x = 60."""
    scenario = parse_scenario(small_scenario_text + EXTRA_CYLINDERS).scenario
    env = build_environment(scenario)
    problem = _with_scene_attributes(problem_from_scenario(scenario, env), scenario)
    return scenario, env, problem


def _ridge(channels, a: str, b: str) -> int:
    names = channels.obstacles.names
    want = sorted((names.index(a), names.index(b)))
    rows = np.flatnonzero(np.all(channels.pairs == want, axis=1))
    assert rows.size == 1, f"no single ridge between {a} and {b}"
    return int(rows[0])


# --- geometry ------------------------------------------------------------------------------


def test_two_cylinders_at_a_known_gap_give_that_width(column_scene):
    _, env, _ = column_scene
    ch = critical_channels(env, (), 10.0)
    r = _ridge(ch, "sonar-1", "sonar-2")
    assert ch.widths[r] == pytest.approx(12.0, abs=1e-9)
    assert ch.widths[_ridge(ch, "sonar-1", "sonar-3")] == pytest.approx(15.0, abs=1e-9)
    # The cylinder–box gap: sonar-2's rim at x = 65, reef-1's face at x = 75.
    assert ch.widths[_ridge(ch, "sonar-2", "reef-1")] == pytest.approx(10.0, abs=0.05)
    assert ch.critical[r]


def test_footprint_distances_are_exact_for_discs_and_boxes():
    obs = ChannelObstacles(
        ("disc", "box", "mount"),
        ("cylinder", "cuboid", "seamount"),
        np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 20.0]]),
        np.array([[2.0, 2.0], [1.0, 3.0], [4.0, 4.0]]),
    )
    d = obs.distance(np.array([[5.0, 0.0], [13.0, 7.0], [10.0, 1.0], [0.0, 26.0]]))
    assert d[0, 0] == pytest.approx(3.0)  # disc: 5 − 2
    assert d[1, 1] == pytest.approx(np.hypot(2.0, 4.0))  # box corner (11, 3)
    assert d[2, 1] == pytest.approx(-1.0)  # inside the box, 1 m from the faces x = 9 and 11
    assert d[3, 2] == pytest.approx(2.0)  # round seamount footprint: 6 − 4


def test_kept_ridges_are_narrow_but_passable_and_far_pairs_are_dropped(default_scene):
    scenario, env, problem = default_scene
    ch = problem_channels(problem)
    w_safe = default_w_safe(problem.settings)
    assert w_safe == pytest.approx(2 * (scenario.safety.d_safe + scenario.safety.delta_min))
    assert ch.n_critical >= 1
    kept = ch.widths[ch.critical]
    assert np.all((kept >= w_safe) & (kept <= 2 * w_safe))
    assert not np.any(ch.critical & ((ch.widths < w_safe) | (ch.widths > 2 * w_safe)))
    # sonar-2 (160, 85) and the seamount at (60, 60) are neighbours in the diagram but
    # ~100 m apart: their ridge is there and is not kept.
    far = _ridge(ch, "sonar-2", "seamount-1")
    assert ch.widths[far] > 2 * w_safe
    assert not ch.critical[far]
    # Ridges are clipped to the domain.
    (x0, x1), (y0, y1) = env.bounds[:2]
    seg = ch.segments
    assert np.all((seg[..., 0] >= x0 - 1e-9) & (seg[..., 0] <= x1 + 1e-9))
    assert np.all((seg[..., 1] >= y0 - 1e-9) & (seg[..., 1] <= y1 + 1e-9))


def test_seamounts_block_only_above_the_navigable_level(default_scene):
    scenario, env, problem = default_scene
    z_nav = default_nav_height(problem.settings)
    assert z_nav == pytest.approx(40.0)  # the lowest start/goal height of the fleet
    obs = channel_obstacles(env, scenario.seamounts, z_nav, altitude_min=3.0)
    # Heights 40, 35, 45, 38, 30: only those above z_nav − Δh_min = 37 m are obstacles.
    assert [n for n in obs.names if n.startswith("seamount")] == [
        "seamount-1",
        "seamount-3",
        "seamount-4",
    ]
    # At the footprint's edge the Gaussian equals z_nav − Δh_min.
    k = obs.names.index("seamount-3")
    m = scenario.seamounts[2]
    edge_x = m.center[0] + obs.half_sizes[k, 0]
    assert m.height * np.exp(-((edge_x - m.center[0]) ** 2) / (2 * m.sigma[0] ** 2)) == (
        pytest.approx(37.0)
    )
    assert len(channel_obstacles(env, scenario.seamounts, None)) == 4  # solids only


def test_fewer_than_two_obstacles_have_no_channels(column_scene):
    _, env, _ = column_scene
    one = ChannelObstacles(("c",), ("cylinder",), np.array([[50.0, 40.0]]), np.array([[5.0, 5.0]]))
    ch = critical_channels(env, (), 10.0, obstacles=one)
    assert ch.n_ridges == 0 and ch.n_critical == 0
    assert np.all(np.isinf(ch.distance_to_critical(np.array([[1.0, 2.0]]))))


# --- score -----------------------------------------------------------------------------------


def test_score_ranks_narrower_denser_points_higher(default_scene):
    _, env, _ = default_scene
    # Beside sonar-1 (crowded) and in open water near the south-east corner.
    dense = np.array([100.0, 110.0, 45.0])
    open_water = np.array([185.0, 20.0, 45.0])
    pts = np.stack([dense, open_water])
    rho = env.density(pts)
    assert rho[0] > rho[1]
    s = channel_score(env, pts, np.array([16.0, 30.0]), (0.5, 0.5, 0.0), width_ref=16.0)
    assert s[0] > s[1]
    # Each term alone: narrower wins at the same point, denser wins at the same width.
    same = channel_score(env, np.stack([dense, dense]), np.array([16.0, 30.0]), (1.0, 0.0, 0.0))
    assert same[0] > same[1]
    dens = channel_score(env, pts, np.array([20.0, 20.0]), (0.0, 1.0, 0.0))
    assert dens[0] > dens[1]


def test_score_with_unit_scales_is_the_papers_formula(column_scene):
    _, env, _ = column_scene
    pts = np.array([[30.0, 20.0, 30.0], [60.0, 27.5, 30.0]])
    width = np.array([12.0, 20.0])
    w = np.array([0.2, 0.5, 0.3])
    expect = (
        w[0] / width
        + w[1] * env.density(pts)
        + w[2] * np.linalg.norm(env.current(pts, 0.0), axis=-1)
    )
    np.testing.assert_allclose(channel_score(env, pts, width, w), expect)


# --- channel particles -------------------------------------------------------------------------


def _channel_knots(problem, inj):
    knots = inj.X.reshape(inj.X.shape[0], problem.n_auvs, problem.model.n_knots, 3)
    idx = np.repeat(inj.knot_index[..., None], 3, axis=-1)
    return knots, np.take_along_axis(knots, idx, axis=2)  # (P, M, D, 3), (P, M, 2, 3)


def test_injected_particles_lie_on_critical_channels(default_scene):
    _, _, problem = default_scene
    ch = problem_channels(problem)
    inj = route_through_channels(problem, 24, np.random.default_rng(3), channels=ch)
    assert inj.X.shape == (24, problem.n_var)
    assert np.all((inj.X >= problem.lower) & (inj.X <= problem.upper))
    assert inj.routed.all()
    _, on = _channel_knots(problem, inj)
    assert np.max(ch.distance_to_critical(on[..., :2])) < 1e-6
    np.testing.assert_allclose(on[..., :2], inj.channel_points, atol=1e-9)
    # The channel knots survive the problem's decoding (knots sorted by progress).
    decoded = problem.knots(inj.X)
    assert np.all(np.min(ch.distance_to_critical(decoded[..., :2]), axis=2) < 1e-6)
    # Channel points lie between each AUV's start and goal.
    s, g = problem.settings.starts[:, :2], problem.settings.goals[:, :2]
    prog = np.einsum("pmk,mk->pm", on[:, :, 0, :2] - s, g - s) / np.sum((g - s) ** 2, axis=1)
    assert np.all((prog >= 0.1) & (prog <= 0.9))
    # Particles differ from each other.
    assert len(np.unique(inj.X.round(6), axis=0)) == 24


def test_injected_particles_respect_the_terrain_band(default_scene):
    _, env, problem = default_scene
    X = channel_particles(problem, 30, np.random.default_rng(5))
    knots = problem.knots(X)
    alt = knots[..., 2] - env.seabed(knots)
    lo = problem.settings.altitude_min[None, :, None]
    hi = problem.settings.altitude_max[None, :, None]
    room = env.seabed(knots) + lo <= env.bounds[2, 1]  # where the box allows the band
    assert room.all()
    assert np.all(alt[room] >= np.broadcast_to(lo, alt.shape)[room] - 1e-9)
    assert np.all(alt[room] <= np.broadcast_to(hi, alt.shape)[room] + 1e-9)


def test_one_or_two_channel_points_on_different_ridges(column_scene):
    _, env, problem = column_scene
    ch = critical_channels(
        env, (), 10.0, nav_height=default_nav_height(problem.settings), altitude_min=3.0
    )
    assert ch.n_critical >= 3
    inj = route_through_channels(problem, 40, np.random.default_rng(11), channels=ch)
    assert set(np.unique(inj.n_points)) == {1, 2}
    _, on = _channel_knots(problem, inj)
    assert np.max(ch.distance_to_critical(on[..., :2])) < 1e-6
    two = inj.n_points == 2
    k = inj.knot_index
    assert np.all(k[..., 0][two] < k[..., 1][two])
    assert np.all(k[..., 0][~two] == k[..., 1][~two])
    # The two points of a pair are on two different ridges: they are more than one
    # sample spacing apart.
    gap = np.linalg.norm(inj.channel_points[:, :, 0] - inj.channel_points[:, :, 1], axis=-1)
    assert np.all(gap[two] > 1.0)
    # Particles cycle through the ranked ridges, so more than one ridge is used per AUV.
    for m in range(problem.n_auvs):
        ridges = {tuple(p) for p in np.round(inj.channel_points[:, m, 0], 1)}
        assert len(ridges) > 1


def test_channel_particles_are_reproducible_and_seeded(column_scene):
    _, _, problem = column_scene
    a = channel_particles(problem, 8, np.random.default_rng(0))
    b = channel_particles(problem, 8, np.random.default_rng(0))
    c = channel_particles(problem, 8, np.random.default_rng(1))
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    assert channel_particles(problem, 0, np.random.default_rng(0)).shape == (0, problem.n_var)


def test_without_channels_particles_stay_on_the_straight_line(column_scene):
    _, env, problem = column_scene
    one = ChannelObstacles(("c",), ("cylinder",), np.array([[50.0, 40.0]]), np.array([[5.0, 5.0]]))
    ch = critical_channels(env, (), 10.0, obstacles=one)
    inj = route_through_channels(problem, 6, np.random.default_rng(2), channels=ch)
    assert not inj.routed.any()
    assert inj.X.shape == (6, problem.n_var)
    assert np.all((inj.X >= problem.lower) & (inj.X <= problem.upper))
    assert np.all(np.isnan(inj.scores))


# --- weight adaptation -----------------------------------------------------------------------


def test_weight_adaptation_lowers_the_quality_index():
    target = np.array([0.6, 0.3, 0.1])

    def J(w):
        return 1.0 + float(np.sum((w - target) ** 2))

    w = np.full(3, 1.0 / 3.0)
    history = [J(w)]
    for _ in range(10):
        w = adapt_weights(w, J, eta=0.8, h=0.01)
        assert w.sum() == pytest.approx(1.0)
        assert np.all(w >= 0.0)
        history.append(J(w))
    assert history[1] < history[0]
    assert history[-1] < history[0] - 0.9 * (history[0] - 1.0)  # most of the way to w*
    np.testing.assert_allclose(w, target, atol=0.05)


def test_weight_adaptation_descends_and_keeps_weights_non_negative():
    # A linear cost: weight on the most expensive term must shrink, and never below 0.
    cost = np.array([5.0, 1.0, 2.0])

    def J(w):
        return float(w @ cost)

    w = adapt_weights((0.05, 0.5, 0.45), J, eta=0.8)
    assert J(w) < J(np.array([0.05, 0.5, 0.45]))
    assert w[0] == pytest.approx(0.0)  # clipped at zero, then renormalised
    assert w.sum() == pytest.approx(1.0)
