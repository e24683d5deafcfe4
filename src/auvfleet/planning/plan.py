"""Plan a fleet's global paths with a registered optimizer, score them, judge them.

:func:`plan_fleet` is the one call behind ``auvfleet plan``: it builds the
:class:`~auvfleet.planning.problem.FleetPathProblem` of a scenario, runs the optimizer with
a seeded generator, breaks the best plan down per term and per AUV, and has the independent
validator (:mod:`auvfleet.validation`) decide whether it is feasible. Only the validator's
verdict makes a plan feasible.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from auvfleet.environment.environment import Environment
from auvfleet.planning.objectives import (
    FleetSettings,
    FleetTerms,
    fleet_on_time_grid,
    pair_terms,
    total_fitness,
    weighted_parts,
)
from auvfleet.planning.optimizers import OptimizeResult, get_optimizer, optimizer_parameters
from auvfleet.planning.problem import FleetPathProblem, problem_from_scenario
from auvfleet.scenario.model import Scenario
from auvfleet.scenario.optimizer_params import coerce_param
from auvfleet.validation import Envelope, ValidationReport, validate_fleet


@dataclass
class PlannedPath:
    """One AUV's planned path: its knots, its samples and the time at each sample."""

    auv: str
    knots: np.ndarray  # (D, 3) [m]
    points: np.ndarray  # (S, 3) [m]
    t: np.ndarray  # (S,) [s]


@dataclass
class PlanResult:
    """Everything ``auvfleet plan`` reports about one planning run."""

    scenario: str
    algorithm: str
    seed: int
    params: dict[str, Any]
    feasible: bool
    validation: ValidationReport
    metrics: dict[str, Any]
    per_auv: dict[str, dict[str, Any]]
    optimization: OptimizeResult
    paths: list[PlannedPath] = field(default_factory=list)
    x: np.ndarray | None = None

    @property
    def violations(self):
        return self.validation.violations


def resolve_params(scenario: Scenario, algorithm: str, overrides: dict[str, Any]):
    """The optimizer's parameters: its defaults, then the scenario's
    ``[algorithms.<name>]``, then ``overrides``; ``particles`` and ``iterations`` default to
    the scenario's ``[planner]`` budget.

    Raises
    ------
    ValueError
        Naming an unknown algorithm or parameter, or a value of the wrong type or outside
        the parameter's range (:func:`~auvfleet.scenario.optimizer_params.coerce_param`).
    """
    known = optimizer_parameters(algorithm)  # raises for an unknown algorithm
    params: dict[str, Any] = {
        "particles": scenario.planner.particles,
        "iterations": scenario.planner.iterations,
    }
    from_scenario = dict(scenario.algorithms.get(algorithm, {}))
    for source, values in (("scenario", from_scenario), ("override", overrides)):
        for key, value in values.items():
            where = f"algorithms.{algorithm}.{key}" if source == "scenario" else key
            if key not in known:
                raise ValueError(
                    f"{where}: unknown parameter for {algorithm} "
                    f"(parameters: {', '.join(sorted(known))})"
                )
            params[key] = coerce_param(algorithm, key, value, where)
    return params


