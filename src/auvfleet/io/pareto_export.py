"""``pareto.json``, ``pareto.csv`` and ``plans/<k>/plan.json``: what ``auvfleet pareto`` writes.

``pareto.json`` holds ``scenario``, ``algorithm``, ``seed``, ``objectives`` (names),
``reference_point``, ``hypervolume`` and ``front``, one entry per point:
``{"objectives": {name: value}, "feasible": <the validator's verdict>, "metrics": <as in
plan.json>, "paths": <as in plan.json>}`` — plus ``format_version``, ``params``,
``evaluations``, ``elapsed_s``, ``picks`` ({rule: point index}) and, per point, its
``index``, ``constraint_violation``, ``total_fitness`` and ``plan`` (the relative path of
its ``plan.json``). Names are a public interface: add fields freely, rename none.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from auvfleet.io.atomic import write_csv_atomic, write_text_atomic
from auvfleet.io.plan_export import _plain, plan_document, write_paths_csv, write_plan_json

if TYPE_CHECKING:
    from auvfleet.planning.front import ParetoResult

FORMAT_VERSION = 1


def plan_relpath(k: int) -> str:
    """Where point k's ``plan.json`` goes, relative to the output folder."""
    return f"plans/{k}/plan.json"


def pareto_document(result: ParetoResult, scenario=None) -> dict[str, Any]:
    """The content of ``pareto.json`` (see the module)."""
    front = result.front
    points = []
    for k, plan in enumerate(result.plans):
        doc = plan_document(plan, scenario)
        points.append(
            {
                "index": k,
                "objectives": {
                    name: float(front.F[k, j]) for j, name in enumerate(result.objectives)
                },
                "feasible": bool(plan.feasible),
                "constraint_violation": float(front.cv[k]),
                "total_fitness": float(front.J[k]),
                "plan": plan_relpath(k),
                "metrics": doc["metrics"],
                "paths": doc["paths"],
            }
        )
    ref = result.reference_point
    return _plain(
        {
            "format_version": FORMAT_VERSION,
            "scenario": result.scenario,
            "algorithm": result.algorithm,
            "seed": result.seed,
            "objectives": list(result.objectives),
            "reference_point": None if ref is None else [float(v) for v in ref],
            "hypervolume": float(result.hypervolume),
            "params": result.params,
            "evaluations": front.nfev,
            "elapsed_s": front.elapsed_s,
            "picks": dict(result.picks),
            "front": points,
        }
    )


def write_pareto(out: str | Path, result: ParetoResult, scenario=None) -> list[Path]:
    """Write ``pareto.json``, ``pareto.csv`` and every point's ``plans/<k>/plan.json``
    under ``out`` (each atomically); returns the paths written."""
    out = Path(out)
    written = []
    for k, plan in enumerate(result.plans):
        path = out / plan_relpath(k)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_plan_json(path, plan, scenario)
        written.append(path)
    doc = pareto_document(result, scenario)
    write_text_atomic(out / "pareto.json", json.dumps(doc, indent=1, allow_nan=False) + "\n")
    picked: dict[int, list[str]] = {}
    for rule, k in result.picks.items():
        picked.setdefault(k, []).append(rule)
    header = [
        "index",
        *result.objectives,
        "feasible",
        "constraint_violation",
        "total_fitness",
        "path_length",
        *([] if "energy" in result.objectives else ["energy"]),
        "min_clearance",
        "min_separation",
        "picks",
    ]
    rows = (
        [
            p["index"],
            *(f"{p['objectives'][o]:.6f}" for o in result.objectives),
            int(p["feasible"]),
            f"{p['constraint_violation']:.6f}",
            f"{p['total_fitness']:.6f}",
            f"{p['metrics']['path_length']:.6f}",
            *([] if "energy" in result.objectives else [f"{p['metrics']['energy']:.6f}"]),
            _cell(p["metrics"]["min_clearance"]),
            _cell(p["metrics"]["min_separation"]),
            ";".join(picked.get(p["index"], [])),
        ]
        for p in doc["front"]
    )
    write_csv_atomic(out / "pareto.csv", header, rows)
    return [out / "pareto.json", out / "pareto.csv", *written]


def _cell(value) -> str:
    return "" if value is None else f"{value:.6f}"


def write_picked_plan(out: str | Path, result: ParetoResult, rule: str, scenario=None, frame=None):
    """Write the plan that ``rule`` picks as ``out/plan.json`` and ``out/paths.csv``;
    returns ``(paths written, the plan.json document)``."""
    out = Path(out)
    plan = result.plans[result.picks[rule]]
    doc = write_plan_json(out / "plan.json", plan, scenario)
    write_paths_csv(out / "paths.csv", plan, frame)
    return [out / "plan.json", out / "paths.csv"], doc
