"""Tests of IMOPSO and its chaotic primitives (Sun & Lv 2025 §3; Sun & Lv 2025, §3.1–§3.3, §5.6).

Each component is tested for the property the paper gives it: the Chebyshev map stays in
[−1, 1]; its order follows the density; pre-iteration removes the transient (the
population's distribution reaches the map's invariant arcsine density); Lévy steps have
the heavy tail of index β; greedy acceptance never worsens a perturbed particle; the
convergence test stops on a flat history and not on a falling one. IMOPSO with every
component off is ``pso`` bit for bit, and each component switched on alone changes the run.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats
from scipy.special import gamma

from auvfleet.planning import benchmark_functions as bf
from auvfleet.planning.chaos import (
    bound_vertex_particles,
    chaos_order,
    chebyshev_map,
    chebyshev_population,
    chebyshev_sequence,
    levy_steps,
    mantegna_sigma,
)
from auvfleet.planning.optimizers import IMOPSO, PSO, get_optimizer
from auvfleet.planning.optimizers.imopso import convergence_test, distinct_partners

COMPONENTS = (
    "chebyshev",
    "pre_iteration",
    "boundary_injection",
    "dynamic_parameters",
    "levy",
    "differential",
    "local_search",
    "convergence",
)
ALL_OFF = dict.fromkeys(COMPONENTS, False)
SMALL = {"particles": 20, "iterations": 30}


def arcsine_cdf(x):
    """CDF of the Chebyshev map's invariant density 1/(π√(1 − x²)) on [−1, 1]."""
    return 0.5 + np.arcsin(np.clip(x, -1.0, 1.0)) / np.pi


def to_unit(X, lower, upper):
    """Positions mapped back to the chaotic variable x in [−1, 1]."""
    return 2.0 * (X - lower) / (upper - lower) - 1.0


class DensityProblem(bf.Sphere):
    """A sphere that reports an obstacle density ratio, as the planning problem does."""

    def __init__(self, density_ratio, n_var=6):
        super().__init__(n_var=n_var, bound=10.0, shift=1.5)
        self.density_ratio = density_ratio


class ChannelProblem(DensityProblem):
    """A problem with channel candidates: recognisable rows, and the generator it got."""

    def __init__(self, density_ratio, n_var=6):
        super().__init__(density_ratio, n_var)
        self.calls = []

    def boundary_candidates(self, count, rng):
        self.calls.append((count, rng))
        return np.tile(np.linspace(-1.0, 1.0, self.n_var), (count, 1)) + np.arange(count)[:, None]


class PenalisedSphere:
    """Sphere + μ(t)·(distance outside [−1, 1]^n), in parts, μ(t) = 1 + 9t (§5.2 of the paper)."""

    def __init__(self, n_var=5):
        self.n_var = n_var
        self.lower, self.upper = np.full(n_var, -5.0), np.full(n_var, 5.0)

    def evaluate_parts(self, X):
        X = np.asarray(X, dtype=float)
        base = np.sum((X - 0.8) ** 2, axis=1)
        return base, np.sum(np.maximum(np.abs(X) - 1.0, 0.0), axis=1)

    def part_factors(self, progress):
        return 1.0, 1.0 + 9.0 * progress

    def evaluate(self, X, progress=1.0):
        base, penalty = self.evaluate_parts(X)
        return base + self.part_factors(progress)[1] * penalty


def run(problem, seed=0, **params):
    return IMOPSO(**{**SMALL, **params}).minimize(problem, np.random.default_rng(seed))


def same_run(a, b):
    return (
        np.array_equal(a.x, b.x)
        and a.fun == b.fun
        and all(np.array_equal(a.history[k], b.history[k], equal_nan=True) for k in a.history)
    )


# ------------------------------------------------------------------------ Chebyshev map


@pytest.mark.parametrize("order", [2.0, 2.5, 3.7, 5.0])
def test_chebyshev_map_stays_in_the_interval_over_long_runs(order):
    rng = np.random.default_rng(0)
    x = np.concatenate([[-1.0, 0.0, 1.0, 1.0 + 1e-15, -1.0 - 1e-15], rng.uniform(-1, 1, 995)])
    lo, hi = np.inf, -np.inf
    for _ in range(5000):
        x = chebyshev_map(x, order)
        assert np.all(np.isfinite(x))
        lo, hi = min(lo, x.min()), max(hi, x.max())
    assert -1.0 <= lo and hi <= 1.0
    assert lo < -0.999 and hi > 0.999  # the orbits do explore the whole interval


