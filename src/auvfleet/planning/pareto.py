"""Pareto-front utilities: constraint-domination, crowding, the knee, the picks, hypervolume.

Every function takes objective arrays F (n, k), minimised, and where it matters the
constraint violations cv (n,) ≥ 0 (0: feasible). Whole sets are compared at once (an
n × n × k comparison), never one pair at a time in Python.

**Decision: the knee.** The knee point is the front's point nearest, in Euclidean distance,
to the ideal point once every objective is scaled to [0, 1] by the front's own ideal and
nadir: the plan that gives up least, relatively, on every objective at once.

**Decision: the reference point of the hypervolume.** For one front (``auvfleet pareto``)
it is the nadir of its feasible points plus a tenth of their range on every objective,
``nadir + 0.1·(nadir − ideal)`` (:func:`reference_point`), written in ``pareto.json`` with
the hypervolume. To compare algorithms (``benchmarks/pareto.py``) every front of a scene is
measured against one reference point, that of the union of all of them, and the
hypervolume is divided by the volume of the box between the union's ideal and that
reference, so it is a fraction in [0, 1].
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = [
    "PICKS",
    "crowding_distance",
    "dominance_matrix",
    "dominates",
    "hypervolume",
    "knee_index",
    "non_dominated",
    "pick_index",
    "reference_point",
    "truncate_by_crowding",
]

#: The rules of ``auvfleet pareto --pick`` (``min-<objective>`` for any chosen objective).
PICKS = ("knee", "min-length", "min-energy", "min-risk", "weighted")


def dominance_matrix(F: np.ndarray, cv: np.ndarray | None = None) -> np.ndarray:
    """D (n, n), D[i, j] true when plan i constraint-dominates plan j.

    i dominates j when: both feasible (cv = 0) and i is no worse on every objective and
    better on one; or i feasible and j not; or both infeasible and cv_i < cv_j (Deb 2000);
    or both infeasible with the same cv and i Pareto-dominates j. **Decision:** the last
    rule is not Deb's, who leaves such plans mutually non-dominated; measured on the
    salish-sea scene every plan of a run kept the same violating sample (cv = 3.07 in
    each), and without the rule no plan dominated any other (docs/decisions.md).
    """
    F = np.asarray(F, dtype=np.float64)
    n = F.shape[0]
    cv = np.zeros(n) if cv is None else np.asarray(cv, dtype=np.float64)
    le = (F[:, None, :] <= F[None, :, :]).all(-1)
    lt = (F[:, None, :] < F[None, :, :]).any(-1)
    pareto = le & lt
    ok = cv <= 0.0
    both = ok[:, None] & ok[None, :]
    neither = ~ok[:, None] & ~ok[None, :]
    less = cv[:, None] < cv[None, :]
    tie = cv[:, None] == cv[None, :]
    return ((both | (neither & tie)) & pareto) | (ok[:, None] & ~ok[None, :]) | (neither & less)


def dominates(Fa: np.ndarray, cva: np.ndarray, Fb: np.ndarray, cvb: np.ndarray) -> np.ndarray:
    """Row by row (n,): whether plan a[i] constraint-dominates plan b[i] (as
    :func:`dominance_matrix` judges a pair)."""
    le = (Fa <= Fb).all(axis=1)
    lt = (Fa < Fb).any(axis=1)
    ok_a, ok_b = cva <= 0.0, cvb <= 0.0
    same = (ok_a & ok_b) | (~ok_a & ~ok_b & (cva == cvb))
    return (same & le & lt) | (ok_a & ~ok_b) | (~ok_a & ~ok_b & (cva < cvb))


def non_dominated(F: np.ndarray, cv: np.ndarray | None = None) -> np.ndarray:
    """Indices of the plans no other plan constraint-dominates, duplicates kept once."""
    F = np.asarray(F, dtype=np.float64)
    if F.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    keep = ~dominance_matrix(F, cv).any(axis=0)
    idx = np.flatnonzero(keep)
    # Equal objective vectors (and equal violation) are one point of the front.
    key = np.concatenate([F[idx], (np.zeros(len(F)) if cv is None else cv)[idx, None]], 1)
    _, first = np.unique(key, axis=0, return_index=True)
    return idx[np.sort(first)]


def crowding_distance(F: np.ndarray) -> np.ndarray:
    """Crowding distance (n,) of a set of points (Deb et al. 2002): the sum over objectives
    of the gap between each point's two neighbours, divided by the objective's range; the
    extremes of every objective get +inf."""
    F = np.asarray(F, dtype=np.float64)
    n, k = F.shape
    if n <= 2:
        return np.full(n, np.inf)
    order = np.argsort(F, axis=0, kind="stable")
    sorted_f = np.take_along_axis(F, order, axis=0)
    span = sorted_f[-1] - sorted_f[0]
    gap = np.zeros((n, k))
    gap[1:-1] = (sorted_f[2:] - sorted_f[:-2]) / np.where(span > 0, span, 1.0)
    gap[0] = gap[-1] = np.inf
    d = np.zeros((n, k))
    np.put_along_axis(d, order, gap, axis=0)
    return d.sum(axis=1)


def truncate_by_crowding(F: np.ndarray, size: int) -> np.ndarray:
    """Indices of ``size`` points of F kept by removing, one at a time, the most crowded
    (least crowding distance, recomputed after every removal), so that the set stays
    spread along the front."""
    keep = np.arange(F.shape[0])
    while keep.size > size:
        cd = crowding_distance(F[keep])
        keep = np.delete(keep, int(np.argmin(cd)))
    return keep


def _scaled(F: np.ndarray) -> np.ndarray:
    lo, hi = F.min(axis=0), F.max(axis=0)
    return (F - lo) / np.where(hi > lo, hi - lo, 1.0)


def knee_index(F: np.ndarray) -> int:
    """Index of the knee point of a front F (n, k): see the module's decision."""
    F = np.asarray(F, dtype=np.float64)
    return int(np.argmin(np.linalg.norm(_scaled(F), axis=1)))


