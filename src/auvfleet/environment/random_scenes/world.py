"""The world a fleet is placed in: terrain, solids and a kind's way of proposing AUVs;
the bodies of navigable water of a height grid and the proposer the grid kinds share."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from auvfleet.environment.obstacles import StaticObstacles
from auvfleet.environment.random_scenes.scales import _Scales
from auvfleet.environment.terrain import Terrain
from auvfleet.scenario.geo import GeoFrame

Proposal = tuple[NDArray[np.float64], NDArray[np.float64], float]
"""A proposed AUV: start (x, y), goal (x, y) [m], and the highest z its endpoints may have."""


@dataclass
class _World:
    """Terrain, solids and what a kind needs to propose AUVs and describe itself.

    ``propose(rng)`` draws a start and goal (x, y) likely to be blocked, or None;
    ``labels`` are the connected bodies of navigable water on the terrain grid (0: not
    navigable), None where every point of the water connects (seamounts).
    """

    terrain: Terrain
    solids: StaticObstacles
    propose: Callable[[np.random.Generator], Proposal | None]
    labels: NDArray[np.int32] | None
    toml: list[str]
    """The kind's sections of the TOML, after [domain]: [geo], [terrain], solids."""
    summary: str
    """What the scene is, for the header comment."""
    blocked_by: str
    """What blocks the straight lines, for the header comment."""
    make_files: Callable[[], dict[str, bytes]] = dict
    """The files the scenario names, by name: made once the scene is complete."""
    heights: NDArray[np.float64] | None = None
    frame: GeoFrame | None = None

    def component(self, xy: NDArray) -> int:
        """The label of the body of water at (x, y) (nearest node); -1 without labels."""
        if self.labels is None:
            return -1
        t = self.terrain
        i = int(np.clip(np.rint((xy[1] - t.y[0]) / (t.y[1] - t.y[0])), 0, t.y.size - 1))
        j = int(np.clip(np.rint((xy[0] - t.x[0]) / (t.x[1] - t.x[0])), 0, t.x.size - 1))
        return int(self.labels[i, j])


def _navigable_labels(heights: NDArray, s: _Scales) -> NDArray[np.int32]:
    """Connected bodies of water (4-neighbour) deep enough for an AUV with room."""
    mask = heights <= s.depth - s.surface_pad - s.alt_need
    labels, _ = ndimage.label(mask)
    return labels.astype(np.int32)


def _components_pick(
    labels: NDArray[np.int32], least_share: float
) -> tuple[list[NDArray[np.intp]], NDArray[np.float64]]:
    """The flat node indices of each body of water holding at least ``least_share`` of the
    navigable nodes, and the probability of picking each (∝ its size)."""
    counts = np.bincount(labels.ravel())
    counts[0] = 0
    total = counts.sum()
    big = [k for k in np.flatnonzero(counts) if counts[k] >= least_share * total]
    flat = labels.ravel()
    cells = [np.flatnonzero(flat == k) for k in big]
    sizes = np.array([c.size for c in cells], dtype=np.float64)
    return cells, sizes / max(sizes.sum(), 1.0)


def _line_peaks(terrain: Terrain, start: NDArray, goals: NDArray, samples: int = 64) -> NDArray:
    """The highest seabed [m] on the straight lines from ``start`` (2,) to each of ``goals``
    (k, 2), at the nearest nodes of ``samples`` points along each: a quick first look."""
    t = np.linspace(0.0, 1.0, samples)
    pts = start[None, None] + t[None, :, None] * (goals[:, None] - start[None, None])
    dx, dy = terrain.resolution
    j = np.clip(np.rint((pts[..., 0] - terrain.x[0]) / dx).astype(np.intp), 0, terrain.x.size - 1)
    i = np.clip(np.rint((pts[..., 1] - terrain.y[0]) / dy).astype(np.intp), 0, terrain.y.size - 1)
    return terrain.heights[i, j].max(axis=1)


def _grid_proposer(
    terrain: Terrain, labels: NDArray[np.int32], s: _Scales, ceiling: float
) -> Callable[[np.random.Generator], Proposal | None]:
    """Propose start and goal on nodes of one big body of water, far apart, the line
    between them crossing higher ground; the endpoints' ceiling keeps them below it."""
    cells, weights = _components_pick(labels, 0.05)
    nx = terrain.x.size
    res = s.resolution

    def nodes_xy(ks: NDArray, rng: np.random.Generator) -> NDArray:
        i, j = np.divmod(ks, nx)
        jitter = rng.uniform(-0.25, 0.25, (ks.size, 2)) * res
        return np.stack([terrain.x[j], terrain.y[i]], axis=1) + jitter

    def propose(rng: np.random.Generator) -> Proposal | None:
        if not cells:
            return None
        comp = cells[int(rng.choice(len(cells), p=weights))]
        start = nodes_xy(comp[rng.integers(comp.size, size=1)], rng)[0]
        goals = nodes_xy(comp[rng.integers(comp.size, size=32)], rng)
        goals = goals[np.linalg.norm(goals - start, axis=1) >= 0.45 * s.size]
        if goals.size == 0:
            return None
        # Endpoints below the highest ground between them, by 1.5 × the blocking depth.
        tops = _line_peaks(terrain, start, goals) - 1.5 * s.block_margin
        floor = float(terrain.height(start)) + s.alt_need
        fit = np.flatnonzero(tops >= floor)
        if fit.size == 0:
            return None
        k = int(fit[rng.integers(fit.size)])
        return start, goals[k], min(ceiling, float(tops[k]))

    return propose
