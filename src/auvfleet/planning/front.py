"""A Pareto front of fleet plans, every point judged by the validator (``auvfleet pareto``).

:func:`pareto_fleet` runs a multi-objective planner (:mod:`.optimizers.mo_base`) on the
scenario's :class:`~auvfleet.planning.multiobjective.MultiObjectiveFleetProblem`, makes of
every point of its front a full :class:`~auvfleet.planning.plan.PlanResult` (metrics per
term and per AUV, the independent validator's verdict, as ``auvfleet plan`` reports one
plan), measures the hypervolume of the points the validator passes and applies the pick
rules (:mod:`.pareto`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from auvfleet.environment.environment import Environment
from auvfleet.planning.multiobjective import DEFAULT_OBJECTIVES, MultiObjectiveFleetProblem
from auvfleet.planning.optimizers import FrontResult, OptimizeResult, get_mo_optimizer
from auvfleet.planning.optimizers.mo_base import mo_parameters
from auvfleet.planning.pareto import hypervolume, pick_index, reference_point
from auvfleet.planning.plan import PlanResult, judge_plan
from auvfleet.planning.problem import problem_from_scenario
from auvfleet.scenario.model import Scenario

__all__ = ["ParetoResult", "pareto_fleet", "pick_rules", "resolve_mo_params"]

DEFAULT_MO_ALGORITHM = "mo-imopso"


@dataclass
class ParetoResult:
    """A front and its plans.

    Attributes
    ----------
    front : FrontResult
        The planner's points, sorted by the first objective.
    plans : list of PlanResult
        One per point, in the same order; ``plan.feasible`` is the validator's verdict.
    reference_point : numpy.ndarray or None
        The hypervolume's reference point (:func:`~.pareto.reference_point` of the feasible
        points), None when no point is feasible.
    hypervolume : float
        Of the feasible points against ``reference_point``, in the objectives' units
        multiplied (0 when none is feasible).
    picks : dict of str to int
        Point index per pick rule (:func:`pick_rules`), among the feasible points when
        there are any.
    """

    scenario: str
    algorithm: str
    seed: int
    params: dict[str, Any]
    front: FrontResult
    plans: list[PlanResult]
    reference_point: np.ndarray | None
    hypervolume: float
    picks: dict[str, int]

    @property
    def objectives(self) -> tuple[str, ...]:
        return self.front.objectives

    @property
    def feasible(self) -> np.ndarray:
        """(n,) the validator's verdict per point."""
        return np.array([p.feasible for p in self.plans], dtype=bool)


def pick_rules(objectives) -> tuple[str, ...]:
    """The pick rules for these objectives: knee, weighted and min-<objective>."""
    return ("knee", "weighted", *(f"min-{o}" for o in objectives))


def resolve_mo_params(scenario: Scenario, algorithm: str, overrides: dict[str, Any]):
    """The planner's parameters: ``particles`` and ``iterations`` from the scenario's
    ``[planner]`` budget, then ``overrides``.

    Raises
    ------
    ValueError
        For an unknown planner or parameter.
    """
    known = mo_parameters(algorithm)
    params = {"particles": scenario.planner.particles, "iterations": scenario.planner.iterations}
    for key, value in overrides.items():
        if key not in known:
            raise ValueError(
                f"{key}: unknown parameter for {algorithm} (parameters: {', '.join(known)})"
            )
        params[key] = value
    return params


def pareto_fleet(
    scenario: Scenario,
    env: Environment,
    *,
    algorithm: str = DEFAULT_MO_ALGORITHM,
    seed: int = 0,
    objectives=DEFAULT_OBJECTIVES,
    params: dict[str, Any] | None = None,
) -> ParetoResult:
    """Plan the fleet of ``scenario`` as a Pareto front and judge every point.

    Parameters
    ----------
    scenario, env
        The scenario and its resolved environment.
    algorithm : str
        A multi-objective planner: ``mo-imopso`` (default), ``nsga2`` or ``mopso-cd``.
    seed : int
        Seeds the planner's generator.
    objectives : sequence of str or str
        Objective names (:data:`~auvfleet.planning.multiobjective.OBJECTIVES`).
    params : dict, optional
        Planner parameters (``particles``, ``iterations``, ``seeding``, ...).
    """
    resolved = resolve_mo_params(scenario, algorithm, params or {})
    planner = get_mo_optimizer(algorithm, **resolved)
    problem = problem_from_scenario(scenario, env)
    mo = MultiObjectiveFleetProblem(problem, objectives)
    front = planner.solve(mo, np.random.default_rng(seed))
    order = np.lexsort(front.F.T[::-1])
    front.X, front.F, front.cv, front.J = (a[order] for a in (front.X, front.F, front.cv, front.J))
    history = {k: front.history[k] for k in ("best", "mean", "diversity")}
    plans = []
    for k, x in enumerate(front.X):
        opt = OptimizeResult(
            x=x,
            fun=float(front.J[k]),
            success=bool(np.isfinite(front.J[k])),
            message=f"point {k} of the Pareto front of {algorithm}",
            nit=planner.iterations,
            nfev=front.nfev,
            history=history,
            elapsed_s=front.elapsed_s,
            stop_iteration=planner.iterations,
            algorithm=algorithm,
            params=resolved,
        )
        plans.append(
            judge_plan(
                scenario,
                env,
                problem,
                x,
                algorithm=algorithm,
                seed=seed,
                params=resolved,
                optimization=opt,
            )
        )
    feasible = np.array([p.feasible for p in plans], dtype=bool)
    ref, hv = None, 0.0
    if feasible.any():
        ref = reference_point(front.F[feasible])
        hv = hypervolume(front.F[feasible], ref)
    among = np.flatnonzero(feasible) if feasible.any() else np.arange(len(plans))
    picks = {}
    if among.size:
        for rule in pick_rules(front.objectives):
            i = pick_index(rule, front.F[among], front.objectives, front.J[among])
            picks[rule] = int(among[i])
    return ParetoResult(
        scenario=scenario.name,
        algorithm=algorithm,
        seed=seed,
        params=resolved,
        front=front,
        plans=plans,
        reference_point=ref,
        hypervolume=hv,
        picks=picks,
    )
