"""Contract and quality tests of the optimizers (Sun & Lv 2025 §6.3).

The contract tests run over every registered optimizer (``available()``), so an optimizer
added later is covered without editing this file. The quality tests hold each baseline to
a bound on 30-D sphere and Rastrigin at a fixed budget; random search and a PSO with a
sign error must miss those bounds, which shows the bounds discriminate.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from auvfleet.planning import benchmark_functions as bf
from auvfleet.planning.optimizers import (
    PSO,
    Optimizer,
    OptimizeResult,
    Problem,
    available,
    canonical_name,
    get_optimizer,
    optimizer_parameters,
    parameter_ranges,
    parse_param,
    pso_velocity,
    register,
)
from auvfleet.planning.optimizers import pso as pso_module
from auvfleet.planning.optimizers.boa import boa_positions, stimulus_intensity
from auvfleet.planning.optimizers.ga import polynomial_mutation, sbx_crossover
from auvfleet.planning.optimizers.gwo import gwo_positions
from auvfleet.planning.optimizers.woa import woa_positions
from auvfleet.scenario.optimizer_params import OPTIMIZER_PARAMS

BASELINES = ("boa", "ga", "gwo", "pso", "woa")
SMALL = {"particles": 12, "iterations": 20}  # contract tests: cheap runs


def run(name: str, problem: Problem, seed: int, **params) -> OptimizeResult:
    """One run of a registered optimizer with a fresh generator."""
    return get_optimizer(name, **{**SMALL, **params}).minimize(problem, np.random.default_rng(seed))


class RandomSearch(Optimizer):
    """Uniform random sampling with the base class's bookkeeping (not registered)."""

    name = "random-search"

    def _initialize(self, problem, rng):
        X = self._initial_population(problem, rng)
        return X, self._evaluate(X, self._progress(0))

    def _step(self, problem, rng, iteration):
        X = self._initial_population(problem, rng)
        return X, self._evaluate(X, self._progress(iteration))


class ProgressOffset:
    """Sphere plus 100·progress: the fitness of a point rises during the run."""

    def __init__(self):
        self.inner = bf.Sphere(n_var=4, bound=10.0)
        self.n_var, self.lower, self.upper = 4, self.inner.lower, self.inner.upper

    def evaluate(self, X, progress=1.0):
        return self.inner.evaluate(X) + 100.0 * progress


# ------------------------------------------------------------------------ contract


def test_baselines_are_registered():
    assert set(BASELINES) <= set(available())
    assert available() == sorted(available())


@pytest.mark.parametrize("name", available())
def test_same_seed_same_result_different_seed_different_result(name):
    problem = bf.Rastrigin(n_var=6)
    a, b, c = run(name, problem, 3), run(name, problem, 3), run(name, problem, 4)
    assert np.array_equal(a.x, b.x)
    assert a.fun == b.fun
    assert a.history.keys() == b.history.keys() == {"best", "mean", "diversity"}
    for key in a.history:
        assert np.array_equal(a.history[key], b.history[key], equal_nan=True)
    assert not np.array_equal(a.x, c.x)


@pytest.mark.parametrize("name", available())
def test_every_evaluated_position_is_inside_the_box(name):
    # The optimum (2, …, 2) lies outside [-1, 1]^5, so the search keeps pressing on bounds.
    problem = bf.RecordingProblem(bf.Sphere(n_var=5, bound=1.0, shift=2.0))
    result = run(name, problem, 0)
    X = problem.evaluated
    assert X.shape == (result.nfev, 5)
    assert np.all(X >= problem.lower) and np.all(X <= problem.upper)
    assert np.all(result.x >= problem.lower) and np.all(result.x <= problem.upper)


