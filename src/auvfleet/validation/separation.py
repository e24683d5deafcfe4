"""Separation between AUVs on a common time grid, with the closest approach within each step."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from auvfleet.validation.report import Violation
from auvfleet.validation.sample_checks import violating_runs

__all__ = ["positions_on_grid", "separation_violations", "time_grid"]


def positions_on_grid(grid: NDArray, t: NDArray, points: NDArray) -> NDArray:
    """Positions at ``grid`` times, linear between samples, held before start and after end."""
    return np.stack([np.interp(grid, t, points[:, k]) for k in range(3)], axis=-1)


def separation_violations(
    names: Sequence[str], grid: NDArray, positions: NDArray, d_safe: float
) -> tuple[list[Violation], float]:
    """Pairs closer than ``d_safe`` on the time grid, and the fleet's least separation.

    Within each grid step both AUVs move linearly, so the closest approach of their relative
    motion over the step is found in closed form; a step is violating when that minimum is
    below ``d_safe``. This also catches a brief approach between two grid times.
    """
    violations: list[Violation] = []
    least = math.inf
    m = len(names)
    for i in range(m):
        for j in range(i + 1, m):
            rel = positions[i] - positions[j]
            if grid.size == 1:
                s = np.zeros(1)
                closest = np.linalg.norm(rel, axis=1)
                step = np.zeros(1)
            else:
                a, b = rel[:-1], np.diff(rel, axis=0)
                bb = np.sum(b * b, axis=1)
                s = np.clip(-np.sum(a * b, axis=1) / np.where(bb > 0, bb, 1.0), 0.0, 1.0) * (bb > 0)
                closest = np.linalg.norm(a + s[:, None] * b, axis=1)
                step = np.diff(grid)
            least = min(least, float(np.min(closest)))
            worst, count = violating_runs(closest < d_safe, closest)
            for k, n in zip(worst, count, strict=True):
                p = positions[i, k]
                if grid.size > 1:
                    p = p + s[k] * (positions[i, k + 1] - positions[i, k])
                violations.append(
                    Violation(
                        auv=names[i],
                        kind="separation",
                        t=float(grid[k] + s[k] * step[k]),
                        position=tuple(float(v) for v in p),
                        detail=f"{closest[k]:.2f} m from {names[j]} (d_safe {d_safe:g} m)",
                        other=names[j],
                        count=int(n),
                    )
                )
    return violations, least


def time_grid(t0: float, t1: float, step: float) -> NDArray[np.float64]:
    if not (t1 > t0) or not math.isfinite(step):
        return np.array([t0])
    n = math.ceil((t1 - t0) / step - 1e-9)
    return t0 + step * np.arange(n + 1)