def fleet_breakdown(
    problem: FleetPathProblem, paths: np.ndarray, terms: FleetTerms, t_node: np.ndarray
) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    """Fleet metrics and per-AUV metrics of ONE plan (terms with P = 1).

    Pair terms (separation, communication) are split half-and-half between the two AUVs of
    each pair, so per-AUV values add up to the fleet's — ``total_fitness`` included.
    """
    s: FleetSettings = problem.settings
    fleet_total = float(total_fitness(terms, s, 1.0)[0])
    per: dict[str, dict[str, Any]] = {}
    pair_sep, pair_com, min_sep, pair_hard = _pair_terms_by_auv(s, paths[0], t_node[0])
    base, penalty = weighted_parts(
        s,
        terms.length[0],
        terms.energy[0],
        terms.smoothness[0],
        terms.threat[0],
        pair_sep,
        terms.timeliness[0] + pair_com,
        terms.violations[0] + terms.violation_depth[0] + pair_hard,
    )
    own_total = base + s.penalty_factor(1.0) * penalty
    for m, name in enumerate(problem.names):
        own = own_total[m]
        per[name] = {
            "path_length": float(terms.length[0, m]),
            "energy": float(terms.energy[0, m]),
            "smoothness": float(terms.smoothness[0, m]),
            "threat_penalty": float(terms.threat[0, m]),
            "separation": float(pair_sep[m]),
            "communication": float(pair_com[m]),
            "timeliness": float(terms.timeliness[0, m]),
            "total_fitness": float(own),
            "min_clearance": float(terms.min_clearance[0, m]),
            "min_altitude": float(terms.min_altitude[0, m]),
            "min_separation": float(min_sep[m]),
            "arrival_times": float(terms.arrival_time[0, m]),
            "violations": int(terms.violations[0, m]),
        }
    # Each term's share of J, as the weighting adds them up (J = the sum of these).
    factor = s.penalty_factor(1.0)
    hard = (
        float((terms.violations[0] + terms.violation_depth[0]).sum())
        + float(terms.separation_violations[0])
        + float(terms.separation_shortfall[0])
    )
    contributions = {
        "length": s.w_length * float(terms.length[0].sum()),
        "energy": s.w_energy * float(terms.energy[0].sum()),
        "smoothness": s.w_smoothness * float(terms.smoothness[0].sum()),
        "threat": s.w_threat * float(terms.threat[0].sum()),
        "separation": s.w_separation * float(terms.separation[0]),
        "communication": factor * s.mu_soft * float(terms.communication[0]),
        "timeliness": factor * s.mu_soft * float(terms.timeliness[0].sum()),
        "violations": factor * s.mu_violation * hard,
    }
    metrics = {
        "fitness_terms": contributions,
        "path_length": float(terms.length[0].sum()),
        "energy": float(terms.energy[0].sum()),
        "smoothness": float(terms.smoothness[0].sum()),
        "threat_penalty": float(terms.threat[0].sum()),
        "separation": float(terms.separation[0]),
        "communication": float(terms.communication[0]),
        "timeliness": float(terms.timeliness[0].sum()),
        "total_fitness": fleet_total,
        "min_clearance": float(terms.min_clearance[0].min()),
        "min_altitude": float(terms.min_altitude[0].min()),
        "min_separation": float(terms.min_separation[0]),
        "arrival_times": [float(t) for t in terms.arrival_time[0]],
        "violations": int(terms.violations[0].sum()),
    }
    return metrics, per


def _pair_terms_by_auv(s: FleetSettings, paths: np.ndarray, t_node: np.ndarray):
    """Per AUV: half of each of its pairs' separation and communication terms, and its
    closest approach to any other AUV, and half of its pairs' hard separation measure
    (grid points closer than d_safe plus their shortfall) — on the objective's time grid.

    ``paths`` (M, S, 3) and ``t_node`` (M, S) of one plan.
    """
    n_m = paths.shape[0]
    sep = np.zeros(n_m)
    com = np.zeros(n_m)
    closest = np.full(n_m, np.inf)
    hard = np.zeros(n_m)
    if n_m < 2:
        return sep, com, closest, hard
    pos = fleet_on_time_grid(paths, t_node, s.time_samples)
    ref = s.straight_on_time_grid(np.linspace(0.0, t_node.max(), s.time_samples))
    linked = {(int(i), int(j)) for i, j in s.pairs}
    for i in range(n_m):
        for j in range(i + 1, n_m):
            pt = pair_terms(s, pos[i] - pos[j], (i, j) in linked, ref[i] - ref[j])
            for k in (i, j):
                sep[k] += 0.5 * pt.separation
                com[k] += 0.5 * pt.communication
                hard[k] += 0.5 * (pt.close + pt.shortfall)
                closest[k] = min(closest[k], pt.min_separation)
    return sep, com, closest, hard