@pytest.mark.parametrize("name", available())
def test_budget_progress_and_history_shapes(name):
    P, T = SMALL["particles"], SMALL["iterations"]
    problem = bf.RecordingProblem(bf.Sphere(n_var=4))
    calls = []
    result = get_optimizer(name, **SMALL).minimize(
        problem, np.random.default_rng(0), callback=lambda it, best: calls.append((it, best))
    )
    assert result.nfev == P * (T + 1) + 1
    # The whole budget is used; a convergence test (IMOPSO's) may only report an earlier
    # stopping iteration, never end a default run early.
    assert result.nit == T and 0 <= result.stop_iteration <= T
    assert result.algorithm == name
    # progress t/T for iteration t, P candidates each, then the final re-evaluation at 1.
    progress = np.array([p for X, p in problem.calls for _ in range(len(X))])
    expected = np.concatenate([np.repeat(np.arange(T + 1) / T, P), [1.0]])
    assert np.array_equal(progress, expected)
    assert problem.calls[-1][0].shape == (1, 4)
    assert np.array_equal(problem.calls[-1][0][0], result.x)
    for key in ("best", "mean", "diversity"):
        assert result.history[key].shape == (T + 1,)
    assert [it for it, _ in calls] == list(range(T + 1))
    assert np.array_equal([best for _, best in calls], result.history["best"])
    # Iteration 0's population is the initial sample: its statistics are checkable.
    X0 = problem.calls[0][0]
    assert result.history["mean"][0] == pytest.approx(problem.problem.evaluate(X0).mean())
    Z0 = (X0 - problem.lower) / (problem.upper - problem.lower)
    spread = np.linalg.norm(Z0 - Z0.mean(axis=0), axis=1).mean()
    assert result.history["diversity"][0] == pytest.approx(spread)


@pytest.mark.parametrize("name", available())
def test_best_is_non_increasing_and_matches_the_evaluations(name):
    problem = bf.RecordingProblem(bf.Rastrigin(n_var=5))
    result = run(name, problem, 1)
    best = result.history["best"]
    assert np.all(np.diff(best) <= 0)
    F = problem.problem.evaluate(problem.evaluated[:-1])  # without the final re-evaluation
    assert best[-1] == F.min()
    assert result.fun == pytest.approx(problem.problem.evaluate(result.x[None])[0])
    assert result.success and result.fun == pytest.approx(best[-1], rel=1e-12)


@pytest.mark.parametrize("name", available())
def test_reported_fun_uses_the_final_penalty(name):
    result = run(name, ProgressOffset(), 2)
    # The best-so-far was found under a smaller offset; fun is re-evaluated at progress 1.
    assert result.fun == pytest.approx(np.sum(result.x**2) + 100.0)
    assert result.fun > result.history["best"][-1]


@pytest.mark.parametrize("name", available())
def test_nan_and_infinite_fitness_neither_crash_nor_win(name):
    trap = bf.NonFiniteTrap(n_var=5)
    with np.errstate(all="raise"):  # no floating-point warnings from inf/NaN either
        result = run(name, trap, 5, particles=20, iterations=30)
    assert result.success
    assert np.isfinite(result.fun)
    assert trap.in_finite_region(result.x).all()
    assert np.all(np.isfinite(result.history["best"]))
    assert np.all(np.isfinite(result.history["mean"]))


@pytest.mark.parametrize("name", available())
def test_all_nan_problem_reports_failure(name):
    class AllNaN:
        n_var, lower, upper = 3, np.zeros(3), np.ones(3)

        def evaluate(self, X, progress=1.0):
            return np.full(len(X), np.nan)

    result = run(name, AllNaN(), 0, iterations=3)
    assert not result.success
    assert result.fun == np.inf
    assert "no candidate" in result.message
    assert result.x.shape == (3,)


def test_minimize_rejects_a_seed_instead_of_a_generator():
    with pytest.raises(TypeError, match=r"numpy\.random\.Generator"):
        get_optimizer("pso").minimize(bf.Sphere(n_var=2), 42)


def test_minimize_rejects_bad_bounds():
    problem = bf.Sphere(n_var=3)
    problem.upper = problem.upper[:2]
    with pytest.raises(ValueError, match="shape"):
        run("pso", problem, 0)


def test_base_class_enforces_the_per_iteration_budget():
    class Greedy(PSO):
        def _after_move(self, problem, rng, iteration, X, V):
            self._evaluate(X, 0.5)  # an extra, uncounted-for evaluation
            return X, V

    with pytest.raises(RuntimeError, match="exactly particles"):
        Greedy(particles=5, iterations=2).minimize(bf.Sphere(n_var=2), np.random.default_rng(0))


