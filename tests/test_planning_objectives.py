"""Path model and objectives (docs/model.md, §5.2 of the paper): hand-computed values on
small paths, and the fused kernels against the plain-numpy reference."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from auvfleet.environment.currents import Vortex, as_gridded
from auvfleet.environment.density import DensityField
from auvfleet.environment.dynamic import DynamicModel, DynamicObstacles
from auvfleet.environment.environment import Environment
from auvfleet.environment.frozen_current import FrozenLambOseenCurrent
from auvfleet.environment.obstacles import CuboidSolid, CylinderSolid, StaticObstacles
from auvfleet.environment.terrain import Terrain
from auvfleet.planning.objectives import (
    FleetSettings,
    evaluate_reference,
    topology_pairs,
    total_fitness,
)
from auvfleet.planning.problem import FleetPathProblem
from auvfleet.planning.spline import control_points, sample_paths, spline_basis

BOUNDS = np.array([[0.0, 200.0], [0.0, 100.0], [0.0, 60.0]])


def make_env(
    background=(0.0, 0.0),
    cylinders=(),
    vortices=(),
    seabed=0.0,
    *,
    cuboids=(),
    terrain=None,
    layers=None,
) -> Environment:
    """The test box: a flat seabed (or ``terrain``), solids, and a one-layer current of
    ``background`` (or ``layers``: [(z, background), ...])."""
    x = np.linspace(0, 200, 101)
    y = np.linspace(0, 100, 51)
    if terrain is None:
        terrain = Terrain(x, y, np.full((51, 101), seabed))
    obstacles = StaticObstacles(cylinders, cuboids)
    layers = layers or [(30.0, background)]
    current = FrozenLambOseenCurrent(
        layers_z=[z for z, _ in layers],
        backgrounds=[bg for _, bg in layers],
        vortices=list(vortices),
        nu=0.5,
        domain_x=(0.0, 200.0),
        domain_y=(0.0, 100.0),
        duration=1000.0,
        snapshot_dt=50.0,
        spacing=2.0,
    )
    dynamic = DynamicObstacles([], [], [], [], [], DynamicModel(), terrain.floor_height, BOUNDS)
    density = DensityField.from_occupancy(
        BOUNDS,
        5.0,
        lambda p: (p[..., 2] < terrain.floor_height(p[..., :2])) | (obstacles.clearance(p) < 0),
        10.0,
    )
    return Environment(BOUNDS, terrain, obstacles, dynamic, current, density, seed=0)


def settings(n_auvs=1, speed=1.5, d_safe=5.0, d_com=50.0, **kw) -> FleetSettings:
    starts = np.zeros((n_auvs, 3))
    return FleetSettings(
        starts=starts,
        goals=starts,
        speeds=np.full(n_auvs, speed),
        altitude_min=np.full(n_auvs, 3.0),
        altitude_max=np.full(n_auvs, 40.0),
        arrival_targets=np.full(n_auvs, np.nan),
        d_safe=d_safe,
        d_com=d_com,
        pairs=topology_pairs(n_auvs, "all"),
        **kw,
    )


def line(p0, p1, n=101) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n)[:, None]
    return (1 - s) * np.asarray(p0, float) + s * np.asarray(p1, float)


def both(env, paths, s):
    """Terms from the fused kernels and from the reference."""
    problem = FleetPathProblem(env, s, n_knots=1, n_samples=paths.shape[2])
    fused, _ = problem.terms_of_paths(paths)
    return fused, evaluate_reference(paths, env, s)


# --- the spline ---------------------------------------------------------------------------


@pytest.mark.parametrize("n_knots", [1, 3, 10])
def test_basis_reproduces_scipy_cubic_spline(n_knots):
    rng = np.random.default_rng(n_knots)
    ctrl = rng.uniform(0, 100, size=(n_knots + 2, 3))
    u = np.linspace(0, 1, 200)
    expected = CubicSpline(np.linspace(0, 1, n_knots + 2), ctrl)(u)
    np.testing.assert_allclose(spline_basis(n_knots, 200) @ ctrl, expected, atol=1e-10)
    d_expected = CubicSpline(np.linspace(0, 1, n_knots + 2), ctrl)(u, 1)
    np.testing.assert_allclose(
        spline_basis(n_knots, 200, derivative=1) @ ctrl, d_expected, atol=1e-8
    )


def test_swarm_paths_are_one_product_and_pass_through_knots():
    rng = np.random.default_rng(0)
    starts, goals = rng.uniform(0, 50, (3, 3)), rng.uniform(50, 100, (3, 3))
    knots = rng.uniform(0, 100, size=(7, 3, 4, 3))  # (P, M, D, 3)
    ctrl = control_points(knots, starts, goals)
    assert ctrl.shape == (7, 3, 6, 3)
    # With S = 5·(D+1)+1 samples, every 5th sample is a control point.
    paths = sample_paths(ctrl, spline_basis(4, 26))
    np.testing.assert_allclose(paths[:, :, ::5], ctrl, atol=1e-10)
    for p in (0, 6):
        for m in range(3):
            spline = CubicSpline(np.linspace(0, 1, 6), ctrl[p, m])
            np.testing.assert_allclose(paths[p, m], spline(np.linspace(0, 1, 26)), atol=1e-10)


def test_problem_decoding_matches_numpy_product():
    env = make_env()
    s = settings(n_auvs=2)
    problem = FleetPathProblem(env, s, n_knots=4, n_samples=50)
    X = np.random.default_rng(1).uniform(problem.lower, problem.upper, (5, problem.n_var))
    np.testing.assert_allclose(
        problem.paths(X),
        sample_paths(problem.control_points(X), spline_basis(4, 50)),
        atol=1e-10,
    )
    assert problem.n_var == 2 * 4 * 3


# --- hand-computed terms ---------------------------------------------------------------------


def test_straight_path_in_following_current():
    c, V = 0.5, 1.5
    env = make_env(background=(c, 0.0))
    paths = line([10, 50, 30], [110, 50, 30])[None, None]
    s = settings(speed=V, energy_alpha=0.02, energy_beta=1.0, energy_gamma=0.1)
    for terms in both(env, paths, s):
        T = 100.0 / (V + c)
        assert terms.length[0, 0] == pytest.approx(100.0)
        assert terms.arrival_time[0, 0] == pytest.approx(T)
        assert terms.smoothness[0, 0] == pytest.approx(0.0, abs=1e-6)
        # Ground speed V + c, no acceleration, speed through the water V.
        assert terms.energy[0, 0] == pytest.approx((0.02 * (V + c) ** 2 + 0.1 * V) * T)
        assert terms.violations[0, 0] == 0 and terms.threat[0, 0] == 0.0


def test_cross_current_ground_speed():
    c, V = 0.9, 1.5
    env = make_env(background=(0.0, c))
    paths = line([10, 50, 30], [110, 50, 30])[None, None]
    for terms in both(env, paths, settings(speed=V)):
        assert terms.arrival_time[0, 0] == pytest.approx(100.0 / np.sqrt(V**2 - c**2))


def test_head_current_stronger_than_the_auv_is_infeasible():
    env = make_env(background=(-2.0, 0.0))
    paths = line([10, 50, 30], [110, 50, 30], n=51)[None, None]
    for terms in both(env, paths, settings(speed=1.5)):
        assert terms.violations[0, 0] == 50  # every segment


def test_turning_angle_of_a_corner():
    env = make_env()
    path = np.concatenate(
        [line([10, 10, 30], [60, 10, 30], 51), line([60, 10, 30], [60, 60, 30], 51)[1:]]
    )
    for terms in both(env, path[None, None], settings()):
        assert terms.smoothness[0, 0] == pytest.approx(np.pi / 2)
        assert terms.length[0, 0] == pytest.approx(100.0)


def test_threat_and_violations_near_and_inside_a_cylinder():
    cyl = CylinderSolid("c", (100.0, 50.0), 10.0, 50.0)
    env = make_env(cylinders=[cyl])
    # Passing 1.5 m from the side: φ = ((3 − 1.5) / 3)² at the closest sample only.
    grazing = line([100 - 20, 38.5, 30], [100 + 20, 38.5, 30], 41)  # closest at x = 100
    through = line([80, 50, 30], [120, 50, 30], 41)  # 19 samples strictly inside
    paths = np.stack([grazing, through])[:, None]
    for terms in both(env, paths, settings()):
        assert terms.min_clearance[0, 0] == pytest.approx(1.5)
        dists = np.hypot(grazing[:, 0] - 100, grazing[:, 1] - 50) - 10
        assert terms.threat[0, 0] == pytest.approx((np.clip((3 - dists) / 3, 0, 1) ** 2).sum())
        assert terms.violations[0, 0] == 0
        assert terms.violations[1, 0] == 19
        inside = 10 - np.abs(through[:, 0] - 100)
        assert terms.violation_depth[1, 0] == pytest.approx(inside[inside > 0].sum())
        assert terms.min_clearance[1, 0] == pytest.approx(-10.0)


def test_altitude_band_and_seabed():
    env = make_env(seabed=10.0)
    low = line([10, 50, 11.5], [60, 50, 11.5], 11)  # altitude 1.5 < Δh_min = 3
    high = line([10, 50, 52.0], [60, 50, 52.0], 11)  # altitude 42, 2 m above the band
    buried = line([10, 50, 9.0], [60, 50, 9.0], 11)  # 1 m below the seabed
    paths = np.stack([low, high, buried])[:, None]
    for terms in both(env, paths, settings()):
        assert terms.threat[0, 0] == pytest.approx(11 * (1.5 / 3) ** 2)
        assert terms.threat[1, 0] == pytest.approx(11 * (2.0 / 3) ** 2)
        assert terms.violations[2, 0] == 11 and terms.violation_depth[2, 0] == pytest.approx(11)
        assert terms.min_altitude[2, 0] == pytest.approx(-1.0)


def test_an_altitude_band_whose_lower_edge_is_the_seabed_has_no_division_by_zero():
    # altitude = [0, 40] is a valid band: its threat band has no width. A path touching the
    # seabed exactly, then running above it, then dipping below: threat 1 for every sample
    # below the seabed, 0 at and above it — finite, in the kernel and the reference.
    env = make_env(seabed=10.0)
    z = np.concatenate([np.full(20, 10.0), np.full(60, 25.0), np.full(21, 9.0)])
    paths = np.stack([np.linspace(10, 110, 101), np.full(101, 50.0), z], axis=1)[None, None]
    s = dataclasses.replace(settings(), altitude_min=np.array([0.0]))
    for terms in both(env, paths, s):
        assert terms.threat[0, 0] == pytest.approx(21.0)


def test_outside_the_box_is_a_violation():
    env = make_env()
    paths = line([10, 50, 30], [10, 50, 70], 41)[None, None]  # climbs through the surface
    for terms in both(env, paths, settings()):
        above = np.linspace(30, 70, 41) - 60
        assert terms.violations[0, 0] == (above > 0).sum()
        assert terms.violation_depth[0, 0] == pytest.approx(above[above > 0].sum())


def test_separation_and_communication_at_equal_times():
    env = make_env()
    a = line([10, 50, 30], [110, 50, 30])
    b = line([10, 53, 30], [110, 53, 30])  # 3 m beside a, same speed: 3 m apart throughout
    paths = np.stack([a, b])[None]
    s = settings(n_auvs=2, d_safe=5.0, d_com=2.0, time_samples=50)
    for terms in both(env, paths, s):
        assert terms.min_separation[0] == pytest.approx(3.0)
        assert terms.separation[0] == pytest.approx(50 * (2.0 / 5.0) ** 2)
        # Closer than d_safe is also a hard violation: 50 grid points, 2 m short each.
        assert terms.separation_violations[0] == 50
        assert terms.separation_shortfall[0] == pytest.approx(100.0)
        # 1 m beyond d_com at every grid time: the mean over the grid.
        assert terms.communication[0] == pytest.approx(1.0)


def test_communication_charges_only_divergence_beyond_the_straight_lines():
    env = make_env()
    # Two AUVs whose straight lines part to 40 m apart; d_com = 10 m. Flying their
    # straight lines costs nothing; swinging b 20 m farther out costs the excess only.
    a = line([10, 50, 30], [110, 50, 30])
    b = line([10, 50, 30], [110, 90, 30])
    s = settings(n_auvs=2, d_safe=1.0, d_com=10.0, time_samples=400)
    s = dataclasses.replace(s, starts=np.stack([a[0], b[0]]), goals=np.stack([a[-1], b[-1]]))
    for terms in both(env, np.stack([a, b])[None], s):
        assert terms.communication[0] == pytest.approx(0.0, abs=0.05)
    bulge = b.copy()
    bulge[:, 1] += 20.0 * np.sin(np.linspace(0.0, np.pi, b.shape[0]))
    for terms in both(env, np.stack([a, bulge])[None], s):
        # The time mean of the bulge beyond the straight-line separation: positive, and
        # well under its 20 m peak (the shapes differ in time along the path).
        assert 3.0 < terms.communication[0] < 20.0


def test_separation_compares_equal_times_not_equal_indices():
    env = make_env()
    # Two AUVs pass the same point (60, 50) but 20 s apart: never close in time.
    a = line([10, 50, 30], [110, 50, 30])
    b = line([60, 0, 30], [60, 100, 30])
    slow = settings(n_auvs=2, time_samples=400)
    s = FleetSettings(**{**slow.__dict__, "speeds": np.array([1.0, 1.0])})
    # b reaches the crossing at t = 50 s; a at t = 50 s too — so they meet: check it.
    for terms in both(env, np.stack([a, b])[None], s):
        assert terms.min_separation[0] < 1.0
    # Shift b's start so it reaches the crossing 20 s later: 20 m apart at least ~14 m.
    b_late = line([60, -20, 30], [60, 100, 30])
    for terms in both(env, np.stack([a, b_late])[None], s):
        assert terms.min_separation[0] == pytest.approx(20 / np.sqrt(2), rel=0.02)


def test_total_fitness_weighting_and_dynamic_penalty():
    env = make_env(cylinders=[CylinderSolid("c", (100.0, 50.0), 10.0, 50.0)])
    paths = line([80, 50, 30], [120, 50, 30], 41)[None, None]
    s = settings(mu_violation=100.0)
    terms, _ = both(env, paths, s)
    base = terms.length + terms.energy + terms.smoothness + 100 * terms.threat
    hard = terms.violations + terms.violation_depth
    early = total_fitness(terms, s, progress=0.0)
    late = total_fitness(terms, s, progress=1.0)
    assert early[0] == pytest.approx(base[0, 0] + 100 * hard[0, 0])
    assert late[0] == pytest.approx(base[0, 0] + 1000 * hard[0, 0])


def test_fused_matches_reference_on_random_swarms():
    env = make_env(
        background=(0.2, 0.1),
        cylinders=[CylinderSolid("c", (100.0, 50.0), 10.0, 50.0)],
        vortices=[Vortex((60.0, 40.0), 40.0, 15.0)],
        seabed=5.0,
    )
    s = FleetSettings(
        **{
            **settings(n_auvs=3).__dict__,
            "starts": np.array([[5, 5, 30], [5, 20, 30], [5, 35, 30.0]]),
            "goals": np.array([[195, 95, 30], [195, 80, 30], [195, 65, 30.0]]),
        }
    )
    # The kernels read the current on its snapshot grid; give the reference the same field.
    env.current_field = as_gridded(env.current_field)
    problem = FleetPathProblem(env, s, n_knots=5, n_samples=80)
    X = np.random.default_rng(3).uniform(problem.lower, problem.upper, (20, problem.n_var))
    paths = problem.paths(X)
    fused, _ = problem.terms_of_paths(paths)
    ref = evaluate_reference(paths, env, s)
    assert ref.violations.sum() > 0 and ref.separation.sum() > 0  # the swarm tests every term
    for name, value in fused.as_dict().items():
        np.testing.assert_allclose(value, getattr(ref, name), rtol=1e-9, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(problem.evaluate(X), total_fitness(ref, s), rtol=1e-9)


GAPS = (0.3, 2.9, 3.0, 3.0 + 1e-13, 3.1, 8.0)


def _solid_neighbourhood():
    """Paths passing a cylinder and a cuboid at the gaps of ``GAPS``, around the search's
    clearance bound max(δ_min, clearance margin) = 3 m: beside both (y), over both tops
    (z), by the cylinder's side alone (x); and one far from both."""
    cyl = CylinderSolid("c", (60.0, 50.0), 10.0, 20.0)
    cub = CuboidSolid("k", (120.0, 40.0), (20.0, 20.0), 20.0)
    env = make_env(cylinders=[cyl], cuboids=[cub])
    paths = []
    for gap in GAPS:
        paths.append(line([0, 40 - gap, 10], [200, 40 - gap, 10], 201))
        paths.append(line([0, 50, 20 + gap], [200, 50, 20 + gap], 201))
        paths.append(line([50 - gap, 0, 10], [50 - gap, 100, 10], 201))
    paths.append(line([0, 95, 10], [200, 95, 10], 201))
    problem = FleetPathProblem(env, settings(clearance_margin=0.5), n_knots=1, n_samples=201)
    return problem, np.stack(paths)[:, None]


