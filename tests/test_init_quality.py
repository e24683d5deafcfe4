"""Initial populations of the four methods, their quality measures, and the scatter figure."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib import _pylab_helpers
from scipy.stats import qmc

from auvfleet.environment.build import build_environment
from auvfleet.planning.channels import problem_channels
from auvfleet.planning.init_quality import (
    MEASURES,
    METHODS,
    compare_initialisations,
    density_ratio,
    initial_populations,
    quality_measures,
)
from auvfleet.planning.optimizers import optimizer_parameters
from auvfleet.planning.optimizers.seeding import channel_seeded_population, injected_count
from auvfleet.planning.problem import problem_from_scenario
from auvfleet.planning.terrain_routes import route_knots
from auvfleet.scenario.load import parse_scenario
from auvfleet.viz.init_figures import plot_init_scatter

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

# A second cylinder below sonar-1 (60, 40, R 8) leaves a 30 − 8 − 5 = 17 m channel in the
# small scene: critical for its W_safe = 2·(5 + 3) = 16 m.
EXTRA_CYLINDER = """
[[cylinders]]
name = "sonar-2"
center = [60.0, 10.0]
radius = 5.0
height = 40.0
"""


@pytest.fixture(scope="module")
def scene(small_scenario_text):
    """The small test scene (frozen currents, built in well under a second) and its problem."""
    scenario = parse_scenario(small_scenario_text + EXTRA_CYLINDER).scenario
    env = build_environment(scenario)
    problem = problem_from_scenario(scenario, env)
    # What the lead adds to FleetPathProblem, where it is still missing.
    if not hasattr(problem, "seamounts"):
        problem.seamounts = tuple(scenario.seamounts)
    if not hasattr(problem, "density_max"):
        problem.density_max = scenario.density_max
    if not hasattr(problem, "density_ratio"):
        problem.density_ratio = float(np.clip(env.global_density / scenario.density_max, 0, 1))
    return scenario, env, problem


# --- measures on known inputs ----------------------------------------------------------------


def test_a_population_at_the_bounds_is_all_near_them():
    lo, hi = np.zeros(6), np.full(6, 10.0)
    rng = np.random.default_rng(0)
    X = np.where(rng.random((20, 6)) < 0.5, lo, hi)
    m = quality_measures(X, lo, hi)
    assert m["near_bound_particles"] == 1.0
    assert m["near_bound_coords"] == 1.0


def test_near_bound_counts_coordinates_and_particles_separately():
    lo, hi = np.zeros(3), np.full(3, 100.0)
    X = np.array([[50.0, 50.0, 50.0], [50.0, 4.0, 50.0], [96.0, 50.0, 99.0], [50.0, 6.0, 50.0]])
    m = quality_measures(X, lo, hi)
    assert m["near_bound_particles"] == pytest.approx(2 / 4)  # rows 1 and 2
    assert m["near_bound_coords"] == pytest.approx(3 / 12)  # 4, 96 and 99


def test_sobol_has_lower_discrepancy_than_a_cluster():
    # One AUV, one knot (x, y, z): cd_xy is the CD of the (x, y) points.
    lo, hi = np.array([0.0, 0.0, 0.0]), np.array([200.0, 200.0, 80.0])
    U = qmc.Sobol(3, scramble=True, seed=1).random(64)
    cluster = 0.45 + 0.1 * np.random.default_rng(1).random((64, 3))
    sobol = quality_measures(lo + U * (hi - lo), lo, hi)
    clustered = quality_measures(lo + cluster * (hi - lo), lo, hi)
    assert sobol["cd_xy"] < clustered["cd_xy"] / 10
    assert sobol["cd_full"] < clustered["cd_full"]
    assert sobol["cd_xy"] == pytest.approx(qmc.discrepancy(U[:, :2], method="CD"))


def test_nearest_neighbour_spread_of_a_lattice_and_of_duplicates():
    g = np.linspace(0.1, 0.9, 5)
    lattice = np.stack(np.meshgrid(g, g, [0.5]), axis=-1).reshape(-1, 3)
    m = quality_measures(lattice, np.zeros(3), np.ones(3))
    assert m["nn_mean"] == pytest.approx(0.2)
    assert m["nn_cv"] == pytest.approx(0.0, abs=1e-12)
    doubled = quality_measures(np.vstack([lattice, lattice[:5]]), np.zeros(3), np.ones(3))
    assert doubled["nn_cv"] > 0.3  # five duplicates have nearest-neighbour distance 0


def test_measures_have_their_keys_and_reject_bad_shapes():
    m = quality_measures(
        np.random.default_rng(0).random((10, 6)), np.zeros(6), np.ones(6), n_auvs=2
    )
    assert tuple(m) == MEASURES
    assert all(np.isfinite(v) for v in m.values())
    with pytest.raises(ValueError):
        quality_measures(np.zeros((4, 5)), np.zeros(6), np.ones(6))


# --- the four populations ----------------------------------------------------------------------


def test_initial_populations_draws_the_four_methods_in_the_box(scene):
    _, _, problem = scene
    pops = initial_populations(problem, 60, np.random.default_rng(4))
    assert tuple(pops) == METHODS
    for X in pops.values():
        assert X.shape == (60, problem.n_var)
        assert np.all((X >= problem.lower) & (X <= problem.upper))
    # Independent streams: one method alone is the same draw as with the others.
    alone = initial_populations(problem, 60, np.random.default_rng(4), methods=("cpb",))
    np.testing.assert_array_equal(alone["cpb"], pops["cpb"])
    with pytest.raises(ValueError):
        initial_populations(problem, 10, np.random.default_rng(0), methods=("sobol",))


def test_cpb_replaces_the_last_particles_by_vertices_and_channel_particles(scene):
    _, _, problem = scene
    ratio = density_ratio(problem)
    assert 0.0 < ratio <= 1.0
    n_b = injected_count(problem, 50, n_base=2, k_boundary=20.0)
    routed = problem.routed_share > 0.0  # terrain routes: a quarter of the swarm at least
    assert n_b == max(2 + round(20.0 * ratio), 2 + round(12.5) if routed else 0) and n_b > 2
    pops = initial_populations(problem, 50, np.random.default_rng(9), k_boundary=20.0)
    cpb, pre = pops["cpb"], pops["chebyshev+pre"]
    head = 50 - n_b
    # cpb is chebyshev+pre with its last rows replaced: the all-lower and all-upper
    # vertices, then particles routed through the critical channels.
    np.testing.assert_array_equal(cpb[:head], pre[:head])
    assert not np.allclose(cpb[head:], pre[head:])
    np.testing.assert_array_equal(cpb[head], problem.lower)
    np.testing.assert_array_equal(cpb[head + 1], problem.upper)
    ch = problem_channels(problem)
    knots = problem.knots(cpb[head + 2 :])  # (count, M, D, 3)
    through = np.min(ch.distance_to_critical(knots[..., :2]), axis=2) < 1e-6  # (count, M)
    # Every other particle keeps the channels for AUVs that have a terrain route too,
    # the others follow the route (FleetPathProblem.boundary_candidates); AUVs without
    # a route go through a channel in every particle.
    routed = np.array([r is not None for r in problem.terrain_routes.routes])
    assert np.all(through[:, ~routed])
    assert np.all(through[1::2, routed])
    for m in np.flatnonzero(routed):
        base = route_knots(
            problem.terrain_routes,
            problem.settings,
            int(m),
            knots.shape[2],
            float(problem.env.bounds[2, 1]),
        )
        # Jittered by at most a quarter cell across and 2 m in depth (before the
        # progress ordering, which keeps a route's knots in order).
        assert np.all(np.abs(knots[0::2, m, :, 2] - base[None, :, 2]) <= 2.0 + 1e-9)


def test_chebyshev_covers_the_bounds_more_than_uniform(scene):
    _, _, problem = scene
    rows = compare_initialisations(problem, 100, seeds=range(3))
    assert [r["method"] for r in rows] == list(METHODS)
    by = {r["method"]: r for r in rows}
    for r in rows:
        assert r["n_seeds"] == 3
        assert all(np.isfinite(r[k]) for k in MEASURES)
        assert r["time_ms"] > 0
    # Uniform: 10 % of the coordinates within 5 % of a bound. The Chebyshev map piles its
    # mass at ±1 (the arcsine law of integer orders puts 1 − (2/π)·arcsin(0.9) ≈ 29 %
    # there; fractional orders differ somewhat), at least twice as much.
    assert by["random"]["near_bound_coords"] == pytest.approx(0.10, abs=0.02)
    assert by["chebyshev"]["near_bound_coords"] > 0.2
    assert by["chebyshev+pre"]["near_bound_coords"] > 0.2
    # And uniform is the most uniform in (x, y).
    assert by["random"]["cd_xy"] < by["chebyshev"]["cd_xy"]


# --- the figure ----------------------------------------------------------------------------


def test_scatter_figure_writes_a_png_with_one_panel_per_method(scene, tmp_path):
    scenario, env, problem = scene
    pops = initial_populations(problem, 30, np.random.default_rng(0), k_boundary=20.0)
    n_b = injected_count(problem, 30, k_boundary=20.0)
    before = len(_pylab_helpers.Gcf.get_all_fig_managers())
    info = plot_init_scatter(
        env,
        scenario,
        pops,
        tmp_path / "out" / "init.png",
        channels=problem_channels(problem),
        injected={"cpb": range(30 - n_b, 30)},
    )
    assert info.path.read_bytes()[:8] == PNG_SIGNATURE
    assert not list(info.path.parent.glob("*.tmp"))
    assert len(_pylab_helpers.Gcf.get_all_fig_managers()) == before  # never pyplot
    assert info.n_panels == 4 and info.methods == METHODS
    assert all(t.startswith(m) for t, m in zip(info.panel_titles, METHODS, strict=True))
    assert all("CD(x, y)" in t for t in info.panel_titles)
    assert info.n_knots == (30 * problem.n_auvs * problem.model.n_knots,) * 4
    assert info.n_injected == (0, 0, 0, n_b)
    assert info.n_critical == problem_channels(problem).n_critical >= 1
    assert info.measures["cpb"] == pytest.approx(
        quality_measures(pops["cpb"], problem.lower, problem.upper, n_auvs=problem.n_auvs)
    )


def test_cpb_is_imopsos_own_initial_swarm_with_its_defaults(scene):
    # `auvfleet init-quality` measures what IMOPSO starts from: its parameters, not others.
    _, _, problem = scene
    imopso = optimizer_parameters("imopso")
    cpb = initial_populations(problem, 40, np.random.default_rng(3), methods=("cpb",))["cpb"]
    rng = np.random.default_rng(3).spawn(len(METHODS))[METHODS.index("chebyshev+pre")]
    own = channel_seeded_population(
        problem,
        40,
        problem.lower,
        problem.upper,
        rng,
        pre_iterations=imopso["pre_iterations"],
        n_base=imopso["n_base"],
        k_boundary=imopso["k_boundary"],
    )
    np.testing.assert_array_equal(cpb, own)