def test_chebyshev_map_of_integer_order_is_the_chebyshev_polynomial():
    x = np.linspace(-1.0, 1.0, 101)
    np.testing.assert_allclose(chebyshev_map(x, 2), 2 * x**2 - 1, atol=1e-14)
    np.testing.assert_allclose(chebyshev_map(x, 3), 4 * x**3 - 3 * x, atol=1e-14)


def test_chaos_order_responds_to_density():
    ratios = np.linspace(-0.5, 1.5, 81)
    orders = np.array([chaos_order(r) for r in ratios])
    assert np.all(np.diff(orders) >= 0)
    assert chaos_order(0.0) == 2.0 and chaos_order(-1.0) == 2.0
    assert chaos_order(1.0) == 5.0 and chaos_order(3.0) == 5.0
    assert chaos_order(0.5) == pytest.approx(3.5)
    inside = (ratios > 0) & (ratios < 1)
    assert np.all(np.diff(orders[inside]) > 0)  # strictly rising between the two limits


@pytest.mark.parametrize("order", [2.0, 3.0, 5.0])
def test_pre_iteration_removes_the_transient(order):
    """Without pre-iteration the first particles carry the uniform start's distribution;
    after M_pre iterates every particle follows the invariant arcsine density."""
    n_var, P = 4000, 4
    lower, upper = np.full(n_var, -3.0), np.full(n_var, 7.0)
    raw = chebyshev_population(P, lower, upper, order, 0, np.random.default_rng(1))
    pre = chebyshev_population(P, lower, upper, order, 50, np.random.default_rng(1))
    x_raw, x_pre = to_unit(raw, lower, upper), to_unit(pre, lower, upper)
    # Particle 0 without pre-iteration is the start x_0 ~ U(−1, 1): uniform, not arcsine.
    assert stats.kstest(x_raw[0], stats.uniform(-1, 2).cdf).pvalue > 0.01
    assert stats.kstest(x_raw[0], arcsine_cdf).pvalue < 1e-6
    if order == 2.0:
        # T_2 of a uniform start has the density 1/(2√(2(1 + x))): still far from arcsine.
        assert stats.kstest(x_raw[1], arcsine_cdf).pvalue < 1e-6
    # After the transient every particle, and the pooled population, is arcsine.
    for i in range(P):
        assert stats.kstest(x_pre[i], arcsine_cdf).pvalue > 0.01
    assert stats.kstest(x_pre.ravel(), arcsine_cdf).pvalue > 0.01
    assert stats.kstest(x_raw.ravel(), arcsine_cdf).pvalue < 1e-3


@pytest.mark.parametrize("order", [2.0, 2.5, chaos_order(0.355), 5.0])
@pytest.mark.parametrize("pre_iterations", [0, 1, 50, 200])
def test_chebyshev_population_has_no_duplicated_coordinates(order, pre_iterations):
    lower, upper = np.zeros(90), np.linspace(1.0, 200.0, 90)
    for seed in range(5):
        X = chebyshev_population(
            100, lower, upper, order, pre_iterations, np.random.default_rng(seed)
        )
        assert X.shape == (100, 90)
        assert np.all((X >= lower) & (X <= upper))
        for d in range(90):
            assert np.unique(X[:, d]).size == 100


def test_chebyshev_sequence_reseeds_fixed_points_and_collapsing_starts():
    # Order 2: ±1 are fixed (1) or go to the fixed point (−1 → 1); 0 → −1 → 1.
    x0 = np.array([1.0, -1.0, 0.0, 0.3])
    rng = np.random.default_rng(0)
    seq = chebyshev_sequence(x0, 2.0, 100, 0, rng)
    assert np.all(np.abs(seq) < 1.0)
    for d in range(4):
        assert np.unique(seq[:, d]).size == 100
    # A healthy start is left alone and draws nothing from the generator.
    before = np.random.default_rng(5)
    after = np.random.default_rng(5)
    seq = chebyshev_sequence(np.array([0.3]), 2.0, 20, 3, after)
    assert after.random() == before.random()
    expected = [0.3]
    for _ in range(22):
        expected.append(2 * expected[-1] ** 2 - 1)
    np.testing.assert_allclose(seq[:, 0], expected[3:], atol=1e-9)