def test_the_searchs_capped_clearance_leaves_every_term_of_j_as_it_is():
    """The optimizers score with ``exact_clearance=False``: a solid farther than δ_min and the
    clearance margin is passed over on a bound of its distance. Every term is the same to
    the bit, and the least clearance is the exact one up to that bound, the bound beyond."""
    problem, paths = _solid_neighbourhood()
    exact, t_exact = problem.terms_of_paths(paths)
    capped, t_capped = problem.terms_of_paths(paths, exact_clearance=False)
    s = problem.settings
    bound = max(s.delta_min, s.clearance_margin)
    assert bound == 3.0 and s.clearance_margin == 0.5
    for name, value in exact.as_dict().items():
        if name != "min_clearance":
            np.testing.assert_array_equal(getattr(capped, name), value, err_msg=name)
    np.testing.assert_array_equal(t_capped, t_exact)
    np.testing.assert_array_equal(capped.min_clearance, np.minimum(exact.min_clearance, bound))
    # The exact clearances are the gaps (and 35 m from the far lane); the capped ones
    # stop at the bound.
    gaps = np.repeat(GAPS, 3)
    np.testing.assert_allclose(exact.min_clearance[:-1, 0], gaps, atol=1e-9)
    assert exact.min_clearance[-1, 0] == pytest.approx(35.0)
    assert capped.min_clearance[-1, 0] == 3.0
    # Inside the band a solid still counts: a threat up to 3 m, a violation 0.3 m from it
    # (inside the 0.5 m clearance margin).
    threat = exact.threat[:, 0]
    assert (threat[:6] > 0).all() and (threat[6:12] < 1e-20).all() and (threat[12:] == 0).all()
    # (Each lane ends on the box's faces: the far lane's violations are those.)
    ends = exact.violations[-1, 0]
    assert (exact.violations[:3, 0] > ends).all() and (exact.violations[3:, 0] == ends).all()


