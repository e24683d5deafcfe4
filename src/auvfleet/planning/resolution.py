"""The planner's resolution at any scale: samples per path and margins, from the scene.

The paper plans a 200 m box with 200 samples per path and fixed margins; a 40 km route
sampled 200 times is a sample every 200 m, coarser than any seabed grid, and a margin of
1 m does not cover what the seabed does between two such samples. ``[planner]`` takes
``"auto"`` for ``samples`` and ``altitude_margin``; a number is used as it is (the
built-in scenarios give the paper's numbers).

Decisions (issue 12, point 3; docs/decisions.md):

- **Route length.** L = 1.5 × the longest straight start–goal distance of the fleet: a
  route round what blocks a straight line is seldom longer (the terrain routes of the
  random scenes are 1.0–1.5 times theirs), and L is known before any route is searched.
- **Samples.** S = clip(⌈L / cell⌉, 200, 2000): a sample per terrain cell along the
  longest route, never fewer than the paper's 200 (the time grid of the pair terms takes
  the same count).
- **Altitude margin.** The seabed can rise between two samples h = L / (S − 1) apart by
  up to its slope × h/2 above both: the margin is the 99th percentile of the terrain's
  slope × h/2, at least 0.5 m (the percentile, not the maximum, so that a single cliff
  cell does not lift every path; the validator checks densely either way).
- **Clearance margin** stays the scenario's number: it keeps samples off the domain's
  faces too, the sea surface included, and h/2 (50 m at 30 km) would forbid the top of
  the water column; a spline's bulge between samples depends on its curvature, which
  the turning-radius constraint already bounds.
- **Knots** stay the scenario's number (10 by default). Measured on the random scenes at
  the paper's budget, 16 knots lost plans that 10 found (islands seed 1: feasible with
  10, two tight turns with 16; seed 0: 2 → 5 violation kinds), more dimensions for the
  same swarm; the terrain routes, not more knots, are what carry a plan round land.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["AUTO", "PathResolution", "path_resolution"]

#: The value of a ``[planner]`` field the planner derives from the scene.
AUTO = "auto"

_LEAST_SAMPLES = 200
_MOST_SAMPLES = 2000
_DETOUR = 1.5
_LEAST_MARGIN = 0.5


@dataclass(frozen=True)
class PathResolution:
    """What the planner samples and keeps in reserve: knots D, samples S, margins [m]."""

    knots: int
    samples: int
    altitude_margin: float
    clearance_margin: float


def path_resolution(scenario, env, *, starts=None, goals=None) -> PathResolution:
    """The resolution of ``scenario``'s planner in ``env``, ``"auto"`` fields derived.

    ``starts`` and ``goals`` (M, 3) [m] are the routes planned, by default the fleet's
    (a re-plan of one AUV passes its own).
    """
    p = scenario.planner
    if starts is None:
        starts = [a.start for a in scenario.auvs]
    if goals is None:
        goals = [a.goal for a in scenario.auvs]
    starts = np.asarray(starts, dtype=np.float64)
    goals = np.asarray(goals, dtype=np.float64)
    route = _DETOUR * float(np.max(np.linalg.norm(goals - starts, axis=1)))
    terrain = env.terrain
    dx, dy = (float(v) for v in terrain.resolution)
    cell = min(dx, dy)
    samples = p.samples
    if samples == AUTO:
        samples = int(np.clip(math.ceil(route / cell), _LEAST_SAMPLES, _MOST_SAMPLES))
    spacing = route / max(samples - 1, 1)
    altitude = p.altitude_margin
    if altitude == AUTO:
        gy, gx = np.gradient(np.asarray(terrain.heights, dtype=np.float64), dy, dx)
        slope = float(np.percentile(np.hypot(gx, gy), 99.0))
        altitude = max(_LEAST_MARGIN, slope * 0.5 * spacing)
    return PathResolution(int(p.knots), int(samples), float(altitude), float(p.clearance_margin))