def test_bound_vertex_particles_are_corners():
    lower, upper = np.arange(8.0), np.arange(8.0) + 10.0
    V = bound_vertex_particles(6, lower, upper, np.random.default_rng(0))
    assert np.array_equal(V[0], lower) and np.array_equal(V[1], upper)
    mixed = V[2:]
    assert np.all((mixed == lower) | (mixed == upper))
    assert np.all((mixed == lower).any(axis=1) & (mixed == upper).any(axis=1))
    assert bound_vertex_particles(1, lower, upper, np.random.default_rng(0)).shape == (1, 8)


# ------------------------------------------------------------------------ Lévy steps


def hill_tail_index(samples, k):
    """Hill's estimator of the tail index from the k largest |samples|."""
    s = np.sort(np.abs(samples))[::-1]
    return 1.0 / np.mean(np.log(s[:k] / s[k]))


def test_mantegna_sigma_for_the_paper_index():
    assert mantegna_sigma(1.5) == pytest.approx(0.696574, rel=1e-5)


@pytest.mark.parametrize("beta", [1.2, 1.5, 1.8])
def test_levy_steps_have_the_heavy_tail_of_index_beta(beta):
    steps = levy_steps(1_000_000, beta, np.random.default_rng(0))
    assert hill_tail_index(steps, 2000) == pytest.approx(beta, abs=0.2)
    # The tail amplitude is the standard symmetric β-stable law's, which σ_u is made for:
    # P(|step| > s) → 2·S_β.sf(s), itself ≈ (2/π)·Γ(β)·sin(πβ/2)·s^(−β) far out.
    far = 50.0
    assert 2.0 * stats.levy_stable.sf(far, beta, 0.0) == pytest.approx(
        2 / np.pi * gamma(beta) * np.sin(np.pi * beta / 2) * far**-beta, rel=0.05
    )
    s = 20.0  # ≥ 800 of the 10^6 samples beyond it for every β here
    expected = 2.0 * stats.levy_stable.sf(s, beta, 0.0)
    assert (np.abs(steps) > s).mean() == pytest.approx(expected, rel=0.1)
    # A Gaussian of the same scale has no such tail: the estimator discriminates.
    gaussian = np.random.default_rng(0).normal(0.0, mantegna_sigma(beta), 1_000_000)
    assert hill_tail_index(gaussian, 2000) > beta + 2.0


# ------------------------------------------------------------------------ exact reduction


@pytest.mark.parametrize(
    ("problem", "params"),
    [
        (bf.Rastrigin(n_var=8), {}),
        (bf.Sphere(n_var=5, bound=1.0, shift=2.0), {"w": 0.6, "c1": 1.7, "c2": 1.2}),
        (PenalisedSphere(), {"vmax_fraction": 0.05}),
        (ChannelProblem(0.8), {"w": 0.5, "vmax_fraction": 0.3}),
    ],
)
def test_all_components_off_is_pso_bit_for_bit(problem, params):
    for seed in (0, 7):
        a = PSO(**SMALL, **params).minimize(problem, np.random.default_rng(seed))
        b = run(problem, seed, **ALL_OFF, **params)
        assert same_run(a, b)
        assert a.nfev == b.nfev and a.stop_iteration == b.stop_iteration


@pytest.mark.parametrize("component", [c for c in COMPONENTS if c != "convergence"])
def test_each_component_alone_changes_the_run(component):
    problem = ChannelProblem(0.5)
    plain = run(problem, 3, **ALL_OFF)
    # Pre-iteration acts on the chaotic sequences, so it is judged with Chebyshev on.
    base = {**ALL_OFF, "chebyshev": True} if component == "pre_iteration" else ALL_OFF
    reference = run(problem, 3, **base) if component == "pre_iteration" else plain
    changed = run(problem, 3, **{**base, component: True})
    assert not same_run(reference, changed)


def test_convergence_alone_reports_without_changing_the_run():
    problem = bf.Sphere(n_var=4)
    plain = run(problem, 0, **ALL_OFF, iterations=60)
    test = {"convergence": True, "conv_delta": 4.0}  # 1e-4 of the box (200 wide) squared
    watched = run(problem, 0, **{**ALL_OFF, **test, "stop_on_convergence": False}, iterations=60)
    assert same_run(plain, watched)
    assert plain.stop_iteration == 60 and watched.stop_iteration < 60
    halted = run(problem, 0, **{**ALL_OFF, **test}, iterations=60)
    assert halted.nit == halted.stop_iteration == watched.stop_iteration
    assert halted.nfev == SMALL["particles"] * (halted.nit + 1) + 1
    assert halted.message == f"converged at iteration {halted.nit}"
    # Stopping is the paper's default (§5.6).
    assert IMOPSO().halt_on_convergence is True