def test_the_optimizers_score_j_of_the_exact_terms():
    """``evaluate`` (what the optimizers call) is J of the exact terms, bit for bit."""
    problem, paths = _solid_neighbourhood()
    s = FleetSettings(
        **{
            **settings(clearance_margin=0.5).__dict__,
            "starts": paths[:1, 0, 0],
            "goals": paths[:1, 0, -1],
        }
    )
    problem = FleetPathProblem(problem.env, s, n_knots=3, n_samples=120)
    X = np.random.default_rng(1).uniform(problem.lower, problem.upper, (30, problem.n_var))
    exact, _ = problem.terms(X)
    assert (exact.min_clearance < 3.0).any() and (exact.min_clearance > 3.0).any()
    np.testing.assert_array_equal(problem.evaluate(X), total_fitness(exact, s))


def test_reused_samples_leave_earlier_terms_and_paths_as_they_were():
    """``terms`` samples into a scratch array reused from call to call: the terms, times
    and paths handed out before must not change when the next population is scored, and a
    population scores the same whatever was scored before it."""
    env = make_env(background=(0.2, 0.1), cylinders=[CylinderSolid("c", (100.0, 50.0), 10.0, 50.0)])
    s = FleetSettings(
        **{
            **settings(n_auvs=2).__dict__,
            "starts": np.array([[5, 5, 30], [5, 60, 30.0]]),
            "goals": np.array([[195, 95, 30], [195, 40, 30.0]]),
        }
    )
    problem = FleetPathProblem(env, s, n_knots=4, n_samples=60)
    rng = np.random.default_rng(5)
    X1, X2 = (rng.uniform(problem.lower, problem.upper, (12, problem.n_var)) for _ in range(2))
    terms1, t1 = problem.terms(X1)
    kept = {k: v.copy() for k, v in terms1.as_dict().items()}
    t1_kept, paths1 = t1.copy(), problem.paths(X1)
    paths1_kept = paths1.copy()
    terms2, _ = problem.terms(X2)
    for name, value in terms1.as_dict().items():
        np.testing.assert_array_equal(value, kept[name], err_msg=name)
    np.testing.assert_array_equal(t1, t1_kept)
    np.testing.assert_array_equal(paths1, paths1_kept)
    assert not np.array_equal(terms2.length, terms1.length)
    again, _ = problem.terms(X1)
    for name, value in again.as_dict().items():
        np.testing.assert_array_equal(value, kept[name], err_msg=name)
    # The scratch of a larger population is a new array, and the problem still pickles.
    big, _ = problem.terms(np.concatenate([X1, X2]))
    np.testing.assert_array_equal(big.length[:12], kept["length"])
    np.testing.assert_array_equal(
        pickle.loads(pickle.dumps(problem)).terms(X1)[0].length, kept["length"]
    )