def full_params(scenario: Scenario, algorithm: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """Every parameter of the optimizer: its defaults, then :func:`resolve_params`'s."""
    return {**optimizer_parameters(algorithm), **resolve_params(scenario, algorithm, overrides)}


def scenario_envelopes(scenario: Scenario, names=None) -> list[Envelope]:
    """Every AUV's flight envelope (of the AUVs ``names``, in that order, when given):
    altitude band with the scenario's tolerance, turning radius and climb at cruise speed."""
    tolerance = scenario.safety.altitude_tolerance
    return [Envelope.of_auv(a, tolerance) for a in _auvs_named(scenario, names)]


def _auvs_named(scenario: Scenario, names=None) -> list:
    """The scenario's AUVs called ``names``, in that order (all of them by default)."""
    if names is None:
        return list(scenario.auvs)
    by_name = {a.name: a for a in scenario.auvs}
    return [by_name[n] for n in names]


def plan_fleet(
    scenario: Scenario,
    env: Environment,
    *,
    algorithm: str | None = None,
    seed: int = 0,
    params: dict[str, Any] | None = None,
    callback=None,
    problem: FleetPathProblem | None = None,
) -> PlanResult:
    """Plan all AUVs of ``scenario`` jointly and judge the result independently.

    Parameters
    ----------
    scenario : Scenario
    env : Environment
        The scenario's resolved environment.
    algorithm : str, optional
        A registered optimizer; the scenario's ``planner.algorithm`` by default.
    seed : int
        Seeds the optimizer's generator; the same seed gives the same plan.
    params : dict, optional
        Optimizer parameters overriding the scenario's (``particles``, ``iterations``, ...).
    callback : callable, optional
        ``callback(iteration, best_fitness)`` after every iteration (progress display).
    problem : FleetPathProblem, optional
        The problem of ``scenario`` in ``env`` when the caller has built it (e.g. with
        predicted moving obstacles, or of some of its AUVs,
        :func:`~auvfleet.planning.problem.problem_for_auvs`: those AUVs are planned and
        judged); :func:`problem_from_scenario` by default.
    """
    algorithm = algorithm or scenario.planner.algorithm
    resolved = resolve_params(scenario, algorithm, params or {})
    optimizer = get_optimizer(algorithm, **resolved)
    if problem is None:
        problem = problem_from_scenario(scenario, env)
    rng = np.random.default_rng(seed)
    result = optimizer.minimize(problem, rng, callback=callback)

    return judge_plan(
        scenario,
        env,
        problem,
        result.x,
        algorithm=algorithm,
        seed=seed,
        params=resolved,
        optimization=result,
    )


def judge_plan(
    scenario: Scenario,
    env: Environment,
    problem: FleetPathProblem,
    x: np.ndarray,
    *,
    algorithm: str,
    seed: int,
    params: dict[str, Any],
    optimization: OptimizeResult,
) -> PlanResult:
    """Score the plan ``x`` (n_var,) of ``problem`` per term and per AUV and have the
    independent validator judge it: the :class:`PlanResult` of :func:`plan_fleet`, for a
    decision vector from any planner (a point of a Pareto front, a ``plan.json`` read
    back). The AUVs judged are the problem's (``problem.names``)."""
    X = np.asarray(x, dtype=np.float64)[None, :]
    paths = problem.paths(X)
    terms, t_node = problem.terms(X)
    metrics, per_auv = fleet_breakdown(problem, paths, terms, t_node)
    ctrl = problem.control_points(X)[0]
    report = validate_fleet(
        env,
        list(ctrl),
        problem.settings.speeds,
        problem.names,
        problem.settings.d_safe,
        envelopes=scenario_envelopes(scenario, problem.names),
        unflyable_violations=scenario.planner.enforce_flyability,
    )
    metrics["flyable"] = all(f["ok"] for f in report.flyable.values())
    for name, values in report.flyable.items():
        per_auv[name]["flyable"] = dict(values)
    delta = scenario.safety.delta_min
    for auv in _auvs_named(scenario, problem.names):
        exact = report.per_auv[auv.name]
        entered = []
        if exact["min_clearance"] < delta:
            entered.append(f"{exact['min_clearance']:.2f} m from a solid (δ_min {delta:g} m)")
        if exact["min_altitude"] < auv.altitude[0]:
            entered.append(
                f"{exact['min_altitude']:.2f} m above the seabed (band from {auv.altitude[0]:g} m)"
            )
        per_auv[auv.name]["threat_band"] = entered
    # The dense, exact figures of the validator are the ones reported for safety margins.
    metrics["min_clearance"] = float(report.min_clearance)
    metrics["min_altitude"] = float(report.min_altitude)
    metrics["min_separation"] = float(report.min_separation)
    for name, values in report.per_auv.items():
        per_auv[name]["min_clearance"] = float(values["min_clearance"])
        per_auv[name]["min_altitude"] = float(values["min_altitude"])
    knots = problem.knots(X)[0]
    planned = [
        PlannedPath(name, knots[m], paths[0, m], t_node[0, m])
        for m, name in enumerate(problem.names)
    ]
    return PlanResult(
        scenario=scenario.name,
        algorithm=algorithm,
        seed=seed,
        params=params,
        feasible=bool(report.feasible),
        validation=report,
        metrics=metrics,
        per_auv=per_auv,
        optimization=optimization,
        paths=planned,
        x=X[0].copy(),
    )
