"""``plan.json`` and ``paths.csv``: what ``auvfleet plan`` publishes.

Names are a public interface (other tools read them): add fields freely, rename none.
Non-finite floats (an undefined minimum separation of a single AUV, say) are written as
``null`` so the file stays strict JSON.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from auvfleet.io.atomic import write_csv_atomic, write_text_atomic
from auvfleet.planning.objectives import ENERGY_UNIT
from auvfleet.scenario.geo import document_frame

if TYPE_CHECKING:  # the planner is a heavy import for a file writer (geojson_export uses us)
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


def plan_document(result: PlanResult, scenario=None) -> dict[str, Any]:
    """The content of ``plan.json``.

    With ``scenario`` given, the document also holds what a vehicle export needs without
    the scenario: ``geo`` (``{"origin": [lat, lon], "z_surface": z}``, or null for a
    scenario without ``[geo]``) and each path's cruise ``speed`` [m/s].
    """
    opt = result.optimization
    report = result.validation
    extra: dict[str, Any] = {}
    speeds: dict[str, float] = {}
    violations = [v.to_dict() for v in result.violations]
    if scenario is not None:
        geo = scenario.geo
        extra["geo"] = (
            None
            if geo is None
            else {"origin": list(geo.origin), "z_surface": float(scenario.domain.z[1])}
        )
        extra["z_surface"] = float(scenario.domain.z[1])
        speeds = {a.name: float(a.speed) for a in scenario.auvs}
        add_geo_positions(violations, extra["geo"])
    return _plain(
        {
            **extra,
            "format_version": FORMAT_VERSION,
            "scenario": result.scenario,
            "algorithm": result.algorithm,
            "seed": result.seed,
            "params": result.params,
            "feasible": result.feasible,
            "violations": violations,
            "metrics": result.metrics,
            "energy_unit": ENERGY_UNIT,  # metrics.energy is an index, not joules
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
            "flyable": report.flyable,
            "validation": {
                "altitude_tolerance": report.altitude_tolerance,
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
                    **({"speed": speeds[p.auv]} if p.auv in speeds else {}),
                }
                for p in result.paths
            ],
        }
    )


def write_plan_json(path: str | Path, result: PlanResult, scenario=None) -> dict[str, Any]:
    """Write ``plan.json`` atomically; returns the document (see :func:`plan_document`)."""
    doc = plan_document(result, scenario)
    write_text_atomic(path, json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return doc


def write_paths_csv(path: str | Path, result: PlanResult, frame=None) -> None:
    """Write ``paths.csv`` (``auv,index,t,x,y,z``, and ``lat,lon,depth`` [deg, deg, m
    below the surface] when ``frame``, a :class:`~auvfleet.scenario.geo.GeoFrame`, is
    given) atomically."""
    geo = [None if frame is None else frame.points_geodetic(p.points) for p in result.paths]
    rows = (
        [p.auv, i, f"{t:.6f}", f"{x:.6f}", f"{y:.6f}", f"{z:.6f}"]
        + ([] if g is None else list(geo_cells(g[i])))
        for p, g in zip(result.paths, geo, strict=True)
        for i, (t, (x, y, z)) in enumerate(zip(p.t, p.points, strict=True))
    )
    header = ["auv", "index", "t", "x", "y", "z"] + (
        [] if frame is None else ["lat", "lon", "depth"]
    )
    write_csv_atomic(path, header, rows)


def geo_cells(lat_lon_depth) -> tuple[str, str, str]:
    """CSV cells of one (lat, lon, depth): degrees with 8 decimals (1 mm), metres with 4."""
    lat, lon, depth = (float(c) for c in lat_lon_depth)
    return f"{lat:.8f}", f"{lon:.8f}", f"{depth:.4f}"


def add_geo_positions(records: list[dict[str, Any]], geo: dict[str, Any] | None) -> None:
    """Give every record with a local ``position`` its ``position_geo`` [lat, lon, depth]
    (``geo`` as ``plan.json`` holds it; nothing without one)."""
    frame = document_frame(geo)
    if frame is None or not records:
        return
    points = frame.points_geodetic([r["position"] for r in records])
    for record, (lat, lon, depth) in zip(records, points, strict=True):
        record["position_geo"] = [round(float(lat), 8), round(float(lon), 8), float(depth)]