def test_fused_matches_reference_on_a_sloping_seabed_with_a_cuboid_and_two_current_layers():
    # The seabed slopes in x and y on a grid whose origin is not 0 and whose cells are not
    # square; a cuboid stands beside the cylinder; the current has two layers that differ,
    # and the AUVs climb through them: the kernel's terrain lookup, the cuboid's clearance
    # and the current's depth at each segment's midpoint, as the reference has them.
    x = np.linspace(-10.0, 210.0, 56)  # 4 m cells
    y = np.linspace(-5.0, 105.0, 23)  # 5 m cells
    gx, gy = np.meshgrid(x, y)
    env = make_env(
        cylinders=[CylinderSolid("c", (100.0, 50.0), 10.0, 50.0)],
        cuboids=[CuboidSolid("k", (40.0, 55.0), (20.0, 15.0), 40.0)],
        terrain=Terrain(x, y, 2.0 + 0.03 * gx + 0.05 * gy),
        layers=[(15.0, (0.3, 0.0)), (45.0, (-0.1, 0.25))],
    )
    env.current_field = as_gridded(env.current_field)
    s = FleetSettings(
        **{
            **settings(n_auvs=3).__dict__,
            "starts": np.array([[5, 5, 20], [5, 20, 25], [5, 35, 30.0]]),
            "goals": np.array([[195, 95, 45], [195, 80, 40], [195, 65, 50.0]]),
        }
    )
    problem = FleetPathProblem(env, s, n_knots=5, n_samples=80)
    X = np.random.default_rng(11).uniform(problem.lower, problem.upper, (16, problem.n_var))
    paths = problem.paths(X)
    fused, _ = problem.terms_of_paths(paths)
    ref = evaluate_reference(paths, env, s)
    assert np.isfinite(ref.energy).all() and ref.violations.sum() > 0
    for name, value in fused.as_dict().items():
        np.testing.assert_allclose(value, getattr(ref, name), rtol=1e-9, atol=1e-9, err_msg=name)


