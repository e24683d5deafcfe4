"""Checks of where a scenario places its AUVs in the scene the environment resolves.

A start or goal outside the domain, on land, below the seabed or inside a solid makes the
scenario unusable; only the built terrain and solids show the last three, so these checks
run when the environment is built (:func:`auvfleet.environment.build.build_environment`,
:func:`~auvfleet.environment.build.check_loaded`), not when the scenario is loaded. The
checks its data model alone can answer are :func:`auvfleet.scenario.checks.scenario_problems`.
"""

from __future__ import annotations

import numpy as np

from auvfleet.environment.obstacles import StaticObstacles
from auvfleet.environment.terrain import Terrain
from auvfleet.scenario.checks import outside_domain
from auvfleet.scenario.load import ScenarioError
from auvfleet.scenario.model import Scenario


def scene_problems(scenario: Scenario, terrain: Terrain, obstacles: StaticObstacles) -> list[str]:
    """Every AUV start and goal of ``scenario`` that is misplaced in the scene of
    ``terrain`` and ``obstacles``, one line each naming the field, at most one per point:
    outside the domain, else on land, else below the seabed, else inside a solid."""
    surface = scenario.domain.z[1]

    def place_problem(point, path: str) -> str | None:
        outside = outside_domain(scenario, point, path)
        if outside:
            return outside
        p = np.asarray(point, dtype=np.float64)
        seabed = float(terrain.height(p))
        if seabed >= surface:
            return f"{path}: on land (the seabed reaches the surface there)"
        if p[2] <= seabed:
            return f"{path}: below the seabed (z = {p[2]:g} m, seabed at {seabed:.2f} m)"
        if len(obstacles):
            clearance, nearest = obstacles.clearance_and_nearest(p)
            if clearance < 0:
                k = int(nearest)
                return f"{path}: inside {obstacles.kinds[k]} {obstacles.names[k]!r}"
        return None

    problems = []
    for i, auv in enumerate(scenario.auvs):
        for what in ("start", "goal"):
            field = what if getattr(auv, f"{what}_geo") is None else f"{what}_geo"
            problem = place_problem(getattr(auv, what), f"auvs[{i}].{field}")
            if problem:
                problems.append(problem)
    return problems


def check_scene(scenario: Scenario, terrain: Terrain, obstacles: StaticObstacles) -> None:
    """Raise :class:`~auvfleet.scenario.ScenarioError` with every :func:`scene_problems`
    line, if there is one."""
    problems = scene_problems(scenario, terrain, obstacles)
    if problems:
        raise ScenarioError(problems)
