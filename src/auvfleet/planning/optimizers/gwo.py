"""Grey wolf optimizer (the ``gwo`` baseline of Sun & Lv 2025 §6.3)."""

from __future__ import annotations

import numpy as np

from .base import Optimizer, Problem, register

__all__ = ["GWO", "gwo_positions"]


def gwo_positions(
    X: np.ndarray, leaders: np.ndarray, a: float, r1: np.ndarray, r2: np.ndarray
) -> np.ndarray:
    """Grey-wolf move: the mean of the three leader-guided positions (pure, vectorised).

    Parameters
    ----------
    X : numpy.ndarray, shape (P, n_var)
        Wolf positions.
    leaders : numpy.ndarray, shape (3, n_var)
        Alpha, beta and delta positions.
    a : float
        Control parameter, decreasing from 2 to 0 over the run.
    r1, r2 : numpy.ndarray, shape (3, P, n_var)
        Uniform random numbers in [0, 1), one pair per leader.

    Returns
    -------
    numpy.ndarray, shape (P, n_var)
        ``mean_L (L − A_L·|C_L·L − X|)`` with ``A = 2a·r1 − a`` and ``C = 2·r2``; not
        clipped.
    """
    A = 2.0 * a * r1 - a
    C = 2.0 * r2
    L = leaders[:, None, :]
    return (L - A * np.abs(C * L - X[None])).mean(axis=0)


@register
class GWO(Optimizer):
    """Grey wolf optimizer of Mirjalili, Mirjalili & Lewis (2014).

    Parameters
    ----------
    particles : int, default 100
        Pack size P.
    iterations : int, default 100
        Iterations T after the initial pack.
    a_start, a_end : float, default 2.0, 0.0
        The control parameter a decreases linearly from ``a_start`` to ``a_end``:
        in iteration t = 1 … T, a = a_start + (a_end − a_start)·(t − 1)/T, as in the
        authors' code (a is 2 for the first move and reaches 0 only in the limit).

    Notes
    -----
    Each wolf moves to the mean of three positions, each one guided by a leader
    L ∈ {α, β, δ}: X_L = L − A·|C·L − X|, with A = 2a·r1 − a and C = 2·r2 drawn per wolf
    and dimension. |A| > 1 (early, large a) pushes wolves away from the leaders
    (exploration), |A| < 1 pulls them in (exploitation).

    The leaders are "the first three best solutions obtained so far" (paper, §3.2): after
    every evaluation they are the three best of the previous leaders and the new pack.
    (The authors' code updates them wolf by wolf and, when a new alpha appears, drops the
    old alpha instead of demoting it to beta; the rule above follows the paper's text.)
    Random draws per iteration: r1 (3, P, n), then r2 (3, P, n).

    References
    ----------
    .. [1] S. Mirjalili, S. M. Mirjalili, A. Lewis, "Grey wolf optimizer", Advances in
       Engineering Software 69, pp. 46–61, 2014. doi:10.1016/j.advengsoft.2013.12.007
    """

    name = "gwo"

    def __init__(
        self,
        *,
        particles: int = 100,
        iterations: int = 100,
        a_start: float = 2.0,
        a_end: float = 0.0,
        seeding: str = "uniform",
    ) -> None:
        super().__init__(particles=particles, iterations=iterations, seeding=seeding)
        self.a_start = float(a_start)
        self.a_end = float(a_end)

    def _initialize(
        self, problem: Problem, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        self._X = self._clip(self._initial_population(problem, rng))
        F = self._evaluate(self._X, self._progress(0))
        self._leaders = np.empty((0, problem.n_var))
        self._leaders_f = np.empty(0)
        self._leaders_parts = tuple(np.empty(0) for _ in self._last_parts)
        self._update_leaders(self._X, F)
        return self._X, F

    def _step(
        self, problem: Problem, rng: np.random.Generator, iteration: int
    ) -> tuple[np.ndarray, np.ndarray]:
        a = self.a_start + (self.a_end - self.a_start) * (iteration - 1) / self.iterations
        # Leaders scored at an earlier, smaller penalty compete at this one.
        self._leaders_f = self._rescore(self._leaders_parts, self._progress(iteration))
        shape = (3, *self._X.shape)
        r1 = rng.random(shape)
        r2 = rng.random(shape)
        self._X = self._clip(gwo_positions(self._X, self._leaders, a, r1, r2))
        F = self._evaluate(self._X, self._progress(iteration))
        self._update_leaders(self._X, F)
        return self._X, F

    def _update_leaders(self, X: np.ndarray, F: np.ndarray) -> None:
        pool = np.concatenate([self._leaders, X])
        pool_f = np.concatenate([self._leaders_f, F])
        pool_parts = [
            np.concatenate([old, new])
            for old, new in zip(self._leaders_parts, self._last_parts, strict=True)
        ]
        # Stable: among equals the older leader keeps its rank. With P < 3 the pack's
        # best is repeated so that there are always three leaders.
        order = np.argsort(pool_f, kind="stable")[:3]
        order = np.resize(order, 3)
        self._leaders = pool[order]
        self._leaders_f = pool_f[order]
        self._leaders_parts = tuple(part[order] for part in pool_parts)