def _swarm_with_the_envelope(turn_radius, climb_limit):
    """A random swarm of 3 AUVs in the cylinder scene, and its problem with the given
    vehicle limits (None: unchecked)."""
    env = make_env(cylinders=[CylinderSolid("c", (100.0, 50.0), 10.0, 50.0)], seabed=5.0)
    s = FleetSettings(
        **{
            **settings(n_auvs=3).__dict__,
            "starts": np.array([[5, 5, 30], [5, 20, 30], [5, 35, 30.0]]),
            "goals": np.array([[195, 95, 30], [195, 80, 30], [195, 65, 30.0]]),
            "turn_radius": turn_radius,
            "climb_limit": climb_limit,
        }
    )
    problem = FleetPathProblem(env, s, n_knots=5, n_samples=80)
    X = np.random.default_rng(5).uniform(problem.lower, problem.upper, (12, problem.n_var))
    return env, s, problem, X


LIMITS = {
    "turn": (np.array([15.0, 25.0, 40.0]), None),
    "climb": (None, np.array([0.15, 0.3, 0.5])),
    "both": (np.array([15.0, 25.0, 40.0]), np.array([0.15, 0.3, 0.5])),
}


@pytest.mark.parametrize("limits", list(LIMITS))
def test_the_envelope_on_the_samples_polygon_matches_the_reference(limits):
    # Without control points the kernel judges the turn through three samples and the
    # climb of each segment, as the reference does.
    env, s, problem, X = _swarm_with_the_envelope(*LIMITS[limits])
    paths = problem.paths(X)
    fused, _ = problem.terms_of_paths(paths)
    ref = evaluate_reference(paths, env, s)
    unchecked, _ = _swarm_with_the_envelope(None, None)[2].terms_of_paths(paths)
    assert np.all(fused.violations > unchecked.violations)  # every plan breaks a limit
    for name in ("violations", "violation_depth"):
        np.testing.assert_allclose(
            getattr(fused, name), getattr(ref, name), rtol=1e-9, atol=1e-9, err_msg=name
        )