def test_convergence_test_records_or_halts():
    class Stops(PSO):
        def _converged(self, iteration):
            return iteration >= 3

    rng = np.random.default_rng
    full = Stops(particles=6, iterations=10).minimize(bf.Sphere(n_var=2), rng(0))
    assert (full.nit, full.stop_iteration, full.nfev) == (10, 3, 6 * 11 + 1)
    assert "iteration 3" in full.message

    halting = Stops(particles=6, iterations=10)
    halting.halt_on_convergence = True
    early = halting.minimize(bf.Sphere(n_var=2), rng(0))
    assert (early.nit, early.stop_iteration, early.nfev) == (3, 3, 6 * 4 + 1)
    assert early.history["best"].shape == (4,)
    assert early.message == "converged at iteration 3"


# ------------------------------------------------------------------------ registry


def test_unknown_optimizer_is_named_with_the_alternatives():
    with pytest.raises(ValueError, match=r"unknown optimizer 'nope' \(available: .*pso"):
        get_optimizer("nope")
    with pytest.raises(ValueError, match="'nope'"):
        optimizer_parameters("nope")


def test_unknown_constructor_parameter_is_rejected():
    with pytest.raises(ValueError, match=r"unknown parameter 'foo' for pso \(parameters: .*w"):
        get_optimizer("pso", foo=1)


def test_optimizer_parameters_read_the_signature():
    assert optimizer_parameters("pso") == {
        "particles": 100,
        "iterations": 100,
        "w": 0.7298,
        "c1": 1.49618,
        "c2": 1.49618,
        "vmax_fraction": 0.2,
        "seeding": "uniform",
    }
    assert optimizer_parameters("imopso")["seeding"] == "channels"
    assert optimizer_parameters("ga")["eta_c"] == 15.0
    assert optimizer_parameters("boa")["switch_prob"] == 0.8


def test_parse_param_converts_to_the_type_of_the_default():
    assert parse_param("pso", "w", "0.5") == 0.5
    assert isinstance(parse_param("pso", "w", "1"), float)
    assert parse_param("pso", "vmax_fraction", "inf") == np.inf
    value = parse_param("pso", "particles", " 20 ")
    assert value == 20 and isinstance(value, int)
    assert parse_param("boa", "greedy", "true") is True
    assert parse_param("boa", "greedy", "FALSE") is False


@pytest.mark.parametrize(
    ("name", "key", "text", "message"),
    [
        ("pso", "foo", "1", r"unknown parameter 'foo' for pso \(parameters: particles, "),
        ("pso", "w", "abc", r"parameter 'w': expected a number, got 'abc'"),
        ("pso", "particles", "1.5", r"parameter 'particles': expected an integer, got '1.5'"),
        ("boa", "greedy", "yes please", r"parameter 'greedy': expected true or false"),
        ("nope", "w", "1", r"unknown optimizer 'nope'"),
    ],
)
def test_parse_param_rejects_bad_input(name, key, text, message):
    with pytest.raises(ValueError, match=message):
        parse_param(name, key, text)


@pytest.mark.parametrize("name", available())
def test_parameters_round_trip_through_text_and_constructor(name):
    defaults = optimizer_parameters(name)
    parsed = {key: parse_param(name, key, str(value)) for key, value in defaults.items()}
    assert parsed == defaults
    optimizer = get_optimizer(name, **parsed)
    assert optimizer.get_params() == defaults
    result = run(name, bf.Sphere(n_var=2), 0, iterations=1)
    assert result.params == {**defaults, **SMALL, "iterations": 1}


def test_register_rejects_constructors_with_kwargs():
    class Loose(Optimizer):
        name = "loose"

        def __init__(self, **kwargs):
            super().__init__()

    with pytest.raises(TypeError, match="kwargs"):
        register(Loose)
    assert "loose" not in available()


@pytest.mark.parametrize(
    ("name", "params"),
    [
        ("pso", {"particles": 0}),
        ("pso", {"iterations": -1}),
        ("pso", {"vmax_fraction": 0.0}),
        ("ga", {"elite": 12}),
        ("ga", {"particles": 1}),
        ("woa", {"spiral_prob": 1.5}),
        ("boa", {"sensory_modality": 0.0}),
    ],
)
def test_invalid_settings_are_rejected_at_construction(name, params):
    with pytest.raises(ValueError):
        get_optimizer(name, **{**SMALL, **params})


# ------------------------------------------------------------------------ PSO


