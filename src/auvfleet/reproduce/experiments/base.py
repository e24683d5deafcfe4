"""What every experiment shares: the reproduction's setup, the experiment's interface,
and the helpers that read plans and convergence curves out of stored results.

An experiment lists the tasks it needs (:meth:`Experiment.specs`) and turns their stored
results into tables and findings (:meth:`Experiment.summarise`, pure: the same results
give the same tables); its figures are drawn apart, by :mod:`auvfleet.reproduce.figures`,
from what :meth:`Experiment.summarise` leaves in :attr:`Section.data`. Nothing here draws,
so making the tables never imports matplotlib.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from auvfleet.planning.convergence import convergence_bands
from auvfleet.scenario.load import LoadedScenario

from ..sections import Section, Table
from ..store import StoredTask
from ..tasks import TaskSpec, scenario_digest

__all__ = [
    "ALGORITHMS",
    "METRIC_TITLES",
    "NAMES",
    "Experiment",
    "Results",
    "Setup",
    "arm_plans",
    "best_curves",
    "curves_table",
]

ALGORITHMS = ("ga", "boa", "gwo", "woa", "pso", "imopso")
NAMES = {a: a.upper() for a in ALGORITHMS}

METRIC_TITLES = {
    "path_length": "path length [m]",
    "energy": "energy",
    "smoothness": "smoothness [rad]",
    "threat_penalty": "threat penalty",
    "total_fitness": "total fitness",
}


@dataclass(frozen=True)
class Setup:
    """What every experiment of one reproduction shares.

    Attributes
    ----------
    loaded : LoadedScenario
    seeds : tuple of int
    particles, iterations : int or None
        A reduced (or enlarged) budget for every planning run; None keeps each
        experiment's own (the scenario's ``[planner]`` budget, Table 2's N = 100,
        T_max = 50 for the sensitivity study).
    """

    loaded: LoadedScenario
    seeds: tuple[int, ...]
    particles: int | None = None
    iterations: int | None = None

    @cached_property
    def digest(self) -> str:
        # Every spec carries it; hashing the scenario once per reproduction is enough.
        return scenario_digest(self.loaded)

    def budget(self, particles: int | None = None, iterations: int | None = None) -> dict:
        out: dict[str, int] = {}
        p = self.particles or particles
        t = self.iterations or iterations
        if p:
            out["particles"] = int(p)
        if t:
            out["iterations"] = int(t)
        return out

    def resolved_budget(self, particles=None, iterations=None) -> tuple[int, int]:
        b = self.budget(particles, iterations)
        plan = self.loaded.scenario.planner
        return b.get("particles", plan.particles), b.get("iterations", plan.iterations)

    def spec(self, kind: str, algorithm: str, seed: int, params: Mapping[str, Any]) -> TaskSpec:
        return TaskSpec.make(kind, algorithm, seed, dict(params), self.digest)

    @property
    def seeds_text(self) -> str:
        s = self.seeds
        return f"seed {s[0]}" if len(s) == 1 else f"seeds {s[0]}…{s[-1]} ({len(s)} runs)"

    def describe(self, particles=None, iterations=None) -> str:
        n, t = self.resolved_budget(particles, iterations)
        return (
            f"scenario `{self.loaded.scenario.name}`, {n} particles × {t} iterations, "
            f"{self.seeds_text}"
        )


Results = Mapping[TaskSpec, StoredTask]


class Experiment:
    """One experiment of the paper's §6: the tasks it needs, and its tables and findings."""

    name = ""
    title = ""

    def specs(self, setup: Setup) -> list[TaskSpec]:
        raise NotImplementedError

    def summarise(self, setup: Setup, results: Results) -> Section:
        raise NotImplementedError


# --- helpers ---------------------------------------------------------------------------


def arm_plans(setup: Setup, results: Results, kind: str, algorithm: str, params) -> list[dict]:
    """The plan summaries of one arm over the seeds, in seed order."""
    out = []
    for seed in setup.seeds:
        r = results[setup.spec(kind, algorithm, seed, params)].result
        out.append(r["plan"])
    return out


def best_curves(plans: Sequence[dict]) -> np.ndarray:
    """Best-so-far histories of runs as an array (n_runs, n_iterations)."""
    n = max(len(p["history_best"]) for p in plans)
    a = np.full((len(plans), n), np.nan)
    for i, p in enumerate(plans):
        h = np.asarray(p["history_best"], dtype=np.float64)
        a[i, : h.size] = h
        a[i, h.size :] = h[-1]  # a run that stopped early keeps its last best
    return a


def curves_table(name: str, title: str, label_key: str, curves) -> Table:
    """CSV of convergence bands: per curve label and iteration the median and quartiles."""
    rows = []
    for label, c in curves.items():
        med, lo, hi = convergence_bands(c)
        rows += [[label, i, float(med[i]), float(lo[i]), float(hi[i])] for i in range(med.size)]
    cols = [label_key, "iteration", "median_best", "q25_best", "q75_best"]
    return Table(name, title, cols, rows, [], [])