@pytest.mark.parametrize("limits", list(LIMITS))
def test_the_envelope_on_the_spline_matches_the_validators_radius_and_climb(limits):
    # With control points the kernel judges the spline's own derivatives at the samples:
    # what it adds to the violations and their depth is what the validator's turn_radius
    # and climb_ratio (scipy's spline, another code) give at the samples' parameters.
    from auvfleet.validation import path_spline
    from auvfleet.validation.envelope import climb_ratio, turn_radius

    _, s, problem, X = _swarm_with_the_envelope(*LIMITS[limits])
    with_limits, _ = problem.terms(X)
    without, _ = _swarm_with_the_envelope(None, None)[2].terms(X)
    ctrl = problem.control_points(X)
    _, piece, local = problem.model.pieces
    u = piece / (ctrl.shape[2] - 1) + local
    du = 1.0 / (u.size - 1)
    for p in range(X.shape[0]):
        for m in range(3):
            spline = path_spline(ctrl[p, m])
            radius, climb = turn_radius(spline, u), climb_ratio(spline, u)
            tight = radius < s.turn_floor[m]
            steep = climb > s.climb_ceiling[m]
            speed = np.linalg.norm(spline(u, 1), axis=1)
            depth = (s.turn_floor[m] - radius[tight]).sum() + (
                (np.abs(spline(u, 1)[:, 2]) - s.climb_ceiling[m] * speed)[steep].sum() * du
            )
            added = with_limits.violations[p, m] - without.violations[p, m]
            assert added == tight.sum() + steep.sum()
            assert with_limits.violation_depth[p, m] - without.violation_depth[
                p, m
            ] == pytest.approx(depth, rel=1e-9, abs=1e-9)


def test_communication_either_side_of_d_com_matches_the_reference():
    # Five AUVs abreast, 9 m apart, wandering across and along: pairs pass in and out of
    # d_com = 20 m and of their straight-line separation, so the kernel settles some pairs
    # by the squared test and measures the others. It must charge what the reference
    # does, pair by pair; the margins are non-zero so that every hard term is in play.
    env = make_env()
    ys = 10.0 + 9.0 * np.arange(5)
    starts = np.stack([np.full(5, 10.0), ys, np.full(5, 30.0)], axis=1)
    goals = np.stack([np.full(5, 190.0), ys[::-1] + 10.0, np.full(5, 30.0)], axis=1)
    s = dataclasses.replace(
        settings(n_auvs=5, d_safe=4.0, d_com=20.0, time_samples=120),
        starts=starts,
        goals=goals,
        separation_margin=1.5,
        clearance_margin=0.5,
        altitude_margin=0.25,
    )
    u = np.linspace(0.0, 1.0, 150)[:, None]
    wiggle = np.random.default_rng(7).uniform(-8.0, 8.0, (5, 1))
    paths = (1 - u) * starts[:, None] + u * goals[:, None]
    paths[..., 1] += wiggle * np.sin(3.0 * np.pi * u[:, 0])
    fused, ref = both(env, paths[None], s)
    assert 0.0 < ref.communication[0] and ref.separation_violations[0] > 0
    for name in ("communication", "separation", "min_separation", "separation_violations"):
        np.testing.assert_allclose(
            getattr(fused, name), getattr(ref, name), rtol=1e-12, atol=1e-12, err_msg=name
        )


