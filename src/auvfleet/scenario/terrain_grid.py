"""The terrain grid a scenario implies: node coordinates from its domain and resolution.

The loader needs the grid to check a terrain file's shape and to resample a bathymetry
file onto it, before any environment is built; the environment builds its
:class:`~auvfleet.environment.terrain.Terrain` on the same nodes.
"""

from __future__ import annotations

import numpy as np

from auvfleet.scenario.model import Scenario

__all__ = ["grid_axis", "terrain_axes"]


def grid_axis(lo: float, hi: float, resolution: float) -> np.ndarray:
    """Node coordinates covering [lo, hi] with a spacing as close to ``resolution`` as fits.

    The end points are always nodes, so the grid covers the domain exactly.
    """
    n = max(2, round((hi - lo) / resolution) + 1)
    return np.linspace(lo, hi, n)


def terrain_axes(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """Node coordinates (x (nx,), y (ny,)) of the terrain grid [m]."""
    res = scenario.terrain.resolution
    return grid_axis(*scenario.domain.x, res), grid_axis(*scenario.domain.y, res)
