"""Vehicle files: a plan's paths as QGroundControl plans and MOOS-IvP behaviours per AUV.

Names and layouts are a public interface (other tools read them): add fields freely,
rename none. Every file is written atomically (:func:`auvfleet.io.atomic.write_text_atomic`).
:func:`write_vehicle_files` thins each path (:func:`~auvfleet.io.waypoints.thin_waypoints`)
and writes the formats of :mod:`auvfleet.io.qgc_export` and :mod:`auvfleet.io.moos_export`;
the fleet's GeoJSON is :mod:`auvfleet.io.geojson_export`.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from auvfleet.io.atomic import write_text_atomic
from auvfleet.io.moos_export import moos_behaviour
from auvfleet.io.qgc_export import qgc_plan
from auvfleet.io.waypoints import as_points, checked_surface, thin_waypoints
from auvfleet.scenario.geo import GeoFrame

__all__ = ["write_vehicle_files"]


def write_vehicle_files(
    out_dir: str | Path,
    names: Sequence[str],
    paths_local: Sequence[ArrayLike],
    speeds: float | Sequence[float],
    frame: GeoFrame | None,
    *,
    z_surface: float,
    tolerance: float = 1.0,
) -> list[Path]:
    """Write ``out_dir/vehicles/<auv>.plan`` (with a frame) and ``<auv>.bhv`` per AUV.

    Parameters
    ----------
    out_dir : str or Path
        The run's output directory; ``vehicles/`` is created in it.
    names : sequence of str
        The AUVs, in fleet order. File names keep letters, digits, ``.``, ``_`` and
        ``-``; other characters become ``_``.
    paths_local : sequence of array_like, each (S, 3)
        Each AUV's sampled local path [m].
    speeds : float or sequence of float
        Cruise speed [m/s], one for all or one per AUV.
    frame : GeoFrame or None
        The geo frame; None writes no ``.plan`` (QGroundControl needs latitudes).
    z_surface : float
        The sea surface z [m]; must equal ``frame.z_surface`` when a frame is given.
    tolerance : float
        Thinning tolerance [m] (:func:`thin_waypoints`).

    Returns
    -------
    list of Path
        The files written, per AUV the ``.plan`` (if any) then the ``.bhv``.
    """
    names = [str(n) for n in names]
    if len(paths_local) != len(names):
        raise ValueError(f"{len(names)} names but {len(paths_local)} paths")
    if isinstance(speeds, (int, float, np.integer, np.floating)):
        speeds = [float(speeds)] * len(names)
    speeds = [float(s) for s in speeds]
    if len(speeds) != len(names):
        raise ValueError(f"{len(names)} names but {len(speeds)} speeds")
    z_surface = checked_surface(frame, z_surface)
    stems = [_file_stem(n) for n in names]
    if len(set(stems)) != len(stems):
        raise ValueError(f"AUV names collide as file names: {stems}")

    vdir = Path(out_dir) / "vehicles"
    vdir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for name, stem, path, speed in zip(names, stems, paths_local, speeds, strict=True):
        p = as_points(path, f"path of {name!r}")
        waypoints = p[thin_waypoints(p, tolerance)]
        if frame is not None:
            plan = qgc_plan(waypoints, frame, speed=speed)
            target = vdir / f"{stem}.plan"
            # Indented like QGroundControl's own files (they are small).
            write_text_atomic(target, json.dumps(plan, indent=4, allow_nan=False) + "\n")
            written.append(target)
        text = moos_behaviour(name, waypoints, speed=speed, frame=frame, z_surface=z_surface)
        target = vdir / f"{stem}.bhv"
        write_text_atomic(target, text)
        written.append(target)
    return written


def _file_stem(name: str) -> str:
    stem = re.sub(r"[^A-Za-z0-9._-]", "_", name).lstrip(".")
    if not stem:
        raise ValueError(f"AUV name {name!r} makes no file name")
    return stem