def test_knots_decode_in_order_of_progress():
    env = make_env()
    s = FleetSettings(
        **{
            **settings(n_auvs=2).__dict__,
            "starts": np.array([[5, 5, 30], [5, 90, 30.0]]),
            "goals": np.array([[195, 95, 30], [195, 10, 30.0]]),
        }
    )
    X = np.random.default_rng(4).uniform(0, 60, (6, 2 * 5 * 3))
    progress = FleetPathProblem(env, s, n_knots=5, n_samples=30)
    index = FleetPathProblem(env, s, n_knots=5, n_samples=30, knot_order="index")
    k = progress.knots(X)
    direction = s.goals - s.starts
    proj = np.einsum("pmdk,mk->pmd", k, direction)
    assert np.all(np.diff(proj, axis=-1) >= 0)
    # The same knots, only reordered; "index" keeps the stored order.
    np.testing.assert_array_equal(index.knots(X), X.reshape(6, 2, 5, 3))
    np.testing.assert_array_equal(np.sort(k, axis=2), np.sort(index.knots(X), axis=2))


def test_a_pass_between_grid_times_is_seen():
    env = make_env()
    # Crossing at (60, 50) at t = 50 s; with 4 grid times (0, 33, 67, 100 s) no grid time
    # is near the crossing, but the closest approach between grid times is.
    a = line([10, 50, 30], [110, 50, 30])
    b = line([60, 0, 30], [60, 100, 30])
    s0 = settings(n_auvs=2, time_samples=4)
    s = FleetSettings(**{**s0.__dict__, "speeds": np.array([1.0, 1.0])})
    for terms in both(env, np.stack([a, b])[None], s):
        assert terms.min_separation[0] < 0.5
        assert terms.separation_violations[0] >= 1


def _head_on_through_the_origin(axis: int) -> tuple[np.ndarray, np.ndarray]:
    """Two AUVs head-on along ``axis``, 2 m apart across, from 20 m either side of the
    origin: 40 m apart at the start and the end, 2 m halfway."""
    along = np.zeros(3)
    along[axis] = 20.0
    across = np.zeros(3)
    across[(axis + 1) % 3] = 2.0
    return line(-along, along), line(along + across, -along + across)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_a_pass_between_grid_times_is_seen_in_a_frame_centred_on_it(axis):
    # Head-on along each axis in turn, 2 m apart across, through the origin of the frame
    # (a geo scenario's local frame is centred on its site) halfway between the only two
    # grid times: 40 m apart at both. How close a pair can have come in between is bounded
    # by each AUV's step between the grid times, 40 m — whatever the coordinates' signs,
    # and a vertical step counts as much as a horizontal one.
    env = make_env()
    a, b = _head_on_through_the_origin(axis)
    s = settings(n_auvs=2, time_samples=2)
    for terms in both(env, np.stack([a, b])[None], s):
        assert terms.min_separation[0] == pytest.approx(2.0, abs=1e-9)
        assert terms.separation_violations[0] == 1  # at the second grid time's step


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_a_pass_between_grid_times_is_seen_beside_a_closer_pair_holding_still(axis):
    # As above, with two more AUVs holding still 10 m apart far from the pass: the least
    # separation at the first grid time is then 10 m, not the passing pair's 40 m, so only
    # the bound on the passing AUVs' steps keeps the kernel from skipping their pair.
    env = make_env()
    a, b = _head_on_through_the_origin(axis)
    aside = np.zeros(3)
    aside[(axis + 2) % 3] = 50.0
    c = line(aside, aside)
    d = line(1.2 * aside, 1.2 * aside)
    s = settings(n_auvs=4, time_samples=2)
    for terms in both(env, np.stack([a, b, c, d])[None], s):
        assert terms.min_separation[0] == pytest.approx(2.0, abs=1e-9)


def test_a_pair_exactly_d_safe_plus_the_margin_apart_is_not_a_violation():
    env = make_env()
    # Holding still (so that no interpolation rounds their positions), d_safe 5 m + the
    # margin 1.5 m apart: exactly at the bound, which is not closer than it.
    a = np.tile([10.0, 50.0, 30.0], (101, 1))
    b = np.tile([10.0, 56.5, 30.0], (101, 1))
    s = dataclasses.replace(settings(n_auvs=2, time_samples=50), separation_margin=1.5)
    for terms in both(env, np.stack([a, b])[None], s):
        assert terms.min_separation[0] == 6.5
        assert terms.separation_violations[0] == 0 and terms.separation_shortfall[0] == 0.0


def test_a_hop_shorter_than_a_second_is_timed_on_its_own_duration():
    # Two AUVs part from 0.5 m to 2.1 m apart in 0.67 s (1 m at 1.5 m/s), d_com = 0.5 m:
    # the common time grid spans their 0.67 s, and the kernel charges what the reference
    # does.
    env = make_env()
    a = line([10, 50, 30], [11, 50, 30])
    b = line([10, 50.5, 30], [9, 50.5, 30])
    s = settings(n_auvs=2, d_safe=0.1, d_com=0.5, time_samples=20)
    fused, ref = both(env, np.stack([a, b])[None], s)
    assert ref.communication[0] > 0.5
    np.testing.assert_allclose(fused.communication, ref.communication, rtol=1e-12)


