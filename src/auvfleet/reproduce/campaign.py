"""The reliability campaign: random scenes planned, flown and judged, through the task store.

One campaign task is one mission, exactly as ``auvfleet run`` makes it: a random scene
(:func:`auvfleet.environment.random_scenes.random_scenario`) written to a temporary folder and
loaded as the CLI loads it, planned with IMOPSO (the scene's own budget, the paper's
100 particles × 100 iterations, unless the campaign overrides it), and — when the plan is
feasible — flown by the mission loop, whose executed tracks the independent validator
judges. Its result is one row of the campaign's table, what the seed determines only.

The tasks are :class:`~auvfleet.reproduce.tasks.TaskSpec` of kind ``campaign`` and run
through :func:`~auvfleet.reproduce.engine.run_sweep` like the reproduction's, so a campaign
is stored task by task in ``OUT/tasks/``, resumes after any interruption, and gives the
same bytes whatever the worker count or engine. Mission ``i`` of a campaign with seed
``S`` is the scene of kind ``kinds[i % len(kinds)]`` and seed ``S + i // len(kinds)`` — the
kinds take turns, as in ``benchmarks/planning_campaign.py``, so the first missions of a
longer campaign are those of a shorter one — planned and flown with that same seed: every
failure row carries the two commands that replay it.
"""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from auvfleet.environment.random_scenes import KINDS as SCENE_KINDS

from .engine import Progress, SweepReport, run_sweep
from .sections import write_csv
from .store import StoredTask, TaskStore
from .tasks import TaskSpec, _plain, mission_summary, plan_summary

__all__ = [
    "CAMPAIGN_SCENARIO",
    "COLLISION_KINDS",
    "CampaignOutcome",
    "campaign_specs",
    "execute_campaign",
    "replay_command",
    "run_campaign",
]

#: The ``scenario`` field of campaign specs: the scene is drawn from the spec itself.
CAMPAIGN_SCENARIO = "random-scenes"
#: Files of a mission whose digests (timings removed) a task keeps, as ``auvfleet run``
#: writes them.
MISSION_FILES = ("plan.json", "result.json", "trajectories.csv")
# The spec's own parameters (the scene's), beside the optimizer's.
_SCENE_KEYS = ("scene_kind", "scene_auvs", "scene_size", "scene_max_current")
#: The current's cap in a campaign's scenes, a fraction of the AUVs' cruise speed.
MAX_CURRENT = 0.5


def _collision_kinds() -> tuple[str, ...]:
    from auvfleet.validation import KINDS

    return tuple(KINDS)


#: The validator's kinds of violation, one column each in the table.
COLLISION_KINDS = _collision_kinds()