# ------------------------------------------------------------------------ initialisation


def recording(problem):
    """A RecordingProblem that also forwards the density ratio and channel candidates."""
    recorder = bf.RecordingProblem(problem)
    recorder.density_ratio = problem.density_ratio
    if hasattr(problem, "boundary_candidates"):
        recorder.boundary_candidates = problem.boundary_candidates
    return recorder


@pytest.mark.parametrize("pre_iteration", [True, False])
def test_initial_population_is_chaotic_with_the_density_order(pre_iteration):
    problem = recording(DensityProblem(0.4, n_var=7))
    params = {**ALL_OFF, "chebyshev": True, "pre_iteration": pre_iteration}
    IMOPSO(particles=30, iterations=2, **params).minimize(problem, np.random.default_rng(4))
    expected = chebyshev_population(
        30,
        problem.lower,
        problem.upper,
        chaos_order(0.4),
        50 if pre_iteration else 0,
        np.random.default_rng(4),
    )
    np.testing.assert_array_equal(problem.calls[0][0], expected)


@pytest.mark.parametrize("with_channels", [True, False])
def test_boundary_injection_replaces_the_last_particles(with_channels):
    problem = ChannelProblem(0.5) if with_channels else DensityProblem(0.5)
    imopso = IMOPSO(
        particles=20,
        iterations=2,
        n_base=2,
        k_boundary=8.0,
        **{**ALL_OFF, "boundary_injection": True},
    )
    assert imopso.boundary_count(problem) == 6  # N_base + k·ρ/ρ_max = 2 + 4
    recorder = recording(problem)
    imopso.minimize(recorder, np.random.default_rng(0))
    X0 = recorder.calls[0][0]
    uniform = np.random.default_rng(0).uniform(problem.lower, problem.upper, (20, 6))
    np.testing.assert_array_equal(X0[:14], uniform[:14])  # the first P − N_boundary stay
    np.testing.assert_array_equal(X0[14], problem.lower)
    np.testing.assert_array_equal(X0[15], problem.upper)
    rest = X0[16:]
    if with_channels:
        ((count, rng),) = problem.calls
        assert count == 4 and isinstance(rng, np.random.Generator)
        expected = np.linspace(-1.0, 1.0, 6) + np.arange(4)[:, None]
        np.testing.assert_array_equal(rest, expected)
    else:
        assert np.all((rest == problem.lower) | (rest == problem.upper))


def test_boundary_candidates_of_the_wrong_shape_are_rejected():
    class Broken(DensityProblem):
        def boundary_candidates(self, count, rng):
            return np.zeros((count + 1, self.n_var))

    with pytest.raises(ValueError, match="boundary_candidates returned shape"):
        run(Broken(1.0), **{**ALL_OFF, "boundary_injection": True})


def test_density_ratio_is_read_from_the_problem_and_clipped():
    imopso = IMOPSO()
    assert imopso.density_ratio(bf.Sphere()) == 0.0
    assert imopso.density_ratio(DensityProblem(0.3)) == 0.3
    assert imopso.density_ratio(DensityProblem(4.0)) == 1.0
    assert imopso.boundary_count(bf.Sphere()) == imopso.n_base


# ------------------------------------------------------------------------ dynamic parameters


def test_dynamic_coefficients_follow_the_paper_schedule():
    imopso = IMOPSO(iterations=100)
    assert imopso._coefficients(0) == pytest.approx((0.9, 2.0, 0.5))
    assert imopso._coefficients(50) == pytest.approx((0.4 + 0.5 * np.exp(-1.5), 1.25, 1.25))
    assert imopso._coefficients(100) == pytest.approx((0.4 + 0.5 * np.exp(-3.0), 0.5, 2.0))
    fixed = IMOPSO(iterations=100, dynamic_parameters=False, w=0.6, c1=1.1, c2=1.3)
    assert fixed._coefficients(40) == (0.6, 1.1, 1.3)


# ------------------------------------------------------------------------ hybrid perturbation


def test_distinct_partners_differ_from_each_other_and_from_the_particle():
    P = 5
    chosen = np.repeat(np.arange(P), 4000)
    r1, r2 = distinct_partners(chosen, P, np.random.default_rng(0))
    assert np.all((r1 != chosen) & (r2 != chosen) & (r1 != r2))
    # Uniform over the allowed pairs: every ordered pair (r1, r2) of the others appears.
    for i in range(P):
        pairs = set(zip(r1[chosen == i], r2[chosen == i], strict=True))
        assert len(pairs) == (P - 1) * (P - 2)