def test_pso_velocity_against_a_hand_computed_value():
    V = np.array([[1.0, -2.0]])
    X = np.array([[0.0, 0.0]])
    P_best = np.array([[1.0, 1.0]])
    g_best = np.array([2.0, -1.0])
    r1 = np.array([[0.5, 0.25]])
    r2 = np.array([[0.1, 1.0]])
    # v0 = 0.5·1 + 1·0.5·(1 − 0) + 2·0.1·(2 − 0) = 1.4
    # v1 = 0.5·(−2) + 1·0.25·(1 − 0) + 2·1·(−1 − 0) = −2.75
    V_new = pso_velocity(V, X, P_best, g_best, w=0.5, c1=1.0, c2=2.0, r1=r1, r2=r2)
    np.testing.assert_allclose(V_new, [[1.4, -2.75]], rtol=0, atol=1e-15)


def test_pso_subclass_with_extras_off_is_bit_identical():
    class PlainIMOPSO(PSO):
        """What IMOPSO looks like with every component switched off."""

        def _initial_population(self, problem, rng):
            return rng.uniform(problem.lower, problem.upper, (self.particles, problem.n_var))

        def _coefficients(self, iteration):
            return 0.7298, 1.49618, 1.49618

        def _after_move(self, problem, rng, iteration, X, V):
            return X.copy(), V.copy()

    problem = bf.Rastrigin(n_var=8)
    a = PSO(**SMALL).minimize(problem, np.random.default_rng(11))
    b = PlainIMOPSO(**SMALL).minimize(problem, np.random.default_rng(11))
    assert np.array_equal(a.x, b.x) and a.fun == b.fun
    for key in a.history:
        assert np.array_equal(a.history[key], b.history[key])


def test_pso_hooks_are_honoured():
    class Frozen(PSO):
        def _initial_population(self, problem, rng):
            X = rng.uniform(problem.lower, problem.upper, (self.particles, problem.n_var))
            X[0] = problem.lower  # a corner particle, as boundary injection would add
            return X

        def _coefficients(self, iteration):
            return 0.0, 0.0, 0.0  # no velocity: nobody moves

    problem = bf.RecordingProblem(bf.Sphere(n_var=3))
    Frozen(particles=5, iterations=4).minimize(problem, np.random.default_rng(0))
    first = problem.calls[0][0]
    assert np.array_equal(first[0], problem.lower)
    for X, _ in problem.calls[1:-1]:
        assert np.array_equal(X, first)

    class ToCentre(PSO):
        def _after_move(self, problem, rng, iteration, X, V):
            return np.zeros_like(X), V

    problem = bf.RecordingProblem(bf.Sphere(n_var=3))
    result = ToCentre(particles=5, iterations=4).minimize(problem, np.random.default_rng(0))
    for X, _ in problem.calls[1:-1]:
        assert np.array_equal(X, np.zeros((5, 3)))
    assert result.fun == 0.0


def test_pso_clamps_velocity_and_stops_on_the_bounds():
    seen = []

    class Watch(PSO):
        def _after_move(self, problem, rng, iteration, X, V):
            seen.append((X.copy(), V.copy()))
            return X, V

    problem = bf.Sphere(n_var=4, bound=1.0, shift=3.0)  # optimum outside: bounds get hit
    result = Watch(particles=10, iterations=15, vmax_fraction=0.1).minimize(
        problem, np.random.default_rng(0)
    )
    X = np.concatenate([x for x, _ in seen])
    V = np.concatenate([v for _, v in seen])
    on_bound = (X == problem.lower) | (X == problem.upper)
    assert on_bound.sum() > 100  # the check below is not vacuous
    assert np.all(V[on_bound] == 0.0)
    assert np.all(np.abs(V) <= 0.1 * 2.0 + 1e-15)
    assert np.array_equal(result.x, problem.upper)  # the constrained optimum, exactly


# ------------------------------------------------------------------------ GWO, WOA, BOA moves


def test_gwo_positions_against_a_hand_computed_value():
    X = np.array([[1.0, 1.0]])
    leaders = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    # a = 1. Alpha: A = 1, C = 1 → X_a = L − |L − X| = (1, 1). Beta: A = 0 → X_b = L.
    # Delta: A = −1, C = 0 → X_d = L + |X| = (6, 7). Mean: (10/3, 4).
    r1 = np.array([1.0, 0.5, 0.0])[:, None, None] * np.ones((3, 1, 2))
    r2 = np.array([0.5, 0.5, 0.0])[:, None, None] * np.ones((3, 1, 2))
    np.testing.assert_allclose(gwo_positions(X, leaders, 1.0, r1, r2), [[10 / 3, 4.0]])


