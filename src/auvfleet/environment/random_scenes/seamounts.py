"""Kind ``seamounts``: the procedural terrain of the paper's §2.1 with a field of Gaussian
seamounts, sonar cylinders and reef cuboids."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auvfleet.environment.build import build_obstacles, build_terrain
from auvfleet.environment.random_scenes.render import _count, _v
from auvfleet.environment.random_scenes.scales import _Scales, _sig
from auvfleet.environment.random_scenes.world import Proposal, _World
from auvfleet.scenario.model import Scenario


def _seamounts_world(rng: np.random.Generator, s: _Scales, seed: int) -> _World | None:
    """Procedural terrain with 4–8 seamounts, 1–3 cylinders and 1–3 cuboids."""
    L, D, nd = s.size, s.depth, s.decimals
    v = D / 80.0  # vertical scale of the default's procedural terrain
    h = L / 200.0  # horizontal scale
    procedural = {
        "amplitude": _sig(2.0 * v),
        "scale": _sig(10.0 * h),
        "offset": _sig(8.0 * v),
        "noise_std": _sig(1.0 * v),
        "noise_length": _sig(4.0 * h),
        "roughness_std": _sig(0.5 * v),
    }
    mounts = []
    for _ in range(int(rng.integers(4, 9))):
        mounts.append(
            {
                "center": [round(float(c), nd) for c in rng.uniform(0.1 * L, 0.9 * L, 2)],
                "height": _sig(rng.uniform(0.35, 0.7) * D),
                "sigma": [_sig(c) for c in rng.uniform(0.05 * L, 0.1 * L, 2)],
            }
        )
    cylinders = []
    for k in range(int(rng.integers(1, 4))):
        cylinders.append(
            {
                "name": f"sonar-{k + 1}",
                "center": [round(float(c), nd) for c in rng.uniform(0.15 * L, 0.85 * L, 2)],
                "radius": _sig(rng.uniform(0.035, 0.06) * L),
                "height": _sig(rng.uniform(0.6, 0.85) * D),
            }
        )
    cuboids = []
    for k in range(int(rng.integers(1, 4))):
        size = [_sig(c) for c in rng.uniform(0.05 * L, 0.1 * L, 2)]
        corner = [round(float(rng.uniform(0.1 * L, 0.9 * L - size[i])), nd) for i in range(2)]
        cuboids.append(
            {
                "name": f"reef-{k + 1}",
                "corner": corner,
                "size": size,
                "height": _sig(rng.uniform(0.35, 0.6) * D),
            }
        )
    partial = Scenario.model_validate(
        {
            "name": "partial",
            "seed": seed,
            "domain": {"x": [0.0, L], "y": [0.0, L], "z": [0.0, D]},
            "terrain": {"resolution": s.resolution, "procedural": procedural},
            "seamounts": mounts,
            "cylinders": cylinders,
            "cuboids": cuboids,
            "current": {"mode": "frozen", "layers": [{"z": 0.0, "background": [0.0, 0.0]}]},
            "auvs": [{"name": "x", "start": [0.0, 0.0, 0.0], "goal": [0.0, 0.0, 0.0]}],
        }
    )
    terrain = build_terrain(partial)
    solids = build_obstacles(partial)
    # Blockers: (centre (x, y), half-width [m], top z [m]).
    blockers = [
        (np.array(m["center"]), min(m["sigma"]), float(terrain.height(np.array(m["center"]))))
        for m in mounts
    ]
    blockers += [(np.array(c["center"]), c["radius"], c["height"]) for c in cylinders]
    blockers += [
        (np.array(c["corner"]) + 0.5 * np.array(c["size"]), 0.5 * min(c["size"]), c["height"])
        for c in cuboids
    ]

    def propose(rng: np.random.Generator) -> Proposal | None:
        centre, half, top = blockers[int(rng.integers(len(blockers)))]
        theta = rng.uniform(0.0, 2.0 * math.pi)
        u = np.array([math.cos(theta), math.sin(theta)])
        c = centre + rng.uniform(-0.3, 0.3) * half * np.array([-u[1], u[0]])
        back = _ray_to_box(c, -u, s.xy_margin, L - s.xy_margin)
        ahead = _ray_to_box(c, u, s.xy_margin, L - s.xy_margin)
        if back < 0.2 * L or ahead < 0.2 * L:
            return None
        start = c - rng.uniform(0.6, 1.0) * back * u
        goal = c + rng.uniform(0.6, 1.0) * ahead * u
        if np.linalg.norm(goal - start) < 0.45 * L:
            return None
        return start, goal, top - 1.5 * s.block_margin

    lines = ["[terrain]", f"resolution = {_v(s.resolution)}", "", "[terrain.procedural]"]
    lines += [f"{k} = {_v(val)}" for k, val in procedural.items()]
    for m in mounts:
        lines += ["", "[[seamounts]]"] + [f"{k} = {_v(val)}" for k, val in m.items()]
    for c in cylinders:
        lines += ["", "[[cylinders]]"] + [f"{k} = {_v(val)}" for k, val in c.items()]
    for c in cuboids:
        lines += ["", "[[cuboids]]"] + [f"{k} = {_v(val)}" for k, val in c.items()]
    return _World(
        terrain=terrain,
        solids=solids,
        propose=propose,
        labels=None,
        toml=lines,
        summary=(
            f"procedural seabed with {_count(len(mounts), 'Gaussian seamount')}, "
            f"{_count(len(cylinders), 'sonar cylinder')} and {_count(len(cuboids), 'reef cuboid')}"
        ),
        blocked_by="a seamount or a solid",
    )


def _ray_to_box(p: NDArray, u: NDArray, lo: float, hi: float) -> float:
    """Distance [m] from ``p`` along unit ``u`` to the square [lo, hi]² (0 if outside)."""
    t = math.inf
    for k in range(2):
        if u[k] > 1e-12:
            t = min(t, (hi - p[k]) / u[k])
        elif u[k] < -1e-12:
            t = min(t, (lo - p[k]) / u[k])
    return max(t, 0.0)
