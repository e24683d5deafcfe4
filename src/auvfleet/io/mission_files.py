"""Mission files for vehicles and GIS, from a plan's (and a mission's) documents.

What ``auvfleet plan`` / ``auvfleet run`` write beside ``plan.json`` and what
``auvfleet export DIR`` writes again from a result folder:

- ``plan.geojson`` (geo scenarios): the planned paths;
- ``mission.geojson`` (geo scenarios, after a mission): the executed tracks;
- ``vehicles/<auv>.plan`` (geo scenarios): QGroundControl plans for ArduSub;
- ``vehicles/<auv>.bhv``: MOOS-IvP behaviour files (MOOS's grid for geo scenarios, the
  scenario's local metres otherwise).

Everything is read from the plan document alone (``plan.json`` carries the geo origin,
the surface and each AUV's cruise speed), so a folder can be exported without its
scenario.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np

from auvfleet.io.geojson_export import plan_geojson, write_geojson
from auvfleet.io.vehicle_export import write_vehicle_files
from auvfleet.scenario.geo import GeoFrame, document_frame

__all__ = [
    "ExportError",
    "export_folder",
    "frame_of",
    "read_trajectories_csv",
    "write_mission_files",
]

#: Why a scenario without ``[geo]`` gets only the MOOS files.
NO_GEO_REASON = (
    "plan.geojson, mission.geojson and vehicles/*.plan skipped: the scenario has no [geo] "
    "origin, so its paths have no latitude and longitude (the MOOS files are in local metres)"
)
#: Why an infeasible plan gets no vehicle files.
INFEASIBLE_REASON = (
    "vehicles/ not written: the plan is infeasible (the validator's violations are in "
    "plan.json), and a vehicle must not be given a path that collides or breaks the surface"
)


class ExportError(ValueError):
    """A plan or result folder that cannot be exported; one line naming file and problem."""


def frame_of(plan_doc: dict[str, Any]) -> GeoFrame | None:
    """The geo frame a plan document records, or None (no ``[geo]``)."""
    return document_frame(plan_doc.get("geo"))


def write_mission_files(
    out: str | Path,
    plan_doc: dict[str, Any],
    tracks: dict[str, np.ndarray] | None = None,
    mission: dict[str, Any] | None = None,
    *,
    source: str = "plan.json",
) -> tuple[list[Path], str | None]:
    """Write the vehicle and GIS files of a plan (and of its mission's tracks).

    Parameters
    ----------
    out : path
        The result folder.
    plan_doc : dict
        The plan's document (``plan.json``, or ``result.json``'s ``plan``).
    tracks : dict, optional
        Executed track (N, 3) [m] per AUV name, for ``mission.geojson``.
    mission : dict, optional
        ``result.json``'s ``mission`` part: ``arrival_times`` and ``reached`` go into the
        tracks' properties.
    source : str
        The file the document came from, for error messages.

    Returns
    -------
    written : list of Path
    skipped : str or None
        What was not written and why: the geo files of a scenario without ``[geo]``, the
        vehicle files of an infeasible plan (its GeoJSON is written, with
        ``"feasible": false`` in every feature, for inspection).

    Raises
    ------
    ExportError
        When the document lacks what the files need.
    """
    out = Path(out)
    paths = plan_doc.get("paths")
    if not paths:
        raise ExportError(f"{source}: no paths to export")
    if "z_surface" not in plan_doc or any("speed" not in p for p in paths):
        raise ExportError(
            f"{source}: no sea surface or cruise speeds recorded (written by an older "
            "auvfleet); plan again to export it"
        )
    names = [str(p["auv"]) for p in paths]
    points = [np.asarray(p["points"], dtype=np.float64).reshape(-1, 3) for p in paths]
    speeds = [float(p["speed"]) for p in paths]
    frame = frame_of(plan_doc)
    z_surface = float(plan_doc["z_surface"])
    feasible = bool(plan_doc.get("feasible", False))
    written: list[Path] = []
    skipped = [] if frame is not None else [NO_GEO_REASON]
    if frame is not None:
        arrivals = (plan_doc.get("validation") or {}).get("arrival_times") or {}
        doc = plan_geojson(
            names,
            points,
            frame,
            properties=[
                {"arrival_time": arrivals.get(n), "kind": "planned", "feasible": feasible}
                for n in names
            ],
        )
        write_geojson(out / "plan.geojson", doc)
        written.append(out / "plan.geojson")
        if tracks is not None:
            mission = mission or {}
            arrived = mission.get("arrival_times") or {}
            reached = mission.get("reached") or {}
            flown = [n for n in names if n in tracks]
            doc = plan_geojson(
                flown,
                [tracks[n] for n in flown],
                frame,
                properties=[
                    {"arrival_time": arrived.get(n), "reached": reached.get(n), "kind": "executed"}
                    for n in flown
                ],
            )
            write_geojson(out / "mission.geojson", doc)
            written.append(out / "mission.geojson")
    if feasible:
        try:
            written += write_vehicle_files(out, names, points, speeds, frame, z_surface=z_surface)
        except ValueError as exc:  # a path the vehicle formats cannot carry
            raise ExportError(f"{source}: cannot write the vehicle files: {exc}") from None
    else:
        skipped.append(INFEASIBLE_REASON)
    return written, ("; ".join(skipped) or None)


def read_trajectories_csv(path: str | Path) -> dict[str, np.ndarray]:
    """The executed track (N, 3) [m] of every AUV in a ``trajectories.csv``."""
    tracks: dict[str, list[list[float]]] = {}
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            for row in csv.DictReader(fh):
                tracks.setdefault(row["auv"], []).append(
                    [float(row["x"]), float(row["y"]), float(row["z"])]
                )
    except (OSError, KeyError, ValueError, UnicodeDecodeError) as exc:
        raise ExportError(f"{path}: not a readable trajectories.csv ({exc})") from None
    return {name: np.asarray(rows) for name, rows in tracks.items()}


def export_folder(
    folder: str | Path, out: str | Path | None = None
) -> tuple[list[Path], str | None]:
    """Write the mission files of a ``plan.json`` or ``result.json`` folder.

    ``result.json`` (with ``trajectories.csv`` beside it) is preferred: it adds the
    executed tracks. ``out`` defaults to ``folder``.
    """
    folder = Path(folder)
    out = folder if out is None else Path(out)
    result, plan = folder / "result.json", folder / "plan.json"
    mission = tracks = None
    if result.is_file():
        doc = _read_json(result)
        if not isinstance(doc.get("plan"), dict):
            raise ExportError(f"{result}: no 'plan' in this result.json")
        plan_doc, mission, source = doc["plan"], doc.get("mission"), str(result)
        if (folder / "trajectories.csv").is_file():
            tracks = read_trajectories_csv(folder / "trajectories.csv")
    elif plan.is_file():
        plan_doc, source = _read_json(plan), str(plan)
    else:
        raise ExportError(f"{folder}: no plan.json or result.json to export")
    out.mkdir(parents=True, exist_ok=True)
    return write_mission_files(out, plan_doc, tracks, mission, source=source)


def _read_json(path: Path) -> dict[str, Any]:
    try:
        doc = json.loads(path.read_text("utf-8"))
    except (OSError, ValueError) as exc:
        raise ExportError(f"{path}: not readable JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise ExportError(f"{path}: not a JSON object")
    return doc