def test_woa_positions_against_a_hand_computed_value():
    X = np.array([[1.0, 1.0], [2.0, 0.0], [0.0, 3.0]])
    best = np.array([4.0, 2.0])
    # Whale 0 encircles the best (A = 0.5, C = 1): best − 0.5·|best − x| = (2.5, 1.5).
    # Whale 1 explores around whale 2 (A = 1, C = 0): x_2 − |x_1| = (−2, 3).
    # Whale 2 spirals (l = 0.5): best + |best − x|·e^0.5·cos(π).
    new = woa_positions(
        X,
        best,
        a=1.0,
        b=1.0,
        r1=np.array([0.75, 1.0, 0.0]),
        r2=np.array([0.5, 0.0, 0.0]),
        p=np.array([0.2, 0.3, 0.9]),
        l=np.array([0.0, 0.0, 0.5]),
        partner=np.array([0, 2, 0]),
        spiral_prob=0.5,
    )
    e = np.exp(0.5)
    np.testing.assert_allclose(new, [[2.5, 1.5], [-2.0, 3.0], [4.0 - 4.0 * e, 2.0 - e]])


def test_boa_positions_against_a_hand_computed_value():
    X = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    new = boa_positions(
        X,
        best=np.array([2.0, 2.0]),
        fragrance=np.array([0.1, 0.2, 0.5]),
        r=np.array([0.5, 1.0, 0.5]),
        use_global=np.array([True, False, False]),
        j=np.array([1, 2, 0]),
        k=np.array([2, 0, 1]),
    )
    # 0 global: x + (0.25·g − x)·0.1; 1 local: x + (x_2 − x_0)·0.2; 2: x + (0.25·x_0 − x_1)·0.5
    np.testing.assert_allclose(new, [[0.95, 1.85], [3.8, 4.8], [3.625, 4.25]])


# -------------------------------------------------------------------- GA operators, BOA intensity


def test_sbx_keeps_the_pair_mean_and_the_box():
    rng = np.random.default_rng(0)
    A, B = rng.uniform(-1.0, 1.0, (2, 200, 6))
    wide = np.full(6, 1e9)  # far bounds: the spread factors of both children agree
    C1, C2 = sbx_crossover(A, B, -wide, wide, eta=15.0, prob=1.0, prob_var=1.0, rng=rng)
    np.testing.assert_allclose(C1 + C2, A + B, atol=1e-6)
    assert not np.allclose(C1, A)
    # Tight bounds at the parents' hull: children never leave the box.
    lower, upper = np.full(6, -1.0), np.full(6, 1.0)
    C1, C2 = sbx_crossover(A, B, lower, upper, eta=1.0, prob=1.0, prob_var=1.0, rng=rng)
    assert np.all((C1 >= lower) & (C1 <= upper) & (C2 >= lower) & (C2 <= upper))
    # p_c = 0 leaves the parents untouched.
    C1, C2 = sbx_crossover(A, B, lower, upper, eta=15.0, prob=0.0, prob_var=1.0, rng=rng)
    assert np.array_equal(C1, A) and np.array_equal(C2, B)


def test_polynomial_mutation_rate_size_and_bounds():
    rng = np.random.default_rng(0)
    lower, upper = np.zeros(10), np.ones(10)
    X = rng.uniform(lower, upper, (2000, 10))
    Y = polynomial_mutation(X, lower, upper, eta=20.0, prob_var=0.1, rng=rng)
    changed = Y != X
    assert changed.mean() == pytest.approx(0.1, abs=0.01)
    assert np.all((Y >= lower) & (Y <= upper))
    # η = 20: perturbations are small relative to the box (mean |Δ| ≈ 1/(2(η+2)) ≈ 0.02).
    assert 0.005 < np.abs(Y - X)[changed].mean() < 0.05


def test_boa_stimulus_intensity_ranks_better_fitness_higher():
    F = np.array([3.0, -1.0, np.inf, 0.0])
    np.testing.assert_allclose(stimulus_intensity(F), [0.5, 1.0, 0.25, 0.75])


# ------------------------------------------------------------------------ quality