def test_a_one_point_time_grid_measures_the_fleet_at_the_start():
    env = make_env()
    a = line([10, 50, 30], [110, 50, 30])
    b = line([10, 53, 30], [60, 90, 30])  # 3 m beside a at t = 0, then away
    s = settings(n_auvs=2, time_samples=1)
    for terms in both(env, np.stack([a, b])[None], s):
        assert terms.min_separation[0] == pytest.approx(3.0)
        assert terms.separation_violations[0] == 1


def test_communication_accepts_a_vertical_straight_line_separation():
    # Straight lines 30 m apart in depth only, d_com = 10 m: flying them costs nothing;
    # 10 m more apart in depth costs 10 m at every grid time.
    env = make_env()
    a = line([10, 50, 10], [110, 50, 10])
    b = line([10, 50, 40], [110, 50, 40])
    s = dataclasses.replace(
        settings(n_auvs=2, d_safe=1.0, d_com=10.0, time_samples=20),
        starts=np.stack([a[0], b[0]]),
        goals=np.stack([a[-1], b[-1]]),
    )
    for terms in both(env, np.stack([a, b])[None], s):
        assert terms.communication[0] == 0.0
    deeper = a - np.array([0.0, 0.0, 10.0])
    for terms in both(env, np.stack([deeper, b])[None], s):
        assert terms.communication[0] == pytest.approx(10.0)


def test_communication_below_a_metre_of_d_com():
    # d_com = 0.5 m (a tether, say), two AUVs 0.8 m apart on the same straight line: 0.3 m
    # beyond d_com at every grid time.
    env = make_env()
    a = line([10, 50, 30], [110, 50, 30])
    b = a + np.array([0.0, 0.8, 0.0])
    s = settings(n_auvs=2, d_safe=0.1, d_com=0.5, time_samples=20)
    for terms in both(env, np.stack([a, b])[None], s):
        assert terms.communication[0] == pytest.approx(0.3)


def test_only_the_topologys_pairs_pay_for_communication():
    # A chain 0 – 1 – 2: AUVs 0 and 2 are 60 m apart, beyond d_com = 40 m, but are not a
    # pair of the topology; 0 – 1 and 1 – 2 are 30 m apart, within it. Nothing is charged.
    env = make_env()
    paths = np.stack([line([10, y, 30], [110, y, 30]) for y in (20.0, 50.0, 80.0)])
    s = dataclasses.replace(
        settings(n_auvs=3, d_safe=1.0, d_com=40.0, time_samples=20),
        pairs=topology_pairs(3, "chain"),
    )
    for terms in both(env, paths[None], s):
        assert terms.communication[0] == 0.0
    everyone = settings(n_auvs=3, d_safe=1.0, d_com=40.0, time_samples=20)
    for terms in both(env, paths[None], everyone):
        assert terms.communication[0] == pytest.approx(20.0)


def test_smoothing_candidates_move_a_few_knots_of_one_auv_towards_their_neighbours():
    env = make_env()
    s = FleetSettings(
        **{
            **settings(n_auvs=2).__dict__,
            "starts": np.array([[5, 5, 30], [5, 90, 30.0]]),
            "goals": np.array([[195, 95, 30], [195, 10, 30.0]]),
        }
    )
    problem = FleetPathProblem(env, s, n_knots=6, n_samples=30)
    x = np.random.default_rng(4).uniform(10, 50, problem.n_var)
    before = problem.knots(x[None])[0]
    candidates = problem.smoothed_candidates(x, 40, np.random.default_rng(1))
    again = problem.smoothed_candidates(x, 40, np.random.default_rng(1))
    np.testing.assert_array_equal(candidates, again)  # seeded
    lengths = np.linalg.norm(np.diff(problem.paths(x[None])[0], axis=1), axis=-1).sum(-1)
    for cand in candidates:
        after = problem.knots(cand[None])[0]
        moved = np.any(after != before, axis=-1)  # (M, D)
        auvs = np.flatnonzero(moved.any(axis=1))
        assert auvs.size == 1  # one AUV; the other one's path is the same
        m = auvs[0]
        knots = np.flatnonzero(moved[m])
        assert knots.max() - knots.min() < 3  # a window of three consecutive knots
        line = np.vstack([s.starts[m], before[m], s.goals[m]])
        middle = 0.5 * (line[knots] + line[knots + 2])
        share = (after[m, knots] - before[m, knots]) / (middle - before[m, knots])
        np.testing.assert_allclose(share, share.flat[0])  # the same share of the way
        assert 0.0 <= share.flat[0] < 1.0
    # Towards the midpoints, i.e. straighter: most candidates shorten the moved path.
    new = np.linalg.norm(np.diff(problem.paths(candidates), axis=2), axis=-1).sum(-1)
    assert np.mean(new.sum(-1) < lengths.sum()) > 0.75
