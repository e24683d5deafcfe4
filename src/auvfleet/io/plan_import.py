"""Read a ``plan.json`` back as the decision vector of a scenario's planning problem.

``auvfleet run --plan FILE`` flies a plan written by ``auvfleet plan`` or ``auvfleet
pareto`` (``plans/<k>/plan.json``, or the picked ``plan.json``). The plan must belong to
the scenario: the same AUVs (names and count), the same number of knots per path, paths
that start and end where the scenario's AUVs do, knots inside the domain. Anything else is
a :class:`PlanFileError` with a one-line message naming the file and the problem.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["PlanFileError", "plan_decision_vector", "read_plan_document"]

#: How far [m] a plan's first / last point may lie from the scenario's start / goal.
ENDPOINT_TOLERANCE = 1e-3


class PlanFileError(ValueError):
    """A plan file that cannot be read or does not match the scenario."""


def read_plan_document(path: str | Path) -> dict[str, Any]:
    """The JSON document of ``path``, with a ``paths`` list of ``{auv, knots}`` entries."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise PlanFileError(f"--plan: {path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PlanFileError(f"--plan: {path}: cannot read it ({exc})") from None
    except json.JSONDecodeError as exc:
        raise PlanFileError(f"--plan: {path}: not JSON ({exc.msg}, line {exc.lineno})") from None
    paths = doc.get("paths") if isinstance(doc, dict) else None
    if not isinstance(paths, list) or not paths:
        raise PlanFileError(f"--plan: {path}: no 'paths' list (is it a plan.json?)")
    for i, p in enumerate(paths):
        if not isinstance(p, dict) or not isinstance(p.get("auv"), str) or "knots" not in p:
            raise PlanFileError(f"--plan: {path}: paths[{i}] needs 'auv' and 'knots'")
    return doc


def plan_decision_vector(doc: dict[str, Any], path: str | Path, scenario, problem) -> np.ndarray:
    """The decision vector (n_var,) of the plan ``doc`` for ``problem`` (the planning
    problem of ``scenario``), its AUVs in the scenario's order.

    Raises
    ------
    PlanFileError
        When the plan does not match the scenario (see the module).
    """
    names = [a.name for a in scenario.auvs]
    by_name = {p["auv"]: p for p in doc["paths"]}
    given = [p["auv"] for p in doc["paths"]]
    if len(given) != len(names) or set(given) != set(names) or len(by_name) != len(given):
        raise PlanFileError(
            f"--plan: {path}: the plan's AUVs ({', '.join(given)}) are not the scenario "
            f"{scenario.name!r}'s ({', '.join(names)})"
        )
    D = problem.model.n_knots
    knots = []
    for auv in scenario.auvs:
        p = by_name[auv.name]
        try:
            k = np.asarray(p["knots"], dtype=np.float64)
        except (TypeError, ValueError):
            raise PlanFileError(f"--plan: {path}: {auv.name}'s knots are not numbers") from None
        if k.shape != (D, 3) or not np.isfinite(k).all():
            raise PlanFileError(
                f"--plan: {path}: {auv.name} has knots of shape {k.shape}; the scenario's "
                f"planner uses ({D}, 3) finite values"
            )
        points = p.get("points")
        if points is not None:
            pts = np.asarray(points, dtype=np.float64)
            for where, point, target in (
                ("starts", pts[0], auv.start),
                ("ends", pts[-1], auv.goal),
            ):
                if np.linalg.norm(point - np.asarray(target, dtype=float)) > ENDPOINT_TOLERANCE:
                    raise PlanFileError(
                        f"--plan: {path}: {auv.name}'s path {where} at "
                        f"{_xyz(point)}, the scenario's {auv.name} at {_xyz(target)}"
                    )
        knots.append(k)
    x = np.concatenate([k.ravel() for k in knots])
    outside = (x < problem.lower - 1e-9) | (x > problem.upper + 1e-9)
    if outside.any():
        m = int(np.flatnonzero(outside)[0]) // (3 * D)
        raise PlanFileError(f"--plan: {path}: {names[m]} has a knot outside the scenario's domain")
    return np.clip(x, problem.lower, problem.upper)


def _xyz(p) -> str:
    return "(" + ", ".join(f"{float(c):.3f}" for c in p) + ")"
