"""``environment.json`` and ``environment.npz``: the published description of a resolved
environment. Other tools read these files, so names and shapes are a public interface:
add fields freely, rename none.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from auvfleet.environment.environment import Environment
from auvfleet.io.atomic import atomic_path, write_text_atomic

#: Version of the layout of environment.json / environment.npz.
FORMAT_VERSION = 1


def environment_summary(env: Environment, scenario) -> dict:
    """The content of ``environment.json`` as a dict of plain JSON types."""
    snaps = env.current_field.snapshots()
    cur = scenario.current
    return {
        "format_version": FORMAT_VERSION,
        "name": scenario.name,
        "seed": env.seed,
        "domain": {
            axis: [float(lo), float(hi)] for axis, (lo, hi) in zip("xyz", env.bounds, strict=True)
        },
        "terrain": {
            "resolution": list(env.terrain.resolution),
            "shape": list(env.terrain.heights.shape),
            "min": float(env.terrain.heights.min()),
            "max": float(env.terrain.heights.max()),
        },
        "seamounts": [
            {"center": list(m.center), "height": m.height, "sigma": list(m.sigma)}
            for m in scenario.seamounts
        ],
        "cylinders": [
            {"name": c.name, "center": list(c.center), "radius": c.radius, "height": c.height}
            for c in env.obstacles.cylinders
        ],
        "cuboids": [
            {"name": c.name, "corner": list(c.corner), "size": list(c.size), "height": c.height}
            for c in env.obstacles.cuboids
        ],
        "dynamic_obstacles": [
            {
                "name": name,
                "radius": float(radius),
                "start": env.dynamic.starts[i].tolist(),
                "waypoints": env.dynamic.waypoints[i, : env.dynamic.waypoint_counts[i]].tolist(),
            }
            for i, (name, radius) in enumerate(
                zip(env.dynamic.names, env.dynamic.radii, strict=True)
            )
        ],
        "current": {
            "mode": cur.mode,
            "layers_z": [float(z) for z in snaps["layers_z"]],
            "max_speed": float(env.current_field.max_speed),
            "grid": cur.grid,
            "grid_shape": [int(snaps["y"].size), int(snaps["x"].size)],
            "snapshots": int(snaps["t"].size),
            "dt": cur.snapshot_dt,
            "viscosity": cur.viscosity,
        },
        "auvs": [
            {"name": a.name, "start": list(a.start), "goal": list(a.goal), "speed": a.speed}
            for a in scenario.auvs
        ],
        "global_density": env.global_density,
    }


def write_environment_json(path: str | Path, env: Environment, scenario) -> dict:
    """Write ``environment.json`` atomically and return its content."""
    summary = environment_summary(env, scenario)
    write_text_atomic(path, json.dumps(summary, indent=2) + "\n")
    return summary


def write_environment_npz(path: str | Path, env: Environment) -> None:
    """Write ``environment.npz`` atomically.

    Arrays: ``terrain_x`` (nx,), ``terrain_y`` (ny,), ``terrain_z`` (ny, nx) heights with
    the forced obstacle heights, ``terrain_seabed`` (ny, nx) the seabed H(x, y) alone (what
    an AUV's altitude is measured from); ``current_x``, ``current_y``, ``current_layers_z``,
    ``current_t``, ``current_u``, ``current_v`` with shape (nt, nlayers, ny, nx).

    The axes are float64. ``terrain_z`` and ``terrain_seabed`` are float32 (7 significant
    digits: 0.01 mm at 100 m). ``current_u`` and ``current_v`` are float32 rounded to
    0.1 mm/s — far below any current a vehicle can feel, and the rounded values compress:
    the default scenario's file is 7 MB instead of 25 MB in float64 (12 MB in float32 unrounded).
    """
    snaps = env.current_field.snapshots()

    def current(a: np.ndarray) -> np.ndarray:
        return np.round(a, 4).astype(np.float32)

    arrays = {
        "terrain_x": env.terrain.x,
        "terrain_y": env.terrain.y,
        "terrain_z": env.elevation().astype(np.float32),
        "terrain_seabed": env.terrain.heights.astype(np.float32),
        "current_x": snaps["x"],
        "current_y": snaps["y"],
        "current_layers_z": snaps["layers_z"],
        "current_t": snaps["t"],
        "current_u": current(snaps["u"]),
        "current_v": current(snaps["v"]),
    }
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, **arrays)
