"""Benchmark problems for the optimizers, in the :class:`~.optimizers.base.Problem` form.

All evaluate a population ``X`` of shape ``(n_pop, n_var)`` at once and return a fitness
of shape ``(n_pop,)``, minimised; they ignore ``progress`` (no dynamic penalty).

- :class:`Sphere` and :class:`Rastrigin`: the classic unimodal and multimodal test
  functions, minimum 0.
- :class:`NonFiniteTrap`: a sphere that returns NaN, -inf and +inf on parts of the box, to
  check that optimizers neither crash on nor are fooled by non-finite fitness.
- :class:`RecordingProblem`: wraps a problem and keeps every population it was asked to
  evaluate, to check bounds and budgets from the outside.
"""

from __future__ import annotations

import numpy as np

from .optimizers.base import Problem

__all__ = ["NonFiniteTrap", "Rastrigin", "RecordingProblem", "Sphere"]


class Sphere:
    """Sphere function f(x) = Σ (x_i − s_i)² on [−bound, bound]^n_var.

    Parameters
    ----------
    n_var : int, default 30
        Dimension.
    bound : float, default 100
        Half-width of the box (the usual [−100, 100]^n).
    shift : float or array_like of shape (n_var,), default 0
        Location s of the minimum (f = 0). A shift moves the optimum away from the origin,
        which exposes optimizers biased towards it; a shift outside the box puts the
        constrained minimum on the boundary.
    """

    def __init__(self, n_var: int = 30, bound: float = 100.0, shift: float | np.ndarray = 0.0):
        self.n_var = int(n_var)
        self.lower = np.full(self.n_var, -float(bound))
        self.upper = np.full(self.n_var, float(bound))
        self.shift = np.broadcast_to(np.asarray(shift, dtype=float), (self.n_var,)).copy()

    def evaluate(self, X: np.ndarray, progress: float = 1.0) -> np.ndarray:
        """Fitness (n_pop,) of X (n_pop, n_var)."""
        return np.sum((np.asarray(X, dtype=float) - self.shift) ** 2, axis=1)


class Rastrigin:
    """Rastrigin function f(x) = 10·n + Σ (x_i² − 10·cos(2π x_i)) on [−bound, bound]^n.

    Parameters
    ----------
    n_var : int, default 30
        Dimension.
    bound : float, default 5.12
        Half-width of the box (the usual [−5.12, 5.12]^n).

    Notes
    -----
    Highly multimodal: a local minimum near every integer point, the global one f = 0 at
    the origin; a local minimum with k coordinates at ±1 has f ≈ k.

    References
    ----------
    .. [1] L. A. Rastrigin, *Systems of extremal control*, Nauka, Moscow, 1974.
    """

    def __init__(self, n_var: int = 30, bound: float = 5.12):
        self.n_var = int(n_var)
        self.lower = np.full(self.n_var, -float(bound))
        self.upper = np.full(self.n_var, float(bound))

    def evaluate(self, X: np.ndarray, progress: float = 1.0) -> np.ndarray:
        """Fitness (n_pop,) of X (n_pop, n_var)."""
        X = np.asarray(X, dtype=float)
        return 10.0 * self.n_var + np.sum(X**2 - 10.0 * np.cos(2.0 * np.pi * X), axis=1)


class NonFiniteTrap:
    """A shifted sphere on [−10, 10]^n whose fitness is non-finite on parts of the box.

    Parameters
    ----------
    n_var : int, default 5
        Dimension (≥ 2).

    Notes
    -----
    f(x) = Σ (x_i − s_i)² with s = (−4, 4, 0, …, 0), except

    - NaN where x_0 > 5,
    - −inf where x_0 < −5 (a "winning" value a careless optimizer would keep),
    - +inf where x_1 > 5.

    The finite region is −5 ≤ x_0 ≤ 5, x_1 ≤ 5, and contains the minimum f = 0 at s, close
    to the −inf and +inf regions so that a search near the optimum keeps hitting them.
    """

    nan_above = 5.0  # x_0 > nan_above → NaN
    neg_inf_below = -5.0  # x_0 < neg_inf_below → −inf
    pos_inf_above = 5.0  # x_1 > pos_inf_above → +inf

    def __init__(self, n_var: int = 5):
        if n_var < 2:
            raise ValueError("NonFiniteTrap needs n_var >= 2")
        self.n_var = int(n_var)
        self.lower = np.full(self.n_var, -10.0)
        self.upper = np.full(self.n_var, 10.0)
        self.shift = np.zeros(self.n_var)
        self.shift[:2] = (-4.0, 4.0)

    def in_finite_region(self, X: np.ndarray) -> np.ndarray:
        """Whether each row of X (n_pop, n_var), or a single x (n_var,), has a finite fitness."""
        X = np.atleast_2d(X)
        return (
            (X[:, 0] <= self.nan_above)
            & (X[:, 0] >= self.neg_inf_below)
            & (X[:, 1] <= self.pos_inf_above)
        )

    def evaluate(self, X: np.ndarray, progress: float = 1.0) -> np.ndarray:
        """Fitness (n_pop,) of X (n_pop, n_var), with NaN, −inf and +inf regions."""
        X = np.asarray(X, dtype=float)
        F = np.sum((X - self.shift) ** 2, axis=1)
        F = np.where(X[:, 1] > self.pos_inf_above, np.inf, F)
        F = np.where(X[:, 0] < self.neg_inf_below, -np.inf, F)
        return np.where(X[:, 0] > self.nan_above, np.nan, F)


class RecordingProblem:
    """Wrap a problem and record every population passed to ``evaluate``.

    Parameters
    ----------
    problem : Problem
        The wrapped problem; bounds and fitness are its own.

    Attributes
    ----------
    calls : list of tuple (numpy.ndarray, float)
        A copy of each ``X`` (n_pop, n_var) with the ``progress`` it was evaluated at.
    """

    def __init__(self, problem: Problem):
        self.problem = problem
        self.n_var = problem.n_var
        self.lower = problem.lower
        self.upper = problem.upper
        self.calls: list[tuple[np.ndarray, float]] = []

    def evaluate(self, X: np.ndarray, progress: float = 1.0) -> np.ndarray:
        """Record ``(X, progress)`` and return the wrapped problem's fitness."""
        self.calls.append((np.array(X, dtype=float), float(progress)))
        return self.problem.evaluate(X, progress)

    @property
    def evaluated(self) -> np.ndarray:
        """All recorded candidates stacked, shape (n_evaluations, n_var)."""
        if not self.calls:
            return np.empty((0, self.n_var))
        return np.concatenate([X for X, _ in self.calls])