def campaign_specs(
    missions: int,
    *,
    seed: int = 0,
    kinds: Sequence[str] = SCENE_KINDS,
    auvs: int | None = None,
    size: float | None = None,
    max_current: float | None = MAX_CURRENT,
    particles: int | None = None,
    iterations: int | None = None,
) -> list[TaskSpec]:
    """The tasks of a campaign of ``missions`` missions.

    Parameters
    ----------
    missions : int
        Number of missions, ≥ 1.
    seed : int
        Mission ``i`` uses scene seed and mission seed ``seed + i // len(kinds)``.
    kinds : sequence of str
        Scene kinds, taken in turn (every kind equally often).
    auvs : int, optional
        Fleet size of every scene; by default each scene draws its own (2–10).
    size : float, optional
        Side of every scene [m]; by default each kind's default.
    max_current : float or None
        Cap on the current's speed, a fraction of the cruise speed (default one half:
        currents up to the vehicles' half speed); None leaves the scene's current as drawn.
    particles, iterations : int, optional
        IMOPSO's budget; by default the scene's (the paper's 100 × 100).
    """
    if missions < 1:
        raise ValueError(f"missions: must be at least 1 (got {missions})")
    bad = [k for k in kinds if k not in SCENE_KINDS]
    if bad or not kinds:
        raise ValueError(f"kinds: unknown {bad} (kinds: {', '.join(SCENE_KINDS)})")
    specs = []
    for i in range(missions):
        params: dict[str, Any] = {"scene_kind": kinds[i % len(kinds)]}
        if auvs is not None:
            params["scene_auvs"] = int(auvs)
        if size is not None:
            params["scene_size"] = float(size)
        if max_current is not None:
            params["scene_max_current"] = float(max_current)
        if particles is not None:
            params["particles"] = int(particles)
        if iterations is not None:
            params["iterations"] = int(iterations)
        specs.append(
            TaskSpec.make("campaign", "imopso", seed + i // len(kinds), params, CAMPAIGN_SCENARIO)
        )
    return specs


def _scene_of(spec: TaskSpec):
    from auvfleet.environment.random_scenes import random_scenario

    p = dict(spec.params)
    return random_scenario(
        spec.seed,
        p["scene_kind"],
        p.get("scene_auvs"),
        p.get("scene_size"),
        p.get("scene_max_current"),
    )


def _planner_params(spec: TaskSpec) -> dict[str, Any]:
    return {k: v for k, v in spec.params if k not in _SCENE_KEYS}


def execute_campaign(spec: TaskSpec) -> tuple[dict[str, Any], float]:
    """Run one campaign mission (what a worker runs); its result and wall time [s].

    The scene is written to a temporary folder and loaded from there, as ``auvfleet run``
    loads it; the plan's and the mission's files are written there by the CLI's writers
    and kept as digests (timings removed, :mod:`auvfleet.io.timings`), so that a replay
    can be checked byte for byte.
    """
    from auvfleet.environment.build import build_loaded
    from auvfleet.environment.random_scenes import SCENARIO_FILE, write_scene
    from auvfleet.io.mission_export import write_result_json, write_trajectories_csv
    from auvfleet.io.plan_export import write_plan_json
    from auvfleet.io.timings import deterministic_digest
    from auvfleet.mission.simulate import run_mission
    from auvfleet.planning.plan import plan_fleet
    from auvfleet.scenario.load import load_scenario

    from .tasks import scenario_digest

    t0 = time.perf_counter()
    scene = _scene_of(spec)
    with tempfile.TemporaryDirectory(prefix="auvfleet-campaign-") as tmp:
        folder = Path(tmp)
        write_scene(scene, folder)
        loaded = load_scenario(folder / SCENARIO_FILE)
        scenario = loaded.scenario
        env = build_loaded(loaded)
        plan = plan_fleet(
            scenario, env, algorithm=spec.algorithm, seed=spec.seed, params=_planner_params(spec)
        )
        plan_doc = write_plan_json(folder / "plan.json", plan, scenario)
        mission = None
        if plan.feasible:  # as `auvfleet run`: an infeasible plan is not flown
            mission = run_mission(scenario, env, plan, seed=spec.seed, algorithm=spec.algorithm)
            write_result_json(folder / "result.json", plan_doc, mission)
            write_trajectories_csv(folder / "trajectories.csv", mission, loaded.frame)
        files = {
            name: deterministic_digest(folder / name)
            for name in MISSION_FILES
            if (folder / name).exists()
        }
    speeds = [a.speed for a in scenario.auvs]
    result: dict[str, Any] = {
        "scene": {
            "name": scene.name,
            "kind": scene.kind,
            "auvs": scene.auvs,
            "size": scene.size,
            "command": scene.command,
            "digest": scenario_digest(loaded),
            "moving_obstacles": len(scenario.dynamic.obstacles),
            "current_max": float(env.current_field.max_speed),
            "speed_min": float(min(speeds)),
            "d_safe": float(scenario.safety.d_safe),
        },
        "plan": plan_summary(plan),
        "mission": None if mission is None else _mission_row(mission),
        "files": files,
    }
    return _plain(result), time.perf_counter() - t0


def _mission_row(mission) -> dict[str, Any]:
    by_kind = {k: 0 for k in COLLISION_KINDS}
    for c in mission.collisions:
        by_kind[c.kind] = by_kind.get(c.kind, 0) + 1
    return {
        **mission_summary(mission),
        "min_altitude": float(mission.metrics["min_altitude"]),
        "collisions_by_kind": by_kind,
        "first_collisions": [
            {"auv": c.auv, "with": c.with_, "kind": c.kind, "t": float(c.t)}
            for c in mission.collisions[:5]
        ],
    }


def replay_command(spec: TaskSpec, result: dict[str, Any], folder: str = "d") -> str:
    """The shell commands that write the scene of ``spec`` into ``folder`` and fly its
    mission again into ``folder/run``."""
    run = f"auvfleet run {folder}/scenario.toml --seed {spec.seed}"
    p = dict(spec.params)
    for key in ("particles", "iterations"):
        if key in p:
            run += f" --{key} {p[key]}"
    return f"{result['scene']['command']} --out {folder} && {run} --out {folder}/run --no-figures"


# --- the tables --------------------------------------------------------------------------


RUN_COLUMNS = [
    "mission",
    "seed",
    "kind",
    "auvs",
    "size",
    "moving_obstacles",
    "current_ratio",
    "plan_feasible",
    "plan_violations",
    "flown",
    "reached",
    "outcome",
    "collisions",
    *(f"collisions_{k}" for k in COLLISION_KINDS),
    "min_separation",
    "min_clearance",
    "min_altitude",
    "min_obstacle_distance",
    "d_safe",
    "recoveries",
    "replans",
    "sim_time",
    "scenario_digest",
    "plan_json_sha256",
    "result_json_sha256",
    "trajectories_csv_sha256",
    "replay",
]


def outcome_of(result: dict[str, Any]) -> str:
    """``ok``, ``collision``, ``unreached`` (every AUV safe, some short of the goal) or
    ``infeasible_plan`` (not flown, as ``auvfleet run`` exits 3 without flying)."""
    m = result["mission"]
    if m is None:
        return "infeasible_plan"
    if m["collisions"]:
        return "collision"
    if m["reached"] < m["fleet"]:
        return "unreached"
    return "ok"


def run_row(index: int, spec: TaskSpec, result: dict[str, Any]) -> list[Any]:
    """One row of ``campaign_runs.csv`` (see :data:`RUN_COLUMNS`)."""
    s, plan, m = result["scene"], result["plan"], result["mission"]
    outcome = outcome_of(result)
    nan = math.nan
    files = result["files"]
    return [
        index,
        spec.seed,
        s["kind"],
        s["auvs"],
        s["size"],
        s["moving_obstacles"],
        s["current_max"] / s["speed_min"],
        plan["feasible"],
        plan["violations"],
        m is not None,
        m["reached"] if m else 0,
        outcome,
        m["collisions"] if m else 0,
        *((m["collisions_by_kind"].get(k, 0) if m else 0) for k in COLLISION_KINDS),
        m["min_separation"] if m else nan,
        m["min_clearance"] if m else nan,
        m["min_altitude"] if m else nan,
        m["min_obstacle_distance"] if m else nan,
        s["d_safe"],
        m["recoveries"] if m else 0,
        m["replans"] if m else 0,
        m["sim_time"] if m else nan,
        s["digest"],
        files.get("plan.json", ""),
        files.get("result.json", ""),
        files.get("trajectories.csv", ""),
        "" if outcome == "ok" else replay_command(spec, result),
    ]


SUMMARY_COLUMNS = [
    "kind",
    "missions",
    "plan_feasible",
    "flown",
    "all_reached",
    "reached_share_of_feasible",
    "unreached",
    "collision_missions",
    "collisions",
    *(f"collisions_{k}" for k in COLLISION_KINDS),
    "min_separation",
    "min_clearance",
    "min_altitude",
    "min_obstacle_distance",
    "recoveries",
    "replans",
    "auvs_min",
    "auvs_max",
    "current_ratio_max",
]


def summary_rows(rows: list[dict[str, Any]]) -> list[list[Any]]:
    """``campaign.csv``: per scene kind and ``all``, from the dict form of the run rows."""
    out = []
    kinds = [k for k in SCENE_KINDS if any(r["kind"] == k for r in rows)]
    for kind in [*kinds, "all"]:
        mine = [r for r in rows if kind in ("all", r["kind"])]
        flown = [r for r in mine if r["flown"]]
        ok = sum(r["outcome"] == "ok" for r in mine)
        feasible = sum(bool(r["plan_feasible"]) for r in mine)

        def least(key: str, flown=flown) -> float:
            return min((float(r[key]) for r in flown), default=math.nan)

        out.append(
            [
                kind,
                len(mine),
                feasible,
                len(flown),
                ok,
                ok / feasible if feasible else math.nan,
                sum(r["outcome"] == "unreached" for r in mine),
                sum(r["outcome"] == "collision" for r in mine),
                sum(int(r["collisions"]) for r in mine),
                *(sum(int(r[f"collisions_{k}"]) for r in mine) for k in COLLISION_KINDS),
                least("min_separation"),
                least("min_clearance"),
                least("min_altitude"),
                least("min_obstacle_distance"),
                sum(int(r["recoveries"]) for r in mine),
                sum(int(r["replans"]) for r in mine),
                min(int(r["auvs"]) for r in mine),
                max(int(r["auvs"]) for r in mine),
                max(float(r["current_ratio"]) for r in mine),
            ]
        )
    return out


@dataclass
class CampaignOutcome:
    """What :func:`run_campaign` did: the sweep, the rows and the files written."""

    sweep: SweepReport
    rows: list[dict[str, Any]] = field(default_factory=list)
    summary: list[dict[str, Any]] = field(default_factory=list)
    written: list[Path] = field(default_factory=list)
    wall_s: float = 0.0

    @property
    def failures(self) -> list[dict[str, Any]]:
        """The rows whose outcome is not ``ok``."""
        return [r for r in self.rows if r["outcome"] != "ok"]


def run_campaign(
    specs: Sequence[TaskSpec],
    out: Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
) -> CampaignOutcome:
    """Run (or resume) a campaign and write ``campaign_runs.csv`` and ``campaign.csv``.

    When a task fails (raises), nothing is written: the outcome lists the failure and the
    finished tasks stay stored for the next run.
    """
    t0 = time.perf_counter()
    out = Path(out)
    sweep = run_sweep(
        specs, None, TaskStore(out / "tasks"), workers=workers, scheduler=scheduler,
        progress=progress,
    )  # fmt: skip
    outcome = CampaignOutcome(sweep)
    if not sweep.failed:
        results: dict[TaskSpec, StoredTask] = sweep.results
        raw = [run_row(i, spec, results[spec].result) for i, spec in enumerate(specs)]
        outcome.rows = [dict(zip(RUN_COLUMNS, r, strict=True)) for r in raw]
        summary = summary_rows(outcome.rows)
        outcome.summary = [dict(zip(SUMMARY_COLUMNS, r, strict=True)) for r in summary]
        for name, columns, rows in (
            ("campaign_runs.csv", RUN_COLUMNS, raw),
            ("campaign.csv", SUMMARY_COLUMNS, summary),
        ):
            write_csv(out / name, columns, rows)
            outcome.written.append(out / name)
    outcome.wall_s = time.perf_counter() - t0
    return outcome