@pytest.mark.parametrize("problem", [bf.Rastrigin(n_var=6), PenalisedSphere()])
def test_greedy_acceptance_never_worsens_a_perturbed_particle(problem):
    log = []

    class Watched(IMOPSO):
        def _step(self, problem, rng, iteration):
            before = self._X.copy()
            X, F = super()._step(problem, rng, iteration)
            log.append((iteration, before, X.copy(), self._kind.copy()))
            return X, F

    T = 40
    imopso = Watched(particles=20, iterations=T, levy_fraction=0.5, stagnation=2)
    imopso.minimize(problem, np.random.default_rng(2))
    accepted = rejected = 0
    kinds = set()
    for iteration, before, after, kind in log:
        t = iteration / T
        f_before = problem.evaluate(before, t)  # both at this iteration's penalty
        f_after = problem.evaluate(after, t)
        trial = kind > 0
        kinds |= set(kind[trial].tolist())
        assert np.all(f_after[trial] <= f_before[trial])
        kept = np.all(after == before, axis=1)
        accepted += int((trial & ~kept).sum())
        rejected += int((trial & kept).sum())
        assert np.all(f_after[trial & ~kept] < f_before[trial & ~kept])
    assert kinds == {1, 2, 3}  # local search, differential mutation and Lévy all took part
    assert accepted > 20 and rejected > 20  # the check is not vacuous either way


def test_local_search_slots_are_the_worst_particles_and_shrink():
    offsets = []

    class Watched(IMOPSO):
        def _after_move(self, problem, rng, iteration, X, V):
            current = self._rescore(self._X_parts, self._progress(iteration))
            trial, V = super()._after_move(problem, rng, iteration, X, V)
            slots = np.flatnonzero(self._kind == 1)
            assert set(slots) == set(np.argsort(current, kind="stable")[-2:])
            offsets.append(np.abs(trial[slots] - self._P_best[self._g]).max())
            return trial, V

    problem = bf.Sphere(n_var=6, bound=1000.0)  # wide box: the clip rarely bites
    Watched(particles=10, iterations=50, **{**ALL_OFF, "local_search": True}).minimize(
        problem, np.random.default_rng(0)
    )
    span = 2000.0
    assert offsets[0] <= span * np.exp(-4.0 / 50) and offsets[0] > 0.3 * span
    assert offsets[-1] <= span * np.exp(-4.0) + 1e-9


def test_every_other_local_search_slot_smooths_gbest_where_the_problem_can():
    class Smoothable(bf.Sphere):
        """Smoothing candidates are recognisable: gbest with its first coordinate at −7."""

        def __init__(self):
            super().__init__(n_var=6, bound=10.0)
            self.calls = []

        def smoothed_candidates(self, x, count, rng):
            self.calls.append((x.copy(), count))
            out = np.tile(x, (count, 1))
            out[:, 0] = -7.0
            return out

    seen = []

    class Watched(IMOPSO):
        def _after_move(self, problem, rng, iteration, X, V):
            current = self._F  # a problem without parts: its fitness as evaluated
            gbest = self._P_best[self._g].copy()
            trial, V = super()._after_move(problem, rng, iteration, X, V)
            worst = np.argsort(current, kind="stable")[-4:]
            smoothed, gaussian = worst[1::2], worst[::2]
            assert np.all(trial[smoothed, 0] == -7.0)
            np.testing.assert_array_equal(trial[smoothed, 1:], np.tile(gbest[1:], (2, 1)))
            assert np.all(trial[gaussian, 0] != -7.0)
            assert np.array_equal(problem.calls[-1][0], gbest) and problem.calls[-1][1] == 2
            seen.append(iteration)
            return trial, V

    problem = Smoothable()
    params = {**ALL_OFF, "local_search": True, "local_search_count": 4}
    Watched(particles=10, iterations=5, **params).minimize(problem, np.random.default_rng(0))
    assert seen == [1, 2, 3, 4, 5] and len(problem.calls) == 5


# ------------------------------------------------------------------------ convergence test


