"""Whale optimization algorithm (the ``woa`` baseline of Sun & Lv 2025 §6.3)."""

from __future__ import annotations

import numpy as np

from .base import Optimizer, Problem, register

__all__ = ["WOA", "woa_positions"]


def woa_positions(
    X: np.ndarray,
    best: np.ndarray,
    a: float,
    b: float,
    r1: np.ndarray,
    r2: np.ndarray,
    p: np.ndarray,
    l: np.ndarray,  # noqa: E741 -- the paper's symbol
    partner: np.ndarray,
    spiral_prob: float,
) -> np.ndarray:
    """Whale moves of one iteration (pure, vectorised).

    Parameters
    ----------
    X : numpy.ndarray, shape (P, n_var)
        Whale positions.
    best : numpy.ndarray, shape (n_var,)
        Best position found so far (the prey, X*).
    a : float
        Control parameter, decreasing from 2 to 0.
    b : float
        Logarithmic-spiral shape constant.
    r1, r2, p : numpy.ndarray, shape (P,)
        Uniform random numbers in [0, 1): A = 2a·r1 − a, C = 2·r2, and the mechanism
        switch (spiral when ``p ≥ spiral_prob``).
    l : numpy.ndarray, shape (P,)
        Spiral parameter in [−1, 1].
    partner : numpy.ndarray of int, shape (P,)
        Index of the random whale each whale follows when exploring.
    spiral_prob : float
        Probability of the encircling branch (0.5 in the paper).

    Returns
    -------
    numpy.ndarray, shape (P, n_var)
        New positions, not clipped.
    """
    A = (2.0 * a * r1 - a)[:, None]
    C = (2.0 * r2)[:, None]
    # |A| < 1: encircle the prey; |A| ≥ 1: search around a random whale (exploration).
    target = np.where(np.abs(A) < 1.0, best[None, :], X[partner])
    encircle = target - A * np.abs(C * target - X)
    spiral = np.abs(best - X) * (np.exp(b * l) * np.cos(2.0 * np.pi * l))[:, None] + best
    return np.where((p < spiral_prob)[:, None], encircle, spiral)


@register
class WOA(Optimizer):
    """Whale optimization algorithm of Mirjalili & Lewis (2016).

    Parameters
    ----------
    particles : int, default 100
        Pod size P.
    iterations : int, default 100
        Iterations T after the initial pod.
    b : float, default 1.0
        Shape constant of the logarithmic spiral.
    a_start, a_end : float, default 2.0, 0.0
        a decreases linearly from ``a_start`` to ``a_end``: in iteration t = 1 … T,
        a = a_start + (a_end − a_start)·(t − 1)/T, as in the authors' code.
    spiral_prob : float, default 0.5
        Probability of the shrinking-encircling move; the spiral move otherwise.

    Notes
    -----
    Per whale and iteration (Eqs. 2.1–2.8 of the paper), with p ~ U(0, 1):

    - p < 0.5 and |A| < 1: X ← X* − A·|C·X* − X| (encircle the best);
    - p < 0.5 and |A| ≥ 1: X ← X_rand − A·|C·X_rand − X| with a random whale X_rand
      (exploration);
    - p ≥ 0.5: X ← |X* − X|·e^(b·l)·cos(2πl) + X* (bubble-net spiral), l ~ U(−1, 1).

    A = 2a·r − a and C = 2·r' are drawn once per whale, as in the authors' code, so that
    the test |A| ≥ 1 is a per-whale decision. l ~ U(−1, 1) follows the paper; the
    authors' code draws l from [a2, 1] with a2 decreasing from −1 to −2. X* is the
    best-so-far of the base class. Random draws per iteration, in order: r1, r2, p, l
    (each (P,)), the random whale indices (P,).

    References
    ----------
    .. [1] S. Mirjalili, A. Lewis, "The whale optimization algorithm", Advances in
       Engineering Software 95, pp. 51–67, 2016. doi:10.1016/j.advengsoft.2016.01.008
    """

    name = "woa"

    def __init__(
        self,
        *,
        particles: int = 100,
        iterations: int = 100,
        b: float = 1.0,
        a_start: float = 2.0,
        a_end: float = 0.0,
        spiral_prob: float = 0.5,
        seeding: str = "uniform",
    ) -> None:
        super().__init__(particles=particles, iterations=iterations, seeding=seeding)
        if not 0.0 <= spiral_prob <= 1.0:
            raise ValueError(f"spiral_prob must be in [0, 1], got {spiral_prob!r}")
        self.b = float(b)
        self.a_start = float(a_start)
        self.a_end = float(a_end)
        self.spiral_prob = float(spiral_prob)

    def _initialize(
        self, problem: Problem, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        self._X = self._clip(self._initial_population(problem, rng))
        return self._X, self._evaluate(self._X, self._progress(0))

    def _step(
        self, problem: Problem, rng: np.random.Generator, iteration: int
    ) -> tuple[np.ndarray, np.ndarray]:
        P = self._X.shape[0]
        a = self.a_start + (self.a_end - self.a_start) * (iteration - 1) / self.iterations
        r1 = rng.random(P)
        r2 = rng.random(P)
        p = rng.random(P)
        l = rng.uniform(-1.0, 1.0, P)  # noqa: E741 -- the paper's symbol
        partner = rng.integers(0, P, P)
        X = woa_positions(self._X, self.best_x, a, self.b, r1, r2, p, l, partner, self.spiral_prob)
        self._X = self._clip(X)
        return self._X, self._evaluate(self._X, self._progress(iteration))