# Median fun over seeds 0–2 at 50 particles × 200 iterations on 30-D, must not exceed
# these. Measured medians over 12 seeds (worst of 12 in brackets), numpy 2.4:
#   sphere:    pso 0.16 (0.41), ga 22 (32), gwo 1.2e-12 (4e-12), woa 9e-37 (4e-33),
#              boa 1.9e-15 (5e-15)
#   Rastrigin: pso 58 (74), ga 24 (41), gwo 14 (27), woa 0 (6e-14), boa 0 (0)
# gwo, woa and boa are drawn towards the coordinate origin, where both optima lie, which
# explains their very small values; random search reaches ≈ 4.6e4 and ≈ 358.
QUALITY_BUDGET = {"particles": 50, "iterations": 200}
QUALITY_SEEDS = (0, 1, 2)
SPHERE_BOUND = {"pso": 2.0, "ga": 80.0, "gwo": 1e-9, "woa": 1e-25, "boa": 1e-12}
RASTRIGIN_BOUND = {"pso": 110.0, "ga": 80.0, "gwo": 60.0, "woa": 1e-8, "boa": 1e-8}


def median_fun(optimizer_factory, problem) -> float:
    return float(
        np.median(
            [
                optimizer_factory().minimize(problem, np.random.default_rng(seed)).fun
                for seed in QUALITY_SEEDS
            ]
        )
    )


@pytest.mark.parametrize("name", sorted(SPHERE_BOUND))
def test_quality_on_sphere(name):
    value = median_fun(lambda: get_optimizer(name, **QUALITY_BUDGET), bf.Sphere(n_var=30))
    assert value <= SPHERE_BOUND[name]


@pytest.mark.parametrize("name", sorted(RASTRIGIN_BOUND))
def test_quality_on_rastrigin(name):
    value = median_fun(lambda: get_optimizer(name, **QUALITY_BUDGET), bf.Rastrigin(n_var=30))
    assert value <= RASTRIGIN_BOUND[name]


def test_random_search_misses_every_bound():
    factory = lambda: RandomSearch(**QUALITY_BUDGET)  # noqa: E731
    assert median_fun(factory, bf.Sphere(n_var=30)) > 100 * max(SPHERE_BOUND.values())
    assert median_fun(factory, bf.Rastrigin(n_var=30)) > 2 * max(RASTRIGIN_BOUND.values())


def test_pso_with_a_sign_error_misses_its_bound(monkeypatch):
    def repelled(V, X, P_best, g_best, w, c1, c2, r1, r2):
        return w * V + c1 * r1 * (X - P_best) + c2 * r2 * (X - g_best)

    monkeypatch.setattr(pso_module, "pso_velocity", repelled)
    value = median_fun(lambda: get_optimizer("pso", **QUALITY_BUDGET), bf.Sphere(n_var=30))
    assert value > 1000 * SPHERE_BOUND["pso"]


def test_equal_start_seeding_gives_every_optimizer_imopsos_initial_swarm(small_scenario_text):
    # `--param seeding=channels`: from the same generator state every optimizer evaluates
    # exactly IMOPSO's first swarm (Chebyshev chaos, pre-iteration, boundary injection).
    from auvfleet.environment.build import build_environment
    from auvfleet.planning.optimizers import available, get_optimizer
    from auvfleet.planning.problem import problem_from_scenario
    from auvfleet.scenario.load import parse_scenario

    scenario = parse_scenario(small_scenario_text).scenario
    problem = problem_from_scenario(scenario, build_environment(scenario))

    class Recording:
        n_var, lower, upper = problem.n_var, problem.lower, problem.upper
        density_ratio = problem.density_ratio

        def __init__(self):
            self.seen: list[np.ndarray] = []

        def boundary_candidates(self, count, rng):
            return problem.boundary_candidates(count, rng)

        def evaluate(self, X, progress=1.0):
            self.seen.append(np.array(X))
            return problem.evaluate(X, progress)

    first: dict[str, np.ndarray] = {}
    for name in available():
        recording = Recording()
        optimizer = get_optimizer(name, particles=24, iterations=1, seeding="channels")
        optimizer.minimize(recording, np.random.default_rng(11))
        first[name] = recording.seen[0]
    for name, X in first.items():
        np.testing.assert_array_equal(X, first["imopso"], err_msg=name)
    # The published start of the baselines is uniform in the box, and differs.
    uniform: list[np.ndarray] = []

    class Uniform:
        n_var, lower, upper = problem.n_var, problem.lower, problem.upper

        def evaluate(self, X, progress=1.0):
            uniform.append(np.array(X))
            return problem.evaluate(X, progress)

    get_optimizer("pso", particles=24, iterations=1).minimize(Uniform(), np.random.default_rng(11))
    assert not np.array_equal(uniform[0], first["imopso"])
    with pytest.raises(ValueError, match=r"seeding.*one of uniform, channels"):
        get_optimizer("ga", seeding="voronoi")