def test_convergence_test_stops_on_a_flat_history_and_not_on_a_falling_one():
    Z = np.random.default_rng(0).random((20, 6))  # a spread swarm: Var ≈ 1/12 ≫ δ
    flat = [5.0] * 11
    assert convergence_test(flat, Z, eps=1e-3, window=10, delta=1e-4)
    slow = list(100.0 * (1 - 4e-5 * np.arange(11)))  # −0.04 % over the window
    assert convergence_test(slow, Z, eps=1e-3, window=10, delta=1e-4)
    falling = list(100.0 * 0.99 ** np.arange(11))  # −9.6 % over the window
    assert not convergence_test(falling, Z, eps=1e-3, window=10, delta=1e-4)
    assert not convergence_test(flat[:10], Z, eps=1e-3, window=10, delta=1e-4)  # too short
    assert not convergence_test([np.inf] * 11, Z, eps=1e-3, window=10, delta=1e-4)
    assert convergence_test([0.0] * 11, Z, eps=1e-3, window=10, delta=1e-4)
    # The spread test fires on a collapsed swarm whatever the fitness does.
    collapsed = 0.5 + 1e-3 * Z
    assert convergence_test(falling, collapsed, eps=1e-3, window=10, delta=1e-4)
    assert not convergence_test(falling, collapsed, eps=1e-3, window=10, delta=0.0)


def test_convergence_in_a_run_fires_on_a_flat_problem_only():
    class Flat(bf.Sphere):
        def evaluate(self, X, progress=1.0):
            return np.full(len(X), 3.0)

    class Falling(bf.Sphere):
        def evaluate(self, X, progress=1.0):
            return 1.0 + 1000.0 * (1.0 - progress) + 1e-9 * super().evaluate(X)

    flat = run(Flat(n_var=4), convergence=True, iterations=30)
    assert flat.stop_iteration == 10  # K iterations without change
    falling = run(Falling(n_var=4), convergence=True, conv_delta=0.0, iterations=30)
    assert falling.stop_iteration == falling.nit == 30


# ------------------------------------------------------------------------ quality


# At equal budget with pso: the run does not stop at convergence.
QUALITY_BUDGET = {"particles": 50, "iterations": 200, "stop_on_convergence": False}


@pytest.mark.parametrize(
    ("problem", "bound"),
    [(bf.Sphere(n_var=30), 2.0), (bf.Rastrigin(n_var=30), 110.0)],
    ids=["sphere", "rastrigin"],
)
def test_quality_meets_the_pso_bounds(problem, bound):
    # The bounds of tests/test_optimizers.py for pso, on the same budget and seeds.
    funs = [
        get_optimizer("imopso", **QUALITY_BUDGET).minimize(problem, np.random.default_rng(s)).fun
        for s in (0, 1, 2)
    ]
    assert np.median(funs) <= bound


@pytest.mark.parametrize(
    "params",
    [
        {"pre_iterations": -1},
        {"stagnation": 1.5},
        {"conv_window": 0},
        {"levy_fraction": 1.2},
        {"de_fraction": -0.1},
        {"levy_beta": 0.0},
        {"levy_beta": 2.5},
        {"k_boundary": -1.0},
        {"conv_delta": np.nan},
    ],
)
def test_invalid_settings_are_rejected(params):
    with pytest.raises(ValueError):
        IMOPSO(**params)


@pytest.mark.parametrize(
    ("n_auvs", "per_fleet", "slots"),
    [(1, True, 2), (3, True, 2), (4, True, 4), (10, True, 8), (10, False, 2)],
)
def test_the_local_search_slots_grow_with_the_fleet(n_auvs, per_fleet, slots):
    """``local_search_count`` slots per three AUVs: a fleet of ten gets four smoothing
    trials of gbest per iteration instead of one (and four Gaussian ones); up to three
    AUVs, or with ``local_search_per_fleet`` off, the count as given."""

    class Fleet(bf.Sphere):
        def __init__(self):
            super().__init__(n_var=6, bound=10.0)
            self.n_auvs = n_auvs
            self.counts = []

        def smoothed_candidates(self, x, count, rng):
            self.counts.append(count)
            return np.tile(x, (count, 1))

    tried = []

    class Watched(IMOPSO):
        def _after_move(self, problem, rng, iteration, X, V):
            trial, V = super()._after_move(problem, rng, iteration, X, V)
            tried.append(int(np.count_nonzero(self._kind)))
            return trial, V

    problem = Fleet()
    params = {**ALL_OFF, "local_search": True, "local_search_per_fleet": per_fleet}
    Watched(particles=20, iterations=3, **params).minimize(problem, np.random.default_rng(0))
    assert tried == [slots] * 3
    assert problem.counts == [slots // 2] * 3
