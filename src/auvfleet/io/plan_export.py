"""``plan.json`` and ``paths.csv``: what ``auvfleet plan`` publishes.

Names are a public interface (other tools read them): add fields freely, rename none.
Non-finite floats (an undefined minimum separation of a single AUV, say) are written as
``null`` so the file stays strict JSON.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from auvfleet.io.atomic import write_csv_atomic, write_text_atomic
from auvfleet.planning.plan import PlanResult

FORMAT_VERSION = 1


def _plain(value: Any) -> Any:
    """Numpy and non-finite values to strict-JSON types."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    return value


def plan_document(result: PlanResult) -> dict[str, Any]:
    """The content of ``plan.json``."""
    opt = result.optimization
    report = result.validation
    return _plain(
        {
            "format_version": FORMAT_VERSION,
            "scenario": result.scenario,
            "algorithm": result.algorithm,
            "seed": result.seed,
            "params": result.params,
            "feasible": result.feasible,
            "violations": [v.to_dict() for v in result.violations],
            "metrics": result.metrics,
            "per_auv": result.per_auv,
            "history": {
                "best": opt.history["best"],
                "mean": opt.history["mean"],
                "diversity": opt.history["diversity"],
            },
            "iterations": opt.nit,
            "stop_iteration": opt.stop_iteration,
            "evaluations": opt.nfev,
            "elapsed_s": opt.elapsed_s,
            "optimizer_message": opt.message,
            "validation": {
                "sample_spacing": report.sample_spacing,
                "arrival_times": report.arrival_times,
                "min_clearance": report.min_clearance,
                "min_altitude": report.min_altitude,
                "min_separation": report.min_separation,
            },
            "paths": [
                {
                    "auv": p.auv,
                    "knots": p.knots,
                    "points": p.points,
                    "t": p.t,
                }
                for p in result.paths
            ],
        }
    )


def write_plan_json(path: str | Path, result: PlanResult) -> dict[str, Any]:
    """Write ``plan.json`` atomically; returns the document."""
    doc = plan_document(result)
    write_text_atomic(path, json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return doc


def write_paths_csv(path: str | Path, result: PlanResult) -> None:
    """Write ``paths.csv`` (``auv,index,t,x,y,z``) atomically."""
    rows = (
        [p.auv, i, f"{t:.6f}", f"{x:.6f}", f"{y:.6f}", f"{z:.6f}"]
        for p in result.paths
        for i, (t, (x, y, z)) in enumerate(zip(p.t, p.points, strict=True))
    )
    write_csv_atomic(path, ["auv", "index", "t", "x", "y", "z"], rows)
