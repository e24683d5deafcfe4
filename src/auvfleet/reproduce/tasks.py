"""The unit of a reproduction sweep: one task, what identifies it and how it runs.

A task is one independent computation — a planning run, a planning run followed by the
fleet mission, the initial swarms of one seed, or a reliability campaign's mission on a
random scene drawn from the spec itself — fully named by a :class:`TaskSpec`:
its kind, the optimizer, the optimizer's parameter overrides, the seed and a digest of
the scenario. Two experiments asking for the same computation ask for the same task (the
comparison's IMOPSO runs are the ablation's "IMOPSO" runs), so it runs once.

:func:`execute` is what a worker process runs. Its result is a plain JSON-able dict that
holds only what the seed determines — no wall times — so that tables made from results
are identical whichever worker or engine computed them.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from auvfleet.scenario.load import LoadedScenario

__all__ = ["KINDS", "TaskSpec", "execute", "scenario_digest"]

#: Task kinds: a planning run, a planning run then the mission, the initial swarms, and a
#: reliability campaign's mission on a random scene of its own
#: (:mod:`auvfleet.reproduce.campaign`).
KINDS = ("plan", "mission", "init", "campaign")


@dataclass(frozen=True)
class TaskSpec:
    """What one task computes.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    algorithm : str
        Registered optimizer (for ``init``: the one whose initialisation parameters apply).
    seed : int
        Seeds the optimizer (and the mission's obstacle motion, sensing and re-planning).
    params : tuple of (str, value) pairs
        Optimizer parameter overrides, sorted by name (``particles``, ``iterations``, ...).
    scenario : str
        :func:`scenario_digest` of the scenario the task runs in.
    """

    kind: str
    algorithm: str
    seed: int
    params: tuple[tuple[str, Any], ...] = ()
    scenario: str = ""

    @classmethod
    def make(
        cls, kind: str, algorithm: str, seed: int, params: dict[str, Any], scenario: str
    ) -> TaskSpec:
        if kind not in KINDS:
            raise ValueError(f"kind: unknown task kind {kind!r} (kinds: {', '.join(KINDS)})")
        return cls(kind, algorithm, int(seed), tuple(sorted(params.items())), scenario)

    def as_dict(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "algorithm": self.algorithm,
            "seed": self.seed,
            "params": dict(self.params),
            "scenario": self.scenario,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TaskSpec:
        return cls.make(d["kind"], d["algorithm"], d["seed"], dict(d["params"]), d["scenario"])

    @property
    def key(self) -> str:
        """A stable name: 16 hex digits of the SHA-256 of the canonical spec."""
        return canonical_digest(self.as_dict())[:16]

    @property
    def file_name(self) -> str:
        return f"{self.kind}-{self.algorithm}-s{self.seed:04d}-{self.key}.json"

    @property
    def label(self) -> str:
        extra = ",".join(f"{k}={v}" for k, v in self.params if k not in ("particles", "iterations"))
        return f"{self.kind} {self.algorithm} seed {self.seed}" + (f" [{extra}]" if extra else "")


def canonical_json(value: Any) -> str:
    """JSON with sorted keys and no spaces: equal values give equal text."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=True)


def canonical_digest(value: Any) -> str:
    return hashlib.sha256(canonical_json(value).encode("utf-8")).hexdigest()


def scenario_digest(loaded: LoadedScenario) -> str:
    """16 hex digits identifying the scenario's content (validated model, terrain and a
    file current)."""
    h = hashlib.sha256(loaded.scenario.model_dump_json().encode("utf-8"))
    if loaded.terrain_heights is not None:
        h.update(np.ascontiguousarray(loaded.terrain_heights, dtype=np.float64).tobytes())
    for key, array in sorted((loaded.current_snapshots or {}).items()):
        h.update(key.encode("utf-8"))
        h.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
    return h.hexdigest()[:16]


# --- running a task (in a worker) -------------------------------------------------------


@dataclass
class _WorkerScene:
    digest: str
    loaded: LoadedScenario
    env: Any
    problem: Any = field(default=None)


_SCENE: _WorkerScene | None = None  # the worker's scenario and environment, built once


def _scene(loaded: LoadedScenario) -> _WorkerScene:
    """The environment of ``loaded``, built once per worker process (2 s for the default)."""
    global _SCENE
    digest = scenario_digest(loaded)
    if _SCENE is None or _SCENE.digest != digest:
        from auvfleet.environment.build import build_loaded

        env = build_loaded(loaded)
        _SCENE = _WorkerScene(digest, loaded, env)
    return _SCENE


def execute(spec: TaskSpec, loaded: LoadedScenario | None) -> tuple[dict[str, Any], float]:
    """Run one task; return its result (seed-determined values only) and its wall time [s].

    A ``campaign`` task draws its own scene from its spec and takes no ``loaded``.

    Raises
    ------
    ValueError
        If ``loaded`` is not the scenario the spec names.
    """
    if spec.kind == "campaign":
        from .campaign import execute_campaign

        return execute_campaign(spec)
    if loaded is None:
        raise ValueError(f"scenario: task {spec.label} needs its scenario")
    t0 = time.perf_counter()
    scene = _scene(loaded)
    if spec.scenario != scene.digest:
        raise ValueError(
            f"scenario: task {spec.label} was made for scenario {spec.scenario}, not {scene.digest}"
        )
    if spec.kind == "init":
        result = _run_init(spec, scene)
    else:
        from auvfleet.planning.optimizers import equal_budget_params
        from auvfleet.planning.plan import plan_fleet

        # The experiments compare at equal budgets: no run stops at convergence.
        plan = plan_fleet(
            loaded.scenario,
            scene.env,
            algorithm=spec.algorithm,
            seed=spec.seed,
            params={**equal_budget_params(spec.algorithm), **dict(spec.params)},
        )
        result = {"plan": plan_summary(plan)}
        if spec.kind == "mission":
            from auvfleet.mission.simulate import run_mission

            mission = run_mission(
                loaded.scenario, scene.env, plan, seed=spec.seed, algorithm=spec.algorithm
            )
            result["mission"] = mission_summary(mission)
    return _plain(result), time.perf_counter() - t0


PLAN_METRICS = ("path_length", "energy", "smoothness", "threat_penalty", "total_fitness")


def plan_summary(plan) -> dict[str, Any]:
    """What the tables and curves need of a :class:`~auvfleet.planning.plan.PlanResult`."""
    opt = plan.optimization
    m = plan.metrics
    return {
        "feasible": bool(plan.feasible),
        "violations": len(plan.violations),
        **{k: float(m[k]) for k in PLAN_METRICS},
        "min_clearance": float(m["min_clearance"]),
        "min_separation": float(m["min_separation"]),
        "stop_iteration": int(opt.stop_iteration),
        "nit": int(opt.nit),
        "nfev": int(opt.nfev),
        "history_best": [float(v) for v in np.asarray(opt.history["best"])],
    }


MISSION_METRICS = (
    "min_separation",
    "min_clearance",
    "min_obstacle_distance",
    "max_deviation",
    "mean_deviation",
    "energy",
    "replans",
    "recoveries",
    "sim_time",
)


def mission_summary(mission) -> dict[str, Any]:
    """What the dynamic experiment's table needs of a mission (no wall time)."""
    m = mission.metrics
    return {
        "success": bool(mission.success),
        "reached": int(sum(mission.reached.values())),
        "fleet": len(mission.names),
        "collisions": len(mission.collisions),
        "deviation_markers": int(sum(len(d) for d in mission.deviation_markers)),
        **{k: float(m[k]) for k in MISSION_METRICS},
    }


def _run_init(spec: TaskSpec, scene: _WorkerScene) -> dict[str, Any]:
    from auvfleet.planning.init_quality import METHODS, initial_populations, quality_measures

    problem = _init_problem(scene)
    from auvfleet.planning.plan import full_params

    params = full_params(scene.loaded.scenario, spec.algorithm, dict(spec.params))
    pops = initial_populations(
        problem,
        params["particles"],
        np.random.default_rng(spec.seed),
        pre_iterations=params["pre_iterations"],
        n_base=params["n_base"],
        k_boundary=params["k_boundary"],
    )
    return {
        "measures": {
            method: quality_measures(
                pops[method], problem.lower, problem.upper, n_auvs=problem.n_auvs
            )
            for method in METHODS
        }
    }


def _init_problem(scene: _WorkerScene):
    if scene.problem is None:
        from auvfleet.planning.problem import problem_from_scenario

        scene.problem = problem_from_scenario(scene.loaded.scenario, scene.env)
    return scene.problem


def _plain(value: Any) -> Any:
    """JSON-able copy: numpy scalars to Python numbers, tuples to lists."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    return value