# ------------------------------------------------------------------------ parameter ranges


@pytest.mark.parametrize("name", available())
def test_every_parameter_has_a_range_that_holds_its_default(name):
    defaults = optimizer_parameters(name)
    ranges = parameter_ranges(name)
    assert list(ranges) == list(defaults)
    for key, default in defaults.items():
        if isinstance(default, bool):
            assert ranges[key] is None  # true or false
        else:
            assert ranges[key] is not None, key
            assert ranges[key].contains(default), (key, default, str(ranges[key]))


@pytest.mark.parametrize(
    ("name", "key", "text", "shown"),
    [
        ("pso", "w", "1e9", "1e+09 is outside the allowed range [0, 1]"),
        ("imopso", "w_max", "-5", "-5 is outside the allowed range [0, 1]"),
        ("imopso", "levy_beta", "0", "0 is outside the allowed range (0, 2]"),
        ("woa", "spiral_prob", "nan", "nan is outside the allowed range [0, 1]"),
        ("ga", "tournament_size", "0", "0 is outside the allowed range >= 1"),
        ("gwo", "seeding", "voronoi", "'voronoi' is not allowed (one of uniform, channels)"),
    ],
)
def test_out_of_range_values_are_rejected_naming_the_range(name, key, text, shown):
    with pytest.raises(ValueError, match=re.escape(f"parameter {key!r}: {shown}")):
        parse_param(name, key, text)
    value = text if key == "seeding" else float(text)
    if key == "tournament_size":
        value = int(text)
    with pytest.raises(ValueError, match=re.escape(shown)):
        get_optimizer(name, **{key: value})


def test_range_bounds_themselves_follow_open_and_closed_ends():
    assert parse_param("imopso", "levy_beta", "2") == 2.0  # (0, 2]: 2 allowed
    assert parse_param("pso", "w", "0") == 0.0 and parse_param("pso", "w", "1") == 1.0
    assert parse_param("pso", "vmax_fraction", "inf") == np.inf  # (0, inf]: no clamp


def test_a_registered_optimizer_must_give_every_parameter_a_range(monkeypatch):
    class Unranged(Optimizer):
        name = "unranged"

        def __init__(self, *, particles=10, iterations=1, seeding="uniform", gain=1.0):
            super().__init__(particles=particles, iterations=iterations, seeding=seeding)
            self.gain = gain

    with pytest.raises(TypeError, match=r"OPTIMIZER_PARAMS\['unranged'\] does not exist"):
        register(Unranged)
    base = {k: OPTIMIZER_PARAMS["pso"][k] for k in ("particles", "iterations", "seeding")}
    monkeypatch.setitem(OPTIMIZER_PARAMS, "unranged", base)
    with pytest.raises(TypeError, match="no range for gain"):
        register(Unranged)
    monkeypatch.setitem(
        OPTIMIZER_PARAMS, "unranged", {**base, "gain": OPTIMIZER_PARAMS["ga"]["elite"]}
    )
    with pytest.raises(TypeError, match=r"types gain as int, but its default is 1\.0"):
        register(Unranged)
    real = OPTIMIZER_PARAMS["pso"]["w"]
    monkeypatch.setitem(OPTIMIZER_PARAMS, "unranged", {**base, "gain": real, "bias": real})
    with pytest.raises(TypeError, match="lists bias, which the constructor lacks"):
        register(Unranged)
    assert "unranged" not in available()


def test_the_parameter_table_names_the_registered_optimizers():
    # A scenario's [algorithms.NAME] is checked against the table, a run against the
    # registry: they name the same optimizers with the same parameters.
    assert sorted(OPTIMIZER_PARAMS) == available()
    for name in available():
        assert list(OPTIMIZER_PARAMS[name]) == list(optimizer_parameters(name))


def test_algorithm_names_are_case_insensitive():
    assert canonical_name("IMOPSO") == "imopso" and canonical_name(" Pso ") == "pso"
    with pytest.raises(ValueError, match="unknown optimizer 'SA'"):
        canonical_name("SA")
