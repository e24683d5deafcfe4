"""Rolling re-planning of one AUV's remaining path (the paper's "rolling path correction").

When an AUV strays from its path or stops making progress along it, the rest of its
route is planned again from where it is, with the global planner on a reduced budget,
and judged by the same independent validator as the first plan. The moving obstacles
are left to the local planner, which sees their prediction every step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario.model import Scenario

__all__ = ["Replan", "replan_remaining"]


@dataclass(frozen=True)
class Replan:
    """A new path for one AUV: samples (S, 3) [m], their times from now (S,) [s]."""

    points: np.ndarray
    t: np.ndarray
    feasible: bool
    total_fitness: float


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
) -> Replan:
    """Plan AUV ``auv`` of ``scenario`` from ``position`` (3,) to its goal, alone."""
    template = scenario.auvs[auv]
    start = tuple(float(c) for c in np.asarray(position, dtype=np.float64))
    single = scenario.model_copy(update={"auvs": [template.model_copy(update={"start": start})]})
    result = plan_fleet(
        single,
        env,
        algorithm=algorithm,
        seed=seed,
        params={"particles": particles, "iterations": iterations},
    )
    path = result.paths[0]
    return Replan(
        np.asarray(path.points),
        np.asarray(path.t),
        result.feasible,
        result.metrics["total_fitness"],
    )
