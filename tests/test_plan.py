"""plan_fleet: the validator's verdict is the plan's verdict, whatever the optimizer says."""

from __future__ import annotations

import re

import numpy as np
import pytest

from auvfleet.environment.build import build_environment
from auvfleet.planning import plan as plan_module
from auvfleet.planning.optimizers import OptimizeResult, get_optimizer
from auvfleet.planning.plan import plan_fleet, resolve_params
from auvfleet.scenario.load import ScenarioError, parse_scenario


@pytest.fixture(scope="module")
def small(small_scenario_text):
    scenario = parse_scenario(small_scenario_text).scenario
    return scenario, build_environment(scenario)


class StraightLineOptimizer:
    """Returns the knots of each AUV's straight start → goal line, claiming success."""

    def __init__(self, **params):
        self.params = params

    def minimize(self, problem, rng, callback=None):
        s = problem.settings
        u = np.linspace(0, 1, problem.model.n_knots + 2)[1:-1, None]
        knots = s.starts[:, None, :] + u * (s.goals - s.starts)[:, None, :]
        x = knots.reshape(-1)
        history = {k: np.zeros(1) for k in ("best", "mean", "diversity")}
        return OptimizeResult(
            x=x,
            fun=0.0,
            success=True,
            message="claims success",
            nit=0,
            nfev=1,
            history=history,
            elapsed_s=0.0,
            stop_iteration=0,
            algorithm="straight",
            params={},
        )


def test_a_colliding_plan_is_never_a_success(small, monkeypatch):
    scenario, env = small
    monkeypatch.setattr(plan_module, "get_optimizer", lambda name, **p: StraightLineOptimizer())
    result = plan_fleet(scenario, env, algorithm="pso", seed=0)
    # AUV 'a' flies straight through the cylinder 'sonar-1': the optimizer's claim of success
    # does not make the plan feasible.
    assert result.optimization.success
    assert not result.feasible
    kinds = {(v.auv, v.kind) for v in result.violations}
    assert ("a", "inside_solid") in kinds
    assert result.metrics["min_clearance"] < 0


def test_plan_is_deterministic_and_budgeted(small):
    scenario, env = small
    a = plan_fleet(scenario, env, algorithm="ga", seed=4, params={"particles": 20, "iterations": 8})
    b = plan_fleet(scenario, env, algorithm="ga", seed=4, params={"particles": 20, "iterations": 8})
    np.testing.assert_array_equal(a.x, b.x)
    assert a.metrics == b.metrics and a.optimization.nfev == 20 * 9 + 1
    # Per-AUV pair terms are split half-and-half, so they add up to the fleet's.
    for key in ("path_length", "energy", "separation", "communication", "total_fitness"):
        total = sum(per[key] for per in a.per_auv.values())
        assert total == pytest.approx(a.metrics[key], rel=1e-9, abs=1e-9)


@pytest.mark.parametrize(
    ("key", "toml", "value", "problem"),
    [
        ("w", "1e9", 1e9, "1e+09 is outside the allowed range [0, 1]"),
        ("c1", '"x"', "x", "expected a number, got 'x'"),
        ("particles", "1.5", 1.5, "expected an integer, got 1.5"),
        ("seeding", '"voronoi"', "voronoi", "'voronoi' is not allowed (one of uniform, channels)"),
    ],
)
def test_a_value_is_judged_alike_wherever_it_is_set(small_scenario_text, key, toml, value, problem):
    with pytest.raises(ScenarioError) as bad_file:
        parse_scenario(small_scenario_text + f"\n[algorithms.pso]\n{key} = {toml}\n")
    assert f"algorithms.pso.{key}: {problem}" in bad_file.value.problems
    scenario = parse_scenario(small_scenario_text).scenario
    with pytest.raises(ValueError, match=re.escape(f"{key}: {problem}")):
        resolve_params(scenario, "pso", {key: value})
    with pytest.raises(ValueError, match=re.escape(f"parameter {key!r} of pso: {problem}")):
        get_optimizer("pso", **{key: value})


def test_values_take_the_parameter_s_type(small_scenario_text):
    text = small_scenario_text + "\n[algorithms.pso]\nw = 1\n"
    params = resolve_params(parse_scenario(text).scenario, "pso", {"particles": 20.0})
    assert params["w"] == 1.0 and isinstance(params["w"], float)
    assert params["particles"] == 20 and isinstance(params["particles"], int)


def test_parameters_resolve_in_order(small_scenario_text):
    text = small_scenario_text + "\n[algorithms.pso]\nw = 0.5\nc1 = 1.2\n"
    scenario = parse_scenario(text).scenario
    params = resolve_params(scenario, "pso", {"c1": 1.7})
    assert params["w"] == 0.5 and params["c1"] == 1.7
    assert params["particles"] == scenario.planner.particles
    with pytest.raises(ValueError, match=r"algorithms\.pso\.bogus: unknown parameter"):
        resolve_params(parse_scenario(text + "bogus = 1\n").scenario, "pso", {})


def test_imopso_stops_when_it_converges_and_plan_json_says_so(tmp_path, small_scenario_text, cli):
    """§5.6: the run ends where the convergence test fires; plan.json's iterations and
    evaluations count what was spent, and the console says it stopped."""
    import json

    path = tmp_path / "s.toml"
    path.write_text(small_scenario_text)
    budget = ("--param", "particles=20", "--param", "iterations=600")
    done = cli("plan", path, "--algorithm", "imopso", *budget, "--out", tmp_path / "stop")
    assert done.returncode == 0, done.stderr
    plan = json.loads((tmp_path / "stop" / "plan.json").read_text())
    assert plan["stop_iteration"] == plan["iterations"] < 600
    assert plan["evaluations"] == 20 * (plan["iterations"] + 1) + 1
    assert len(plan["history"]["best"]) == plan["iterations"] + 1
    assert f"stopped: convergence test fired at iteration {plan['iterations']}" in done.stdout
    # Off, the same run spends its whole budget and says the test fired on the way.
    off = ("--param", "stop_on_convergence=false")
    done = cli("plan", path, "--algorithm", "imopso", *budget, *off, "--out", tmp_path / "full")
    full = json.loads((tmp_path / "full" / "plan.json").read_text())
    assert full["iterations"] == 600 and full["stop_iteration"] == plan["stop_iteration"]
    assert "the run went on" in done.stdout
