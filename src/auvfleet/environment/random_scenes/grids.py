"""Kinds on a height grid written as ``terrain.npy``: ``islands`` (an island maze) and
``canyon`` (a plateau cut by a winding canyon)."""

from __future__ import annotations

from io import BytesIO

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from auvfleet._polyline import arc_length
from auvfleet.environment.obstacles import StaticObstacles
from auvfleet.environment.random_scenes.render import _v
from auvfleet.environment.random_scenes.scales import _Scales
from auvfleet.environment.random_scenes.world import (
    Proposal,
    _grid_proposer,
    _navigable_labels,
    _World,
)
from auvfleet.environment.terrain import Terrain
from auvfleet.scenario.terrain_grid import grid_axis


def _grid_file_world(
    heights: NDArray,
    s: _Scales,
    ceiling: float,
    summary: str,
    blocked_by: str,
    least_water: float,
) -> _World | None:
    """A world on the height grid ``heights`` (ny, nx) [m], written as ``terrain.npy``;
    None unless one body of navigable water covers ``least_water`` of the domain."""
    heights = np.round(heights, 3)
    heights = np.where(heights >= s.depth, s.depth, heights)
    x = grid_axis(0.0, s.size, s.resolution)
    terrain = Terrain(x, x.copy(), heights)
    labels = _navigable_labels(heights, s)
    counts = np.bincount(labels.ravel())[1:]
    if counts.size == 0 or counts.max() < least_water * heights.size:
        return None

    def npy() -> dict[str, bytes]:
        buf = BytesIO()
        np.save(buf, heights.astype(np.float64), allow_pickle=False)
        return {"terrain.npy": buf.getvalue()}

    lines = ["[terrain]", f"resolution = {_v(s.resolution)}"]
    lines += ['file = "terrain.npy"      # seabed heights z [m], shape (ny, nx)']
    return _World(
        terrain=terrain,
        solids=StaticObstacles(),
        propose=_grid_proposer(terrain, labels, s, ceiling),
        labels=labels,
        toml=lines,
        summary=summary,
        blocked_by=blocked_by,
        make_files=npy,
        heights=heights,
    )


def _smooth_field(rng: np.random.Generator, shape: tuple[int, int], cells: float) -> NDArray:
    """Gaussian-smoothed white noise of correlation ``cells`` nodes, mean 0, std 1."""
    f = ndimage.gaussian_filter(rng.standard_normal(shape), sigma=cells, mode="reflect")
    return (f - f.mean()) / f.std()


def _islands_world(rng: np.random.Generator, s: _Scales, seed: int) -> _World | None:
    """An island maze: thresholded smooth noise, land at the surface, shoaling coasts."""
    D = s.depth
    n = round(s.size / s.resolution) + 1
    f = _smooth_field(rng, (n, n), rng.uniform(0.04, 0.065) * s.size / s.resolution)
    land_share = rng.uniform(0.22, 0.38)
    threshold = float(np.quantile(f, 1.0 - land_share))
    width = rng.uniform(0.8, 1.4)  # shoaling width, in standard deviations of f
    deep = rng.uniform(0.08, 0.2) * D
    shoal = np.clip((f - (threshold - width)) / width, 0.0, 1.0) ** 1.5
    texture = 0.01 * D * _smooth_field(rng, (n, n), 2.0)
    heights = np.clip(deep + (D - deep) * shoal + texture, 0.0, D)
    heights[f >= threshold] = D
    return _grid_file_world(
        heights,
        s,
        D,
        f"an island maze: {100 * float(np.mean(heights >= D)):.0f} % land in islands that "
        "rise to the surface, channels between them",
        "an island",
        least_water=0.3,
    )


def _canyon_world(rng: np.random.Generator, s: _Scales, seed: int) -> _World | None:
    """A plateau (land, or water too shallow to fly over) cut by a winding canyon."""
    L, D, a0 = s.size, s.depth, s.altitude[0]
    n = round(L / s.resolution) + 1
    # The centreline: across the box along one axis, meandering about it.
    t = np.linspace(0.0, 1.0, max(2000, 8 * n))
    along = -0.05 * L + 1.1 * L * t
    waves = rng.uniform(1.0, 2.0)
    across = (
        rng.uniform(0.4, 0.6) * L
        + rng.uniform(0.12, 0.2) * L * np.sin(2 * np.pi * waves * t + rng.uniform(0, 2 * np.pi))
        + rng.uniform(0.0, 0.04) * L * np.sin(4 * np.pi * waves * t + rng.uniform(0, 2 * np.pi))
    )
    line = np.stack([along, across], axis=1)
    if rng.random() < 0.5:  # along y instead of x
        line = line[:, ::-1]
    half_width = rng.uniform(0.04, 0.065) * L
    floor = rng.uniform(0.08, 0.2) * D
    land = bool(rng.random() < 0.4)
    # Distance [m] of every node from the centreline: the nodes it passes through, then a
    # Euclidean distance transform (within half a cell of the exact distance).
    step = L / (n - 1)
    on_line = np.zeros((n, n), dtype=bool)
    ij = np.rint(line / step).astype(np.intp)
    ij = ij[np.all((ij >= 0) & (ij < n), axis=1)]
    on_line[ij[:, 1], ij[:, 0]] = True
    dist = ndimage.distance_transform_edt(~on_line) * step
    g = 1.0 / (1.0 + (dist / half_width) ** 6)
    if land:
        plateau = np.full((n, n), D)
        ceiling = D
    else:
        # Water over the plateau shallower than the altitude band's lower edge: no AUV
        # fits above it (the deepest spots, 3 sigma of the ripple, are still < 0.7·a0).
        top = D - rng.uniform(0.2, 0.5) * a0
        plateau = np.minimum(top + 0.05 * a0 * _smooth_field(rng, (n, n), 3.0), D)
        ceiling = float(plateau.min()) - 1.5 * s.block_margin
    bed = floor + 0.01 * D * _smooth_field(rng, (n, n), 4.0)
    heights = np.clip(plateau - (plateau - bed) * g, 0.0, D)
    where = "land" if land else f"water {D - float(plateau.mean()):.2g} m deep"
    world = _grid_file_world(
        heights,
        s,
        ceiling,
        f"a plateau ({where}) cut by a winding canyon {2 * half_width:.3g} m wide",
        "the plateau",
        least_water=0.05,
    )
    if world is None:
        return None
    # Starts and goals on the centreline, far apart along it: their chords cut the meanders.
    inside = np.all((line >= s.xy_margin) & (line <= L - s.xy_margin), axis=1)
    keep = line[inside]
    arc = arc_length(keep)

    def propose(rng: np.random.Generator) -> Proposal | None:
        a, b = rng.uniform(0.0, arc[-1], 2)
        if abs(a - b) < 0.3 * arc[-1]:
            return None
        points = []
        for d in (a, b):
            k = int(np.searchsorted(arc, d).clip(0, keep.shape[0] - 1))
            points.append(keep[k] + rng.uniform(-0.25, 0.25, 2) * half_width)
        return points[0], points[1], ceiling

    world.propose = propose
    return world
