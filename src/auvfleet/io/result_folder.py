"""Read a result folder back: what the mission viewer draws, from the files alone.

A folder that ``auvfleet run`` wrote holds everything the viewer needs without the
scenario (which the folder does not keep): ``result.json`` (the plan and the mission's
outcome), ``trajectories.csv`` and ``obstacles.csv`` (every step of every AUV and moving
obstacle), ``environment.json`` (domain, solids, moving obstacles' radii, current layers)
and ``environment.npz`` (the terrain grid and the current snapshots). A folder that
``auvfleet plan`` wrote holds ``plan.json`` only; the environment files are used when they
are there (``auvfleet env SCENARIO --out DIR`` writes them).

Every problem is a :class:`FolderError` whose message is one line naming the file.
"""

from __future__ import annotations

import csv
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "MISSION_FILES",
    "EnvironmentData",
    "FolderError",
    "MissionFolder",
    "PlanFolder",
    "read_environment",
    "read_mission_folder",
    "read_plan_folder",
    "read_rows",
]

#: The files of a mission folder the viewer reads, in the order they are checked.
MISSION_FILES = (
    "result.json",
    "trajectories.csv",
    "obstacles.csv",
    "environment.json",
    "environment.npz",
)


class FolderError(ValueError):
    """A result folder that cannot be read; the message is one line naming the file."""