def pick_index(rule: str, F: np.ndarray, objectives: Sequence[str], J: np.ndarray) -> int:
    """The point of a front that ``rule`` picks.

    ``knee`` (:func:`knee_index`), ``min-<objective>`` (least value of a chosen objective,
    ties broken by J), ``weighted`` (least weighted sum J: the paper's plan among them).

    Raises
    ------
    ValueError
        For an unknown rule or an objective that is not among ``objectives``.
    """
    F = np.asarray(F, dtype=np.float64)
    J = np.asarray(J, dtype=np.float64)
    if F.shape[0] == 0:
        raise ValueError("pick: the front is empty")
    if rule == "knee":
        return knee_index(F)
    if rule == "weighted":
        return int(np.argmin(J))
    if rule.startswith("min-"):
        name = rule.removeprefix("min-")
        if name not in objectives:
            raise ValueError(
                f"--pick: {rule!r} names an objective that is not optimised "
                f"(objectives: {', '.join(objectives)})"
            )
        column = F[:, list(objectives).index(name)]
        return int(np.lexsort((J, column))[0])
    raise ValueError(
        f"--pick: unknown rule {rule!r} (knee, weighted or min-<objective>: "
        f"{', '.join('min-' + o for o in objectives)})"
    )


def reference_point(F: np.ndarray, margin: float = 0.1) -> np.ndarray:
    """``nadir + margin·(nadir − ideal)`` of the points F (n, k); an objective with no
    range gets ``nadir + margin·max(|nadir|, 1)``."""
    F = np.asarray(F, dtype=np.float64)
    lo, hi = F.min(axis=0), F.max(axis=0)
    span = np.where(hi > lo, hi - lo, np.maximum(np.abs(hi), 1.0))
    return hi + margin * span


def hypervolume(F: np.ndarray, ref: np.ndarray, ideal: np.ndarray | None = None) -> float:
    """Hypervolume of the points F (n, k) against the reference point ``ref``
    (``pymoo.indicators.hv.HV``); points not strictly better than ``ref`` on every
    objective add nothing. With ``ideal``, the objectives are first scaled so that the box
    from ``ideal`` to ``ref`` is the unit cube, and the result is a fraction in [0, 1]."""
    from pymoo.indicators.hv import HV

    F = np.asarray(F, dtype=np.float64).reshape(-1, np.size(ref))
    ref = np.asarray(ref, dtype=np.float64)
    F = F[np.isfinite(F).all(axis=1) & (F < ref).all(axis=1)]
    if F.shape[0] == 0:
        return 0.0
    if ideal is not None:
        ideal = np.asarray(ideal, dtype=np.float64)
        span = np.where(ref > ideal, ref - ideal, 1.0)
        F, ref = (F - ideal) / span, np.ones_like(ref)
    return float(HV(ref_point=ref)(F))
