"""Shared by the planning benchmarks: run an optimizer over seeds and summarise."""

from __future__ import annotations

import statistics
from dataclasses import dataclass

import numpy as np
from scipy import stats

from auvfleet.environment.build import build_environment
from auvfleet.planning.optimizers import equal_budget_params
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario import load_scenario


@dataclass
class Run:
    seed: int
    feasible: bool
    total_fitness: float
    path_length: float
    energy: float
    smoothness: float
    threat_penalty: float
    stop_iteration: int
    elapsed_s: float


def default_setup(name: str = "default"):
    scenario = load_scenario(name).scenario
    return scenario, build_environment(scenario)


def run_seeds(scenario, env, algorithm: str, seeds, params=None) -> list[Run]:
    runs = []
    for seed in seeds:
        # Compared at equal budgets: no run stops at convergence.
        params = {**equal_budget_params(algorithm), **(params or {})}
        r = plan_fleet(scenario, env, algorithm=algorithm, seed=seed, params=params)
        m = r.metrics
        runs.append(
            Run(
                seed=seed,
                feasible=r.feasible,
                total_fitness=m["total_fitness"],
                path_length=m["path_length"],
                energy=m["energy"],
                smoothness=m["smoothness"],
                threat_penalty=m["threat_penalty"],
                stop_iteration=r.optimization.stop_iteration,
                elapsed_s=r.optimization.elapsed_s,
            )
        )
    return runs


def median_iqr(values) -> str:
    v = np.asarray(values, dtype=float)
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return f"{med:,.1f} [{q1:,.1f}, {q3:,.1f}]"


def mean_std(values) -> str:
    v = np.asarray(values, dtype=float)
    return f"{v.mean():,.2f} ± {v.std(ddof=1):,.2f}"


def paired_p(a: list[Run], b: list[Run], field: str = "total_fitness") -> float:
    """Two-sided Wilcoxon signed-rank p-value on paired seeds (nan if identical)."""
    x = np.array([getattr(r, field) for r in a])
    y = np.array([getattr(r, field) for r in b])
    if np.allclose(x, y):
        return float("nan")
    return float(stats.wilcoxon(x, y).pvalue)


def median_of(runs: list[Run], field: str) -> float:
    return statistics.median(getattr(r, field) for r in runs)
