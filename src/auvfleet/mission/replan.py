"""Rolling re-planning of one AUV's remaining path (the paper's "rolling path correction").

When an AUV strays from its path, stops making progress along it, or its remaining route
is predicted to meet a moving obstacle, the rest of its route is planned again from where
it is, with the global planner on a reduced budget, and judged by the same independent
validator as the first plan. The re-plan is given the moving obstacles' forecast over its
horizon (the ARIMA + physics blend the DWA uses, :mod:`auvfleet.mission.tracking`) as
time-dependent obstacles of the planning problem (:mod:`auvfleet.planning.moving`):
IMOPSO's boundary injection routes its channel particles round the predicted footprints
(the paper's prediction–correction, §3.1.3), every candidate is scored against the
forecast at its own sample times, and the validator checks the winner against the
predicted tracks. Between an AUV's successive re-plans the channel-score weights adapt
by the paper's rule w ← w − η·∂J/∂w (:func:`adapt_replan_weights`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auvfleet._polyline import arc_length, points_at
from auvfleet.planning.channel_injection import (
    DEFAULT_WEIGHTS,
    adapt_weights,
    route_through_channels,
)
from auvfleet.planning.moving import PredictedObstacles
from auvfleet.planning.plan import PlanResult, judge_plan, plan_fleet
from auvfleet.planning.problem import FleetPathProblem, problem_for_auvs
from auvfleet.scenario.model import Scenario
from auvfleet.validation import ObstacleTracks, validate_trajectories

__all__ = ["Replan", "adapt_replan_weights", "replan_remaining"]

# Channel particles the weight adaptation scores per weight setting, and the seed of
# their draws (common random numbers: the finite differences compare like with like).
_ADAPT_PARTICLES = 8
_ADAPT_SEED = 20250


@dataclass(frozen=True)
class Replan:
    """A new path for one AUV: samples (S, 3) [m], their times from now (S,) [s].

    ``predicted_conflicts`` counts the validator's findings against the forecast (a
    feasible re-plan has none); ``weights`` are the channel-score weights it used.
    """

    points: np.ndarray
    t: np.ndarray
    feasible: bool
    total_fitness: float
    predicted_conflicts: int = 0
    weights: tuple[float, ...] = DEFAULT_WEIGHTS
    problem: FleetPathProblem | None = None


def replan_remaining(
    scenario: Scenario,
    env,
    auv: int,
    position,
    *,
    algorithm: str,
    seed: int,
    particles: int,
    iterations: int,
    forecast: PredictedObstacles | None = None,
    weights=DEFAULT_WEIGHTS,
    route=None,
) -> Replan:
    """Plan AUV ``auv`` of ``scenario`` from ``position`` (3,) to its goal, alone.

    Parameters
    ----------
    forecast : PredictedObstacles, optional
        The moving obstacles predicted from now over the re-plan's horizon; None plans
        against the static scene only.
    weights : sequence of 3 float
        Channel-score weights (w1, w2, w3) of the boundary injection.
    route : array_like, shape (S, 3), optional
        The rest of the route the AUV was following [m].

    Notes
    -----
    The optimizer's plan is compared with two plain ones, judged the same way: straight
    to the goal, and back onto the rest of ``route`` (its shape through the problem's
    knots). The re-plan is the best of the three — feasible first, then the least
    fitness. On a reduced budget over a short remaining route, the optimizer's swarm,
    spread over the whole domain, returned paths 300–500 m long for 12–35 m to go in open
    water (docs/decisions.md, "A re-plan no worse than the plain ways on").
    """
    name = scenario.auvs[auv].name
    start = np.asarray(position, dtype=np.float64).reshape(1, 3)
    problem = problem_for_auvs(
        scenario, env, [auv], starts=start, moving=forecast, channel_weights=weights
    )
    result = plan_fleet(
        scenario,
        env,
        algorithm=algorithm,
        seed=seed,
        params={"particles": particles, "iterations": iterations},
        problem=problem,
    )
    for x in _plain_candidates(problem, start[0], route):
        plain = judge_plan(
            scenario,
            env,
            problem,
            x,
            algorithm=result.algorithm,
            seed=seed,
            params=result.params,
            optimization=result.optimization,
        )
        if _rank(plain) < _rank(result):
            result = plain
    path = result.paths[0]
    conflicts = 0
    if forecast is not None and forecast.radii.size:
        conflicts = predicted_conflicts(env, path.t, path.points, name, forecast)
    return Replan(
        np.asarray(path.points),
        np.asarray(path.t),
        result.feasible and conflicts == 0,
        result.metrics["total_fitness"],
        conflicts,
        tuple(problem.channel_weights),
        problem,
    )


def _rank(plan: PlanResult) -> tuple[bool, float]:
    """Feasible plans first, then the least total fitness."""
    return (not plan.feasible, float(plan.metrics["total_fitness"]))


def _plain_candidates(problem: FleetPathProblem, start: np.ndarray, route) -> list[np.ndarray]:
    """Decision vectors of a one-AUV ``problem`` whose knots lie evenly along the straight
    line to the goal and, when ``route`` (S, 3) is given, along the polyline from
    ``start`` onto it (by arc length)."""
    goal = np.asarray(problem.settings.goals[0], dtype=np.float64)
    f = np.arange(1, problem.model.n_knots + 1) / (problem.model.n_knots + 1)
    lines = [np.stack([start, goal])]
    if route is not None and len(route) > 1:
        lines.append(np.vstack([start[None], np.asarray(route, dtype=np.float64)]))
    out = []
    for line in lines:
        arc = arc_length(line)
        if arc[-1] <= 0.0:
            continue
        knots = points_at(line, arc, f * arc[-1])
        out.append(np.clip(knots.ravel(), problem.lower, problem.upper))
    return out


def predicted_conflicts(env, t, points, name: str, forecast: PredictedObstacles) -> int:
    """The independent validator's count of places where the timed path (t, points)
    comes within radius + margin of a predicted obstacle centre, over the forecast."""
    seen = np.isfinite(forecast.observed[:, 0])
    if not seen.any():
        return 0
    times = np.concatenate([[0.0], forecast.times])
    centres = np.concatenate([forecast.observed[None], forecast.centres])[:, seen]
    names = tuple(forecast.name(j) for j in np.flatnonzero(seen))
    tracks = ObstacleTracks(times, centres, forecast.radii[seen] + forecast.margin, names)
    inside = np.asarray(t) <= forecast.horizon
    report = validate_trajectories(
        env, [(np.asarray(t)[inside], np.asarray(points)[inside])], [name], 1.0, obstacles=tracks
    )
    return sum(1 for v in report.violations if v.kind == "dynamic_obstacle")


def adapt_replan_weights(problem: FleetPathProblem, weights, eta: float) -> np.ndarray:
    """The channel-score weights for this AUV's next re-plan (§3.1.3): one step of
    w ← w − η·∂J/∂w (:func:`~auvfleet.planning.channel_injection.adapt_weights`) on ``problem``,
    the re-plan just made.

    J(w) is the expected fitness (length, energy, safety and the rest of the objective)
    of the channel particles weights w inject, each weighted by how strongly the score
    S_w of its channel points ranks it: Σ_i softmax(S_w,i / s)·J_i, s the spread of the
    scores. **Decision:** the best J_i alone is flat in w — the injection routes a
    particle through every ridge whatever the weights, so small changes of w change which
    ridge ranks first, not which particles exist — and its finite differences are zero;
    the score-weighted mean moves with every weight.
    """

    def quality(w) -> float:
        rng = np.random.default_rng(_ADAPT_SEED)
        injection = route_through_channels(problem, _ADAPT_PARTICLES, rng, tuple(w))
        routed = injection.routed.any(axis=1)
        if not routed.any():
            return 0.0  # no channel: nothing for the weights to act on
        fitness = problem.evaluate(injection.X[routed])
        score = np.nanmean(injection.scores[routed].reshape(int(routed.sum()), -1), axis=1)
        z = (score - score.max()) / max(float(score.std()), 1e-9)
        p = np.exp(z) / np.exp(z).sum()
        return float(p @ fitness)

    return adapt_weights(weights, quality, eta=eta)
