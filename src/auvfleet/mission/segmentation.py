"""Segmentation points on a global path: the local goals of the DWA (Sun & Lv 2025 §5.1).

λ_k = 1 − ‖c(p_k)‖/c_max + α·ρ_obs(p_k)/ρ_max is 1 in slack water far from obstacles,
below 1 where the current is strong and above 1 where obstacles are dense. The paper
wants the points denser in both cases, so (decision) the local spacing is
``spacing / (1 + |λ_k − 1|)``: the base spacing where λ = 1, down to a third of it at the
extremes. Points are placed where the cumulative "number of spacings" along the path
passes an integer, in one vectorised pass.
"""

from __future__ import annotations

import numpy as np

__all__ = ["segment_lambda", "segmentation_indices"]


def segment_lambda(env, points: np.ndarray, t: np.ndarray, alpha: float, density_max: float):
    """λ_k at ``points`` (S, 3) and times ``t`` (S,)."""
    c = np.linalg.norm(env.current(points, t)[..., :2], axis=-1)
    c_max = max(float(env.current_field.max_speed), 1e-12)
    rho = np.clip(env.density(points) / density_max, 0.0, 1.0)
    return 1.0 - np.clip(c / c_max, 0.0, 1.0) + alpha * rho


def segmentation_indices(
    env, points, t, *, spacing: float, alpha: float, density_max: float
) -> np.ndarray:
    """Indices into ``points`` (S, 3) of the segmentation points, increasing, ending at
    S − 1 (the goal); the start itself is not one."""
    points = np.asarray(points, dtype=np.float64)
    lam = segment_lambda(env, points, np.asarray(t, dtype=np.float64), alpha, density_max)
    local = spacing / (1.0 + np.abs(lam - 1.0))
    ds = np.linalg.norm(np.diff(points, axis=0), axis=1)
    count = np.concatenate([[0.0], np.cumsum(ds / (0.5 * (local[1:] + local[:-1])))])
    marks = np.flatnonzero(np.diff(np.floor(count)) > 0) + 1
    last = points.shape[0] - 1
    # Drop a mark that would sit within a third of a spacing of the goal.
    if marks.size and count[last] - count[marks[-1]] < 1.0 / 3.0:
        marks = marks[:-1]
    return np.append(marks, last).astype(np.int64)
