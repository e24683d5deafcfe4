"""The spread of several optimizer runs' convergence: median and quartiles per iteration.

A run's best-so-far fitness per iteration is its :attr:`OptimizeResult.history`; the
reproduction's tables and the sweep figures both summarise many runs by these bands.
"""

from __future__ import annotations

import numpy as np

__all__ = ["convergence_bands"]


def convergence_bands(curves: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Median, 25th and 75th percentile per iteration of runs' best-so-far curves.

    Parameters
    ----------
    curves : array_like, shape (n_runs, n_iterations)
        Best-so-far fitness per run and iteration; non-finite values (no finite fitness
        yet) are left out of that iteration's statistics.

    Returns
    -------
    median, q25, q75 : ndarray, shape (n_iterations,)
        NaN where no run has a finite value.
    """
    a = np.asarray(curves, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] == 0:
        raise ValueError(f"curves must have shape (n_runs, n_iterations), got {a.shape}")
    a = np.where(np.isfinite(a), a, np.nan)
    out = np.full((3, a.shape[1]), np.nan)
    ok = np.any(np.isfinite(a), axis=0)
    if ok.any():
        out[:, ok] = np.nanpercentile(a[:, ok], [50, 25, 75], axis=0)
    return out[0], out[1], out[2]
