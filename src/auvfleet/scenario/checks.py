"""Checks of a scenario as a whole that its data model alone can answer.

Field-by-field checks live in :mod:`auvfleet.scenario.model`; these ones look across
fields: whether names are unique, whether layer indices exist, whether the optimizers'
parameters are known, whether the AUVs start far enough apart and the moving obstacles
stay inside the domain. Where the AUVs start and end relative to the seabed and the solids
needs the resolved scene; :mod:`auvfleet.environment.scene_checks` checks that.
"""

from __future__ import annotations

import math

import numpy as np

from auvfleet.scenario.model import Scenario
from auvfleet.scenario.optimizer_params import OPTIMIZER_PARAMS, coerce_param


def _duplicates(names: list[str], path: str) -> list[str]:
    seen: dict[str, int] = {}
    problems = []
    for i, name in enumerate(names):
        if name in seen:
            problems.append(f"{path}[{i}].name: {name!r} is already used by {path}[{seen[name]}]")
        seen.setdefault(name, i)
    return problems


def _algorithm_problems(scenario: Scenario) -> list[str]:
    """Unknown optimizers, unknown parameters and values of the wrong type or outside
    their range in [planner] and [algorithms.*] (the optimizers' parameters,
    :data:`~auvfleet.scenario.optimizer_params.OPTIMIZER_PARAMS`)."""
    names = sorted(OPTIMIZER_PARAMS)
    problems = []
    if scenario.planner.algorithm not in names:
        problems.append(
            f"planner.algorithm: unknown algorithm {scenario.planner.algorithm!r} "
            f"(available: {', '.join(names)})"
        )
    for algorithm, params in scenario.algorithms.items():
        if algorithm not in names:
            problems.append(
                f"algorithms.{algorithm}: unknown algorithm (available: {', '.join(names)})"
            )
            continue
        for key, value in params.items():
            if key not in OPTIMIZER_PARAMS[algorithm]:
                problems.append(f"algorithms.{algorithm}.{key}: unknown parameter")
                continue
            try:
                coerce_param(algorithm, key, value, f"algorithms.{algorithm}.{key}")
            except ValueError as exc:
                problems.append(str(exc))
    return problems


def outside_domain(scenario: Scenario, point, path: str) -> str | None:
    """The problem of ``point`` (x, y, z) [m] at field ``path`` lying outside the domain
    box, naming the axes; None if it lies inside."""
    d = scenario.domain
    p = np.asarray(point, dtype=np.float64)
    outside = [
        axis
        for axis, k, (low, high) in zip("xyz", range(3), (d.x, d.y, d.z), strict=True)
        if not low <= p[k] <= high
    ]
    if outside:
        return f"{path}: {p.tolist()} is outside the domain in {', '.join(outside)}"
    return None


def scenario_problems(scenario: Scenario) -> list[str]:
    """Every problem of ``scenario`` across its fields, one line each (see the module)."""
    problems: list[str] = []
    problems += _duplicates([a.name for a in scenario.auvs], "auvs")
    problems += _duplicates([o.name for o in scenario.dynamic.obstacles], "dynamic.obstacles")
    solid_names = [c.name for c in scenario.cylinders] + [c.name for c in scenario.cuboids]
    seen: set[str] = set()
    for i, name in enumerate(solid_names):
        where = (
            f"cylinders[{i}]"
            if i < len(scenario.cylinders)
            else (f"cuboids[{i - len(scenario.cylinders)}]")
        )
        if name in seen:
            problems.append(f"{where}.name: {name!r} names another solid too")
        seen.add(name)

    n_layers = len(scenario.current.layers)
    for i, vortex in enumerate(scenario.current.vortices):
        for j, layer in enumerate(vortex.layers or []):
            if layer >= n_layers:
                problems.append(
                    f"current.vortices[{i}].layers[{j}]: layer {layer} does not exist "
                    f"(there are {n_layers}, indexed from 0)"
                )

    problems += _algorithm_problems(scenario)

    starts = np.array([a.start for a in scenario.auvs])
    d_safe = scenario.safety.d_safe
    for i in range(len(starts)):
        for j in range(i):
            # math.dist scales: a start at 1e300 m is far, not an overflow warning.
            gap = math.dist(starts[i], starts[j])
            if gap < d_safe:
                problems.append(
                    f"auvs[{i}].start: {gap:.2f} m from auvs[{j}] {scenario.auvs[j].name!r}, "
                    f"closer than safety.d_safe = {d_safe:g} m"
                )
    for i, obs in enumerate(scenario.dynamic.obstacles):
        for path, point in [(f"dynamic.obstacles[{i}].start", obs.start)] + [
            (f"dynamic.obstacles[{i}].waypoints[{j}]", w) for j, w in enumerate(obs.waypoints)
        ]:
            problem = outside_domain(scenario, point, path)
            if problem:
                problems.append(problem)
    return problems
