"""Multi-objective planners: their result, their budget and their registry (issue 16).

Beside the scalar registry of :mod:`.base` (``get_optimizer``), the multi-objective
planners — ``mo-imopso`` (:mod:`.mo_imopso`), ``nsga2`` and ``mopso-cd`` (pymoo,
:mod:`.pymoo_peers`) — are registered here by name and built with
:func:`get_mo_optimizer`. Each solves a
:class:`~auvfleet.planning.multiobjective.MultiObjectiveFleetProblem` and returns a
:class:`FrontResult`: its non-dominated plans under constraint-domination.

Budget: ``particles × (iterations + 1)`` evaluations, the same as a scalar run of the same
size (docs/decisions.md, "Budget"); the problem counts them (``problem.nfev``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from auvfleet.planning.pareto import non_dominated
from auvfleet.scenario.optimizer_params import SEEDINGS

from .base import _constructor_defaults
from .seeding import channel_seeded_population

__all__ = [
    "FrontResult",
    "MultiObjectiveOptimizer",
    "get_mo_optimizer",
    "mo_available",
    "mo_parameters",
    "register_mo",
]


@dataclass
class FrontResult:
    """The plans a multi-objective planner returns.

    Attributes
    ----------
    X : numpy.ndarray, shape (n, n_var)
        Decision vectors of the front's plans.
    F : numpy.ndarray, shape (n, k)
        Their objectives (names in ``objectives``).
    cv : numpy.ndarray, shape (n,)
        Their constraint violation (0: the planner counts them feasible).
    J : numpy.ndarray, shape (n,)
        Their weighted sum at the final penalty.
    objectives : tuple of str
    nfev : int
        Evaluations used by the run.
    history : dict of str to numpy.ndarray
        Per iteration 0 … T: ``best`` (least J evaluated so far), ``mean`` (mean finite J
        of the iteration's candidates), ``diversity`` (their mean box-normalised distance to
        their centroid), ``front_size``.
    elapsed_s : float
    algorithm : str
    params : dict
    """

    X: np.ndarray
    F: np.ndarray
    cv: np.ndarray
    J: np.ndarray
    objectives: tuple[str, ...]
    nfev: int
    history: dict[str, np.ndarray] = field(repr=False)
    elapsed_s: float
    algorithm: str
    params: dict[str, Any]


class MultiObjectiveOptimizer:
    """Base of the multi-objective planners: budget, seeding and the run's record.

    Parameters
    ----------
    particles : int, default 100
        Population (swarm) size P.
    iterations : int, default 100
        Iterations T after the initial population.
    seeding : {"uniform", "channels"}
        The initial population (:mod:`.seeding`): uniform in the box, or IMOPSO's
        channel-seeded swarm.

    Subclasses implement :meth:`_run`, which returns the decision vectors of the plans
    they report (their archive or final non-dominated set); :meth:`solve` evaluates
    nothing more than the budget and keeps of them the non-dominated ones.
    """

    name: ClassVar[str] = ""

    def __init__(self, *, particles: int = 100, iterations: int = 100, seeding: str = "uniform"):
        if seeding not in SEEDINGS:
            raise ValueError(f"seeding must be one of {', '.join(SEEDINGS)}, got {seeding!r}")
        if int(particles) != particles or particles < 4:
            raise ValueError(f"particles must be an integer >= 4, got {particles!r}")
        if int(iterations) != iterations or iterations < 0:
            raise ValueError(f"iterations must be a non-negative integer, got {iterations!r}")
        self.particles = int(particles)
        self.iterations = int(iterations)
        self.seeding = seeding

    @property
    def budget(self) -> int:
        """Evaluations of a run: particles × (iterations + 1)."""
        return self.particles * (self.iterations + 1)

    def get_params(self) -> dict[str, Any]:
        """Constructor parameters of this instance."""
        return {key: getattr(self, key) for key in _constructor_defaults(type(self))}

    def initial_population(self, problem, rng: np.random.Generator) -> np.ndarray:
        """(P, n_var) initial decision vectors, per ``seeding``."""
        lo, hi = np.asarray(problem.lower), np.asarray(problem.upper)
        if self.seeding == "channels":
            return channel_seeded_population(problem.problem, self.particles, lo, hi, rng)
        return rng.uniform(lo, hi, (self.particles, problem.n_var))

    def solve(self, problem, rng: np.random.Generator) -> FrontResult:
        """Run on ``problem`` (a ``MultiObjectiveFleetProblem``) with generator ``rng``."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator")
        start = time.perf_counter()
        problem.nfev = 0
        self._history: dict[str, list[float]] = {
            "best": [],
            "mean": [],
            "diversity": [],
            "front_size": [],
        }
        self._best_J = np.inf
        self._span = np.where(problem.upper > problem.lower, problem.upper - problem.lower, 1.0)
        X, F, cv, J = self._run(problem, rng)
        nfev = problem.nfev
        keep = non_dominated(F, cv)
        return FrontResult(
            X=X[keep],
            F=F[keep],
            cv=cv[keep],
            J=J[keep],
            objectives=problem.objectives,
            nfev=nfev,
            history={k: np.asarray(v, dtype=float) for k, v in self._history.items()},
            elapsed_s=time.perf_counter() - start,
            algorithm=self.name,
            params=self.get_params(),
        )

    def _run(self, problem, rng):
        """Return ``(X, F, cv, J)`` of the plans the algorithm reports."""
        raise NotImplementedError

    def _record(self, X: np.ndarray, J: np.ndarray, front_size: int) -> None:
        """One iteration's entry of the history (see :class:`FrontResult`)."""
        finite = J[np.isfinite(J)]
        if finite.size:
            self._best_J = min(self._best_J, float(finite.min()))
        Z = (X - X.mean(axis=0)) / self._span
        self._history["best"].append(self._best_J)
        self._history["mean"].append(float(finite.mean()) if finite.size else np.nan)
        self._history["diversity"].append(float(np.linalg.norm(Z, axis=1).mean()))
        self._history["front_size"].append(float(front_size))


_MO_REGISTRY: dict[str, type[MultiObjectiveOptimizer]] = {}


def register_mo(cls):
    """Class decorator: add a multi-objective planner to the registry by its ``name``."""
    if not (isinstance(cls, type) and issubclass(cls, MultiObjectiveOptimizer)) or not cls.name:
        raise TypeError(f"register_mo expects a named MultiObjectiveOptimizer, got {cls!r}")
    _constructor_defaults(cls)
    _MO_REGISTRY[cls.name] = cls
    return cls


def mo_available() -> list[str]:
    """Names of the registered multi-objective planners, sorted."""
    return sorted(_MO_REGISTRY)


def mo_parameters(name: str) -> dict[str, Any]:
    """Constructor parameters of planner ``name`` and their defaults."""
    if name not in _MO_REGISTRY:
        raise ValueError(
            f"unknown multi-objective planner {name!r} (available: {', '.join(mo_available())})"
        )
    return dict(_constructor_defaults(_MO_REGISTRY[name]))


def get_mo_optimizer(name: str, **params: Any) -> MultiObjectiveOptimizer:
    """Build the registered multi-objective planner ``name``."""
    known = mo_parameters(name)
    unknown = sorted(set(params) - set(known))
    if unknown:
        raise ValueError(
            f"unknown parameter {unknown[0]!r} for {name} (parameters: {', '.join(known)})"
        )
    return _MO_REGISTRY[name](**params)
