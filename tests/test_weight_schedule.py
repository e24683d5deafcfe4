"""The time-varying weights of the global objective (§5.2): ``[planner.weights] schedule``.

The schedule must reach the optimizers (their search changes, their memories are scored at
the current weights) and must not reach what is reported (J at progress 1 is the fixed
weights' J, bit for bit).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from auvfleet.environment.build import build_environment
from auvfleet.planning.objectives import penalty_parts, total_fitness
from auvfleet.planning.optimizers import get_optimizer
from auvfleet.planning.optimizers.pso import PSO
from auvfleet.planning.plan import plan_fleet
from auvfleet.planning.problem import FleetPathProblem, problem_from_scenario
from auvfleet.scenario.load import parse_scenario

SMALL_RUN = {"particles": 16, "iterations": 8}
#: Long enough for every optimizer's search to part from the fixed weights' (measured: by
#: iteration 3 at A = 100, the largest amplitude; later at small A, where the penalty of
#: this scene's infeasible plans outweighs what the schedule shifts).
STEERED_RUN = {"particles": 16, "iterations": 20}


def scheduled(text: str, schedule: str = "safety-first", amplitude: float = 2.0) -> str:
    return f'{text}\n[planner.weights]\nschedule = "{schedule}"\namplitude = {amplitude}\n'


@pytest.fixture(scope="module")
def small(small_scenario_text):
    """The small scene, its fixed-weight problem and the same problem under the
    ``safety-first`` schedule with A = 2 and with A = 100."""
    fixed = parse_scenario(small_scenario_text).scenario
    scene = parse_scenario(scheduled(small_scenario_text)).scenario
    strong = parse_scenario(scheduled(small_scenario_text, amplitude=100.0)).scenario
    env = build_environment(fixed)
    problems = [problem_from_scenario(s, env) for s in (fixed, scene, strong)]
    return fixed, scene, env, *problems


def population(problem: FleetPathProblem, n: int = 40) -> np.ndarray:
    return np.random.default_rng(3).uniform(problem.lower, problem.upper, (n, problem.n_var))


def test_the_schedule_moves_weight_from_safety_to_energy_and_ends_at_the_fixed_weights(small):
    _, _, _, fixed, scheduled_problem, _ = small
    X = population(fixed)
    terms, _ = fixed.terms(X)
    s = scheduled_problem.settings
    safety = s.w_threat * terms.threat.sum(axis=1) + s.w_separation * terms.separation
    energy = s.w_energy * terms.energy.sum(axis=1)
    assert np.all(energy > 0) and np.count_nonzero(safety) > 10  # both terms take part
    for t, a in [(0.0, 2.0), (0.5, 1.0), (0.75, 0.5)]:
        # s = 1 + A·(1 − t), e = 1/s: the safety weights (1 + a)-fold, energy's 1/(1 + a).
        expected = total_fitness(terms, fixed.settings, t) + a * safety - a / (1 + a) * energy
        got = total_fitness(terms, s, t)
        np.testing.assert_allclose(got, expected, rtol=1e-12)
        np.testing.assert_allclose(scheduled_problem.evaluate(X, t), expected, rtol=1e-12)
    # At the end of the run the weights are the fixed ones: the same J, bit for bit.
    assert np.array_equal(total_fitness(terms, s, 1.0), total_fitness(terms, fixed.settings, 1.0))
    assert s.schedule_factors(0.0) == (3.0, 1.0 / 3.0) and s.schedule_factors(1.0) == (1.0, 1.0)


def test_the_fixed_schedule_is_base_plus_the_dynamic_penalty(small):
    _, _, _, fixed, _, _ = small
    terms, _ = fixed.terms(population(fixed))
    base, penalty = penalty_parts(terms, fixed.settings)
    for t in (0.0, 0.3, 1.0):
        assert fixed.settings.schedule_factors(t) == (1.0, 1.0)
        assert np.array_equal(
            total_fitness(terms, fixed.settings, t), base + (1.0 + 9.0 * t) * penalty
        )


def test_personal_bests_are_scored_at_the_current_weights(small):
    _, _, _, _, problem, _ = small
    checked = []

    class Watched(PSO):
        def _after_move(self, problem, rng, iteration, X, V):
            # The personal bests, found at earlier weights, were just re-scored at these.
            t = self._progress(iteration)
            np.testing.assert_allclose(
                self._P_best_f, problem.evaluate(self._P_best, t), rtol=1e-12
            )
            checked.append(t)
            return X, V

    Watched(**SMALL_RUN).minimize(problem, np.random.default_rng(0))
    assert len(checked) == SMALL_RUN["iterations"]


# WOA is not among them: it moves by the best-so-far alone, which is kept on the final
# scale, so neither the dynamic penalty nor the weights along the way change its search.
@pytest.mark.parametrize("algorithm", ["imopso", "pso", "ga", "gwo", "boa"])
def test_the_schedule_steers_the_search_and_the_answer_is_scored_at_the_fixed_weights(
    small, algorithm
):
    _, _, _, fixed, _, problem = small
    runs = {}
    for name, p in (("fixed", fixed), ("scheduled", problem)):
        optimizer = get_optimizer(algorithm, **STEERED_RUN)
        runs[name] = optimizer.minimize(p, np.random.default_rng(5))
    # Same seed, same start: only the weights along the way differ, and the search with them.
    assert not np.array_equal(runs["fixed"].history["mean"], runs["scheduled"].history["mean"])
    # The answer's fitness and the best-so-far history are the fixed weights' J.
    r = runs["scheduled"]
    assert r.fun == fixed.evaluate(r.x[None, :], 1.0)[0]
    assert np.all(np.diff(r.history["best"]) <= 0.0)


def test_a_plan_reports_the_fixed_weights_total(small):
    _, scene, env, fixed, _, _ = small
    result = plan_fleet(scene, env, seed=1, params=SMALL_RUN)
    x = result.optimization.x[None, :]
    assert result.metrics["total_fitness"] == fixed.evaluate(x, 1.0)[0]
    assert result.metrics["total_fitness"] == result.optimization.fun


def test_the_settings_reject_an_unknown_schedule(small):
    _, _, _, fixed, _, _ = small
    with pytest.raises(ValueError, match="weight_schedule must be one of fixed, safety-first"):
        dataclasses.replace(fixed.settings, weight_schedule="late")
    with pytest.raises(ValueError, match="weight_amplitude must be >= 0"):
        dataclasses.replace(fixed.settings, weight_amplitude=-1.0)


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ('schedule = "late"', "planner.weights.schedule: must be 'fixed' or 'safety-first'"),
        ("amplitude = -1.0", "planner.weights.amplitude: must be >= 0 (got -1.0)"),
        ("amplitude = 101.0", "planner.weights.amplitude: must be <= 100 (got 101.0)"),
        ('amplitude = "2"', "planner.weights.amplitude: must be a valid number (got '2')"),
    ],
)
def test_a_bad_schedule_setting_exits_2_naming_the_field(
    tmp_path, small_scenario_text, cli, line, message
):
    path = tmp_path / "bad.toml"
    path.write_text(f"{small_scenario_text}\n[planner.weights]\n{line}\n", encoding="utf-8")
    res = cli("scenario", "validate", str(path))
    assert res.returncode == 2
    assert res.stderr.strip() == message