@dataclass
class EnvironmentData:
    """The environment as ``environment.json`` and ``environment.npz`` publish it.

    Attributes
    ----------
    doc : dict
        ``environment.json``.
    terrain_x, terrain_y : ndarray, shapes (nx,), (ny,)
        Terrain grid axes [m].
    seabed : ndarray, shape (ny, nx)
        Seabed height H(x, y) [m]: ``terrain_seabed`` of the npz, or for a folder written
        before that array existed ``terrain_z`` (the seabed with the solids' footprints
        raised to their tops).
    current_x, current_y, current_layers_z, current_t : ndarray
        Current grid axes [m], layer heights [m], snapshot times [s].
    current_u, current_v : ndarray, shape (nt, nlayers, ny, nx)
        Current components [m/s].
    """

    doc: dict[str, Any]
    terrain_x: np.ndarray
    terrain_y: np.ndarray
    seabed: np.ndarray
    current_x: np.ndarray
    current_y: np.ndarray
    current_layers_z: np.ndarray
    current_t: np.ndarray
    current_u: np.ndarray
    current_v: np.ndarray

    def seabed_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Seabed height [m] at (x, y) [m] by bilinear interpolation, clamped at the edges
        (as :class:`~auvfleet.environment.terrain.Terrain` does)."""
        gx, gy, h = self.terrain_x, self.terrain_y, self.seabed
        fx = np.clip((np.asarray(x) - gx[0]) / (gx[1] - gx[0]), 0.0, gx.size - 1.0)
        fy = np.clip((np.asarray(y) - gy[0]) / (gy[1] - gy[0]), 0.0, gy.size - 1.0)
        ix = np.minimum(fx.astype(np.int64), gx.size - 2)
        iy = np.minimum(fy.astype(np.int64), gy.size - 2)
        tx, ty = fx - ix, fy - iy
        low = h[iy, ix] * (1.0 - tx) + h[iy, ix + 1] * tx
        high = h[iy + 1, ix] * (1.0 - tx) + h[iy + 1, ix + 1] * tx
        return low * (1.0 - ty) + high * ty


@dataclass
class MissionFolder:
    """A folder ``auvfleet run`` wrote, read back.

    Attributes
    ----------
    folder : Path
    plan : dict
        ``result.json``'s ``plan`` (the ``plan.json`` document).
    mission : dict
        ``result.json``'s ``mission``.
    tracks : dict of str to dict of str to ndarray
        Per AUV (fleet order), the columns of its ``trajectories.csv`` rows as float
        arrays: ``t``, ``x``, ``y``, ``z``, ``speed``, ``heading``, and ``lat``, ``lon``,
        ``depth`` in a geo scenario.
    obstacles : dict of str to dict of str to ndarray
        Per moving obstacle, the columns of its ``obstacles.csv`` rows (``t``, ``x``, ``y``,
        ``z``, ...).
    environment : EnvironmentData
    """

    folder: Path
    plan: dict[str, Any]
    mission: dict[str, Any]
    tracks: dict[str, dict[str, np.ndarray]]
    obstacles: dict[str, dict[str, np.ndarray]]
    environment: EnvironmentData


@dataclass
class PlanFolder:
    """A folder ``auvfleet plan`` wrote (``plan.json``), with its environment if present."""

    folder: Path
    plan: dict[str, Any]
    environment: EnvironmentData | None = field(default=None)


def read_mission_folder(folder: str | Path) -> MissionFolder:
    """Read the files of :data:`MISSION_FILES` from ``folder``.

    Raises
    ------
    FolderError
        A file missing or unreadable (the first one, by name).
    """
    folder = Path(folder)
    for name in MISSION_FILES:
        if not (folder / name).is_file():
            raise FolderError(
                f"{folder / name}: missing (the mission viewer needs "
                f"{', '.join(MISSION_FILES)} as `auvfleet run` writes them)"
            )
    doc = _read_json(folder / "result.json")
    plan, mission = doc.get("plan"), doc.get("mission")
    if not isinstance(plan, dict) or not isinstance(mission, dict):
        raise FolderError(f"{folder / 'result.json'}: no 'plan' and 'mission' objects")
    _check_plan(plan, folder / "result.json")
    tracks = read_rows(folder / "trajectories.csv", "auv", ("t", "x", "y", "z", "speed"))
    names = [str(p["auv"]) for p in plan["paths"]]
    unknown = sorted(set(tracks) - set(names))
    if unknown:
        raise FolderError(
            f"{folder / 'trajectories.csv'}: AUV {unknown[0]!r} is not in result.json's plan"
        )
    obstacles = read_rows(folder / "obstacles.csv", "obstacle", ("t", "x", "y", "z"))
    env = read_environment(folder)
    radii = {d["name"] for d in env.doc.get("dynamic_obstacles", [])}
    missing = sorted(set(obstacles) - radii)
    if missing:
        raise FolderError(
            f"{folder / 'environment.json'}: no moving obstacle {missing[0]!r} of obstacles.csv"
        )
    return MissionFolder(
        folder=folder,
        plan=plan,
        mission=mission,
        tracks={n: tracks[n] for n in names if n in tracks},
        obstacles=obstacles,
        environment=env,
    )


def read_plan_folder(folder: str | Path) -> PlanFolder:
    """Read ``plan.json`` from ``folder``, and the environment files when both are there.

    Raises
    ------
    FolderError
        ``plan.json`` missing or unreadable, or an environment file unreadable.
    """
    folder = Path(folder)
    path = folder / "plan.json"
    if not path.is_file():
        raise FolderError(f"{path}: missing (nor is there a result.json to view)")
    plan = _read_json(path)
    _check_plan(plan, path)
    env = None
    if (folder / "environment.json").is_file() and (folder / "environment.npz").is_file():
        env = read_environment(folder)
    return PlanFolder(folder=folder, plan=plan, environment=env)


def read_environment(folder: str | Path) -> EnvironmentData:
    """Read ``environment.json`` and ``environment.npz`` from ``folder``."""
    folder = Path(folder)
    doc = _read_json(folder / "environment.json")
    if not isinstance(doc.get("domain"), dict):
        raise FolderError(f"{folder / 'environment.json'}: no 'domain'")
    path = folder / "environment.npz"
    need = ("terrain_x", "terrain_y", "terrain_z", "current_x", "current_y")
    need += ("current_layers_z", "current_t", "current_u", "current_v")
    try:
        with np.load(path, allow_pickle=False) as npz:
            missing = [k for k in need if k not in npz.files]
            if missing:
                raise FolderError(f"{path}: no array {missing[0]!r}")
            arrays = {k: np.asarray(npz[k]) for k in need}
            seabed = npz["terrain_seabed"] if "terrain_seabed" in npz.files else arrays["terrain_z"]
            seabed = np.asarray(seabed, dtype=np.float64)
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        if isinstance(exc, FolderError):
            raise
        raise FolderError(f"{path}: not a readable environment.npz ({exc})") from None
    if seabed.shape != (arrays["terrain_y"].size, arrays["terrain_x"].size):
        raise FolderError(f"{path}: terrain of shape {seabed.shape} does not fit its axes")
    del arrays["terrain_z"]
    return EnvironmentData(doc=doc, seabed=seabed, **arrays)


def read_rows(
    path: str | Path, key: str, required: tuple[str, ...]
) -> dict[str, dict[str, np.ndarray]]:
    """The numeric columns of a CSV grouped by its ``key`` column, in file order.

    Empty cells (a non-finite value) read as NaN.

    Raises
    ------
    FolderError
        The file unreadable, a column of ``required`` missing, a cell not a number.
    """
    rows: dict[str, list[list[str]]] = {}
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.reader(fh)
            header = next(reader, None)
            if header is None or key not in header:
                raise FolderError(f"{path}: no {key!r} column")
            for column in required:
                if column not in header:
                    raise FolderError(f"{path}: no {column!r} column")
            k = header.index(key)
            for line, row in enumerate(reader, start=2):
                if len(row) != len(header):
                    raise FolderError(
                        f"{path}: line {line} has {len(row)} fields, not {len(header)}"
                    )
                rows.setdefault(row[k], []).append(row)
    except (OSError, UnicodeDecodeError) as exc:
        raise FolderError(f"{path}: not readable ({exc})") from None
    columns = [c for c in header if c != key]
    out: dict[str, dict[str, np.ndarray]] = {}
    for name, group in rows.items():
        cells = np.array(group, dtype=object)
        out[name] = {}
        for c in columns:
            raw = cells[:, header.index(c)]
            try:
                out[name][c] = np.array([float(v) if v else np.nan for v in raw])
            except ValueError:
                raise FolderError(f"{path}: column {c!r} of {name!r} is not numeric") from None
    return out


def _check_plan(plan: dict[str, Any], source: Path) -> None:
    paths = plan.get("paths")
    if not isinstance(paths, list) or not paths:
        raise FolderError(f"{source}: no paths in the plan")
    for p in paths:
        if not isinstance(p, dict) or "auv" not in p or "points" not in p:
            raise FolderError(f"{source}: a path without 'auv' and 'points'")
    if "z_surface" not in plan:
        raise FolderError(f"{source}: no sea surface recorded (written by an older auvfleet)")


def _read_json(path: Path) -> dict[str, Any]:
    try:
        doc = json.loads(path.read_text("utf-8"))
    except (OSError, ValueError) as exc:
        raise FolderError(f"{path}: not readable JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise FolderError(f"{path}: not a JSON object")
    return doc
