"""``result.json``, ``trajectories.csv`` and ``obstacles.csv``: what a mission publishes.

Names are a public interface (other tools read them): add fields freely, rename none.

- ``result.json`` (:func:`write_result_json`): ``{"plan": <plan.json document>, "mission":
  {...}}``; the mission part holds the outcome per AUV, the collisions found by the
  independent check, the metrics and the event log (see :func:`mission_document`).
  Non-finite floats (the undefined least separation of a single AUV, an AUV that never
  arrived) are written as ``null`` so the file stays strict JSON.
- ``trajectories.csv`` (:func:`write_trajectories_csv`):
  ``auv,t,x,y,z,heading,speed,heading_deg`` and, for a geo scenario, ``lat,lon,depth``;
  one row per AUV and trace step while the AUV is under way, plus the step at which it
  arrived (see :func:`active_rows`); grouped by AUV in fleet order, in time order.
  ``heading`` is the mathematical yaw [rad, from east, counter-clockwise], ``heading_deg``
  the compass heading [deg, from north, clockwise, 0–360).
- ``obstacles.csv`` (:func:`write_obstacles_csv`): ``obstacle,t,x,y,z`` (+ ``lat,lon,depth``
  for a geo scenario), every dynamic
  obstacle at every trace time; grouped by obstacle, in time order.

Number formats of the CSV files: times with 4 decimals (0.1 ms), positions with 4 decimals
(0.1 mm), headings [rad] with 6 decimals, compass headings [deg] with 3, speeds [m/s] with
4 decimals, latitudes and longitudes [deg] with 8 (1 mm), depths [m] with 4; a non-finite value
is an empty field. Every file is written atomically (a temporary name beside the target,
then a rename), so a reader never sees a half-written file.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from auvfleet.io.atomic import write_csv_atomic, write_text_atomic
from auvfleet.io.plan_export import _plain, add_geo_positions, geo_cells
from auvfleet.mission.result import MissionResult, MissionTrace
from auvfleet.planning.objectives import ENERGY_DEFINITION, ENERGY_UNIT
from auvfleet.scenario.geo import compass_heading_deg

__all__ = [
    "FORMAT_VERSION",
    "METRIC_KEYS",
    "active_rows",
    "mission_document",
    "write_obstacles_csv",
    "write_result_json",
    "write_trajectories_csv",
]

#: Version of the ``mission`` part of ``result.json``.
FORMAT_VERSION = 1

#: Metrics copied from ``MissionResult.metrics`` into the ``mission`` part, in this order.
METRIC_KEYS = (
    "min_clearance",
    "min_altitude",
    "min_separation",
    "max_deviation",
    "mean_deviation",
    "energy",
    "energy_matrix",
    "replans",
    "recoveries",
    "steps",
    "sim_time",
    "wall_time",
)

TRAJECTORY_HEADER = ("auv", "t", "x", "y", "z", "heading", "speed", "heading_deg")
#: Columns added for a geo scenario.
GEO_HEADER = ("lat", "lon", "depth")
OBSTACLE_HEADER = ("obstacle", "t", "x", "y", "z")


def mission_document(plan_doc: dict[str, Any], result: MissionResult) -> dict[str, Any]:
    """The content of ``result.json``: the plan and the mission flown from it.

    Parameters
    ----------
    plan_doc : dict
        The plan's document, as :func:`auvfleet.io.plan_export.plan_document` gives it.
    result : MissionResult
        The finished mission.

    Returns
    -------
    dict
        ``{"plan": plan_doc, "mission": {...}}``, strict-JSON types only. ``mission`` has
        ``format_version``, ``success``, ``reached`` (AUV name → bool), ``arrival_times``
        (name → s or null), ``collisions`` (``{"auv", "with", "kind", "t", "position"}``,
        and ``position_geo`` [lat, lon, depth] in a geo scenario), the metrics of
        :data:`METRIC_KEYS` (``energy_matrix`` as nested lists; a metric the simulator did
        not fill is null), ``energy_per_auv`` (name → energy; kept as given when the metric
        is not one value per AUV), ``energy_unit`` (``"a.u."``: ``energy`` is the index
        f3 of §5.2, not joules) and ``energy_definition`` (its formula in words), and
        ``events`` (the event log, ``{"t", "auv", "event",
        "detail"}`` in time order).
    """
    metrics = result.metrics
    mission: dict[str, Any] = {
        "format_version": FORMAT_VERSION,
        "success": result.success,
        "reached": {str(k): bool(v) for k, v in result.reached.items()},
        "arrival_times": dict(result.arrival_times),
        "collisions": [c.to_dict() for c in result.collisions],
    }
    add_geo_positions(mission["collisions"], plan_doc.get("geo"))
    for key in METRIC_KEYS:
        mission[key] = metrics.get(key)
    mission["energy_per_auv"] = _per_auv(metrics.get("energy_per_auv"), result.names)
    mission["energy_unit"] = ENERGY_UNIT  # an index of [planner.energy], not joules
    mission["energy_definition"] = ENERGY_DEFINITION
    mission["events"] = list(result.events)
    return _plain({"plan": plan_doc, "mission": mission})


def write_result_json(
    path: str | Path, plan_doc: dict[str, Any], result: MissionResult
) -> dict[str, Any]:
    """Write ``result.json`` atomically; returns the document (see :func:`mission_document`).

    Raises
    ------
    ValueError
        When the document holds a value JSON cannot express (nothing is written then).
    """
    doc = mission_document(plan_doc, result)
    text = json.dumps(doc, indent=1, allow_nan=False) + "\n"
    write_text_atomic(path, text)
    return doc


def active_rows(active: np.ndarray) -> np.ndarray:
    """Which trace rows show each AUV under way: active steps and the arrival step.

    Parameters
    ----------
    active : ndarray of bool, shape (T, M)
        ``MissionTrace.active``.

    Returns
    -------
    ndarray of bool, shape (T, M)
        True where the AUV is active, and at the first inactive step after an active one
        (the step at which it reached its goal).
    """
    active = np.asarray(active, dtype=bool)
    rows = active.copy()
    rows[1:] |= active[:-1] & ~active[1:]
    return rows


def write_trajectories_csv(path: str | Path, result: MissionResult, frame=None) -> None:
    """Write ``trajectories.csv`` atomically.

    One row per AUV per trace step at which :func:`active_rows` is True, grouped by AUV
    (fleet order) and in time order. See the module docstring for the columns and the
    number formats; ``frame`` (a :class:`~auvfleet.scenario.geo.GeoFrame`) adds ``lat``,
    ``lon``, ``depth``.

    Raises
    ------
    ValueError
        When the trace's arrays do not agree in shape with each other and the fleet.
    """
    trace = result.trace
    _check_trace(trace, len(result.names), len(result.obstacle_names))
    t = np.asarray(trace.t, dtype=np.float64)
    pos = np.asarray(trace.positions, dtype=np.float64)
    heading = np.asarray(trace.headings, dtype=np.float64)
    speed = np.asarray(trace.speeds, dtype=np.float64)
    active = active_rows(trace.active)
    compass = compass_heading_deg(heading)
    geo = None if frame is None else frame.points_geodetic(pos).reshape(pos.shape)
    rows = (
        [
            name,
            _num(t[k], 4),
            *(_num(c, 4) for c in pos[k, i]),
            _num(heading[k, i], 6),
            _num(speed[k, i], 4),
            _num(compass[k, i], 3),
            *(() if geo is None else geo_cells(geo[k, i])),
        ]
        for i, name in enumerate(result.names)
        for k in np.flatnonzero(active[:, i])
    )
    header = TRAJECTORY_HEADER + (() if frame is None else GEO_HEADER)
    write_csv_atomic(path, header, rows)


def write_obstacles_csv(path: str | Path, result: MissionResult, frame=None) -> None:
    """Write ``obstacles.csv`` (``obstacle,t,x,y,z``, and ``lat,lon,depth`` when
    ``frame``, a :class:`~auvfleet.scenario.geo.GeoFrame`, is given) atomically.

    Every dynamic obstacle at every trace time, grouped by obstacle and in time order; a
    mission without dynamic obstacles gives the header alone.

    Raises
    ------
    ValueError
        When the trace's arrays do not agree in shape with each other and the obstacles.
    """
    trace = result.trace
    _check_trace(trace, len(result.names), len(result.obstacle_names))
    t = np.asarray(trace.t, dtype=np.float64)
    pos = np.asarray(trace.obstacle_positions, dtype=np.float64)
    geo = None if frame is None else frame.points_geodetic(pos).reshape(pos.shape)
    rows = (
        [
            name,
            _num(t[k], 4),
            *(_num(c, 4) for c in pos[k, j]),
            *(() if geo is None else geo_cells(geo[k, j])),
        ]
        for j, name in enumerate(result.obstacle_names)
        for k in range(t.size)
    )
    write_csv_atomic(path, OBSTACLE_HEADER + (() if frame is None else GEO_HEADER), rows)


# --- helpers ------------------------------------------------------------------------------


def _num(value: float, decimals: int) -> str:
    """``value`` with ``decimals`` decimals; an empty field when it is not finite."""
    value = float(value)
    return f"{value:.{decimals}f}" if math.isfinite(value) else ""


def _per_auv(value: Any, names: tuple[str, ...]) -> Any:
    """A per-AUV metric as a dict by AUV name (a dict or any other shape is kept)."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if (
        isinstance(value, (list, tuple))
        and len(value) == len(names)
        and all(v is None or np.isscalar(v) for v in value)
    ):
        return {str(n): v for n, v in zip(names, value, strict=True)}
    return value


def _check_trace(trace: MissionTrace, n_auv: int, n_obstacles: int) -> None:
    """Raise ValueError unless the trace's arrays agree with each other and the fleet."""
    n_t = int(np.asarray(trace.t).shape[0])
    expected = {
        "positions": (n_t, n_auv, 3),
        "headings": (n_t, n_auv),
        "speeds": (n_t, n_auv),
        "active": (n_t, n_auv),
        "obstacle_positions": (n_t, n_obstacles, 3),
    }
    for name, shape in expected.items():
        got = np.shape(getattr(trace, name))
        if got != shape:
            raise ValueError(f"mission trace: {name} has shape {got}, expected {shape}")
