"""The fleet planning problem as a vector of objectives with one constraint (issue 16).

The decision vector and its decoding are those of
:class:`~auvfleet.planning.problem.FleetPathProblem`; instead of folding the terms into the
weighted sum J, :meth:`MultiObjectiveFleetProblem.evaluate` returns, for a whole population
X (P, n_var):

- ``F`` (P, k), the chosen objectives, minimised (:data:`OBJECTIVES`);
- ``cv`` (P,), the constraint violation: the hard measure V that J weights by μ_V (violating
  samples and segments, penetration depth [m], time-grid points closer than d_safe and
  their shortfall [m]); 0 for a plan the planner counts feasible. Plans are compared by
  constraint-domination (:func:`auvfleet.planning.pareto.dominance_matrix`): a feasible plan
  beats an infeasible one, of two infeasible plans the smaller ``cv`` wins, of two feasible
  ones Pareto dominance decides;
- ``J`` (P,), the paper's weighted sum at the final penalty, so that the weighted-sum plan
  is one point of view on the same set of plans (the pick ``weighted``).

**Decision: risk.** ``risk`` is one safety cost, the threat and separation terms weighted as
J weights them, with J's soft constraints (communication g1, timeliness g2) at their final
penalty μ(1) = 10·μ0: risk = w_T·ΣT + w_sep·f2 + μ(1)·(g1 + g2). It is 0 for a plan
that keeps out of every threat band, and it measures *how far* into them a plan goes,
which the least clearance (a single sample of a single AUV) does not; it keeps the
objectives a decomposition of J: J = w_L·L + w_E·E + w_S·S + risk + μ_V(1)·V.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from auvfleet.planning.objectives import FleetSettings, FleetTerms, penalty_parts
from auvfleet.planning.problem import FleetPathProblem

__all__ = [
    "DEFAULT_OBJECTIVES",
    "OBJECTIVES",
    "MOEvaluation",
    "MultiObjectiveFleetProblem",
    "constraint_violation",
    "parse_objectives",
]


def _risk(t: FleetTerms, s: FleetSettings) -> np.ndarray:
    soft = t.communication + t.timeliness.sum(axis=1)
    mu = s.penalty_factor(1.0) * s.mu_soft
    return s.w_threat * t.threat.sum(axis=1) + s.w_separation * t.separation + mu * soft


#: Objective name → (what it is, its function of the terms (P,)), every one minimised.
OBJECTIVES: dict[str, tuple[str, Callable[[FleetTerms, FleetSettings], np.ndarray]]] = {
    "length": ("fleet path length ΣL [m]", lambda t, s: t.length.sum(axis=1)),
    "energy": ("fleet energy ΣE", lambda t, s: t.energy.sum(axis=1)),
    "risk": ("safety cost w_T·ΣT + w_sep·f2 + μ(1)·(g1 + g2)", _risk),
    "smoothness": ("total turning ΣS [rad]", lambda t, s: t.smoothness.sum(axis=1)),
    "threat": ("threat penalty ΣT", lambda t, s: t.threat.sum(axis=1)),
    "separation": ("separation term f2", lambda t, s: t.separation),
    "arrival": ("last arrival time [s]", lambda t, s: t.arrival_time.max(axis=1)),
}

DEFAULT_OBJECTIVES = ("length", "energy", "risk")


def parse_objectives(text: str | Sequence[str]) -> tuple[str, ...]:
    """Objective names from ``"length,energy,risk"`` (or a sequence of names).

    Raises
    ------
    ValueError
        ``objectives: unknown objective 'x' (choose from ...)``, a repeated name, or fewer
        than two objectives.
    """
    names = text.split(",") if isinstance(text, str) else list(text)
    names = [n.strip() for n in names if n.strip()]
    for name in names:
        if name not in OBJECTIVES:
            raise ValueError(
                f"objectives: unknown objective {name!r} (choose from {', '.join(OBJECTIVES)})"
            )
    if len(set(names)) != len(names):
        raise ValueError(f"objectives: an objective is named twice in {','.join(names)!r}")
    if len(names) < 2:
        raise ValueError(f"objectives: need at least two, got {','.join(names) or 'none'!r}")
    return tuple(names)


def constraint_violation(terms: FleetTerms) -> np.ndarray:
    """The hard violation measure V (P,) of J (:func:`~auvfleet.planning.objectives.
    penalty_parts`): 0 when the planner counts the plan feasible."""
    return (
        (terms.violations + terms.violation_depth).sum(axis=1)
        + terms.separation_violations
        + terms.separation_shortfall
    )


@dataclass
class MOEvaluation:
    """Objectives ``F`` (P, k), violation ``cv`` (P,) ≥ 0 and weighted sum ``J`` (P,) at
    the final penalty, with J's two parts: J(t) = ``base`` + factor(t)·``penalty`` (the
    dynamic penalty, :func:`~auvfleet.planning.objectives.penalty_parts`), at the fixed
    weights whatever ``[planner.weights] schedule`` says (docs/decisions.md)."""

    F: np.ndarray
    cv: np.ndarray
    J: np.ndarray
    base: np.ndarray
    penalty: np.ndarray


class MultiObjectiveFleetProblem:
    """The fleet problem with a vector of objectives and its violation as a constraint.

    Parameters
    ----------
    problem : FleetPathProblem
        The scalar problem whose decision vector, decoding and terms are used.
    objectives : sequence of str
        Names from :data:`OBJECTIVES` (default ``length, energy, risk``).

    Attributes
    ----------
    nfev : int
        Candidates evaluated so far (the budget every multi-objective planner counts).
    """

    def __init__(self, problem: FleetPathProblem, objectives=DEFAULT_OBJECTIVES):
        self.problem = problem
        self.objectives = parse_objectives(objectives)
        self.n_var = problem.n_var
        self.n_obj = len(self.objectives)
        self.lower = problem.lower
        self.upper = problem.upper
        self.nfev = 0

    def evaluate(self, X: np.ndarray) -> MOEvaluation:
        """Objectives, violation and J of the population X (P, n_var).

        Non-finite values (a decision vector of NaN) are mapped to +inf objectives and an
        infinite violation, so that such a plan is dominated by every other.
        """
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        terms, _ = self.problem.terms(X, exact_clearance=False)
        self.nfev += X.shape[0]
        return self.from_terms(terms)

    def from_terms(self, terms: FleetTerms) -> MOEvaluation:
        """The :class:`MOEvaluation` of already computed terms."""
        s = self.problem.settings
        F = np.stack([OBJECTIVES[name][1](terms, s) for name in self.objectives], axis=1)
        cv = constraint_violation(terms)
        base, penalty = penalty_parts(terms, s)
        J = base + s.penalty_factor(1.0) * penalty
        bad = ~(np.isfinite(F).all(axis=1) & np.isfinite(cv) & np.isfinite(J))
        F = np.where(bad[:, None], np.inf, F)
        return MOEvaluation(
            F,
            np.where(bad, np.inf, cv),
            np.where(bad, np.inf, J),
            np.where(bad, np.inf, base),
            np.where(bad, 0.0, penalty),
        )
