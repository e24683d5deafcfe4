"""Butterfly optimization algorithm (the ``boa`` baseline of Sun & Lv 2025 §6.3).

mealpy no longer ships BOA, so it is written here from its paper (Arora & Singh 2019).
"""

from __future__ import annotations

import numpy as np

from .base import Optimizer, Problem, register

__all__ = ["BOA", "boa_positions", "stimulus_intensity"]


def stimulus_intensity(F: np.ndarray) -> np.ndarray:
    """Stimulus intensity I in (0, 1] from a minimised fitness, by rank.

    Parameters
    ----------
    F : numpy.ndarray, shape (P,)
        Fitness, minimised, non-finite values already +inf.

    Returns
    -------
    numpy.ndarray, shape (P,)
        ``I = 1 − rank/P`` with rank 0 for the best butterfly (ties broken by index): the
        best has I = 1, the worst I = 1/P.

    Notes
    -----
    The paper sets I from the objective of a maximisation problem and the authors' code
    uses the raw objective value, which for a minimised fitness gives the *worst*
    butterflies the strongest fragrance and is undefined (complex) for negative values.
    A rank is defined for any fitness, including negative values and +inf, keeps "better
    means stronger stimulus", and is invariant to shifting and scaling the fitness; the
    planning fitness is of order 10⁵ and its penalty grows during the run, which with a
    value-based I (e.g. 1/(1 + f − f_min)) would change the step sizes for reasons that
    have nothing to do with the search.
    """
    P = F.shape[0]
    rank = np.empty(P)
    rank[np.argsort(F, kind="stable")] = np.arange(P)
    return 1.0 - rank / P


def boa_positions(
    X: np.ndarray,
    best: np.ndarray,
    fragrance: np.ndarray,
    r: np.ndarray,
    use_global: np.ndarray,
    j: np.ndarray,
    k: np.ndarray,
) -> np.ndarray:
    """Butterfly moves of one iteration (pure, vectorised).

    Parameters
    ----------
    X : numpy.ndarray, shape (P, n_var)
        Positions.
    best : numpy.ndarray, shape (n_var,)
        Best position found so far, g*.
    fragrance : numpy.ndarray, shape (P,)
        Fragrance f_i of each butterfly.
    r : numpy.ndarray, shape (P,)
        Uniform random numbers in [0, 1) (r of Eq. 2, ε of Eq. 3).
    use_global : numpy.ndarray of bool, shape (P,)
        Global search (Eq. 2) where True, local search (Eq. 3) elsewhere.
    j, k : numpy.ndarray of int, shape (P,)
        Indices of the two butterflies of the local search.

    Returns
    -------
    numpy.ndarray, shape (P, n_var)
        ``x + (r²·g* − x)·f`` (global) or ``x + (r²·x_j − x_k)·f`` (local), not clipped.
    """
    r2 = (r * r)[:, None]
    direction = np.where(use_global[:, None], r2 * best - X, r2 * X[j] - X[k])
    return X + direction * fragrance[:, None]


@register
class BOA(Optimizer):
    """Butterfly optimization algorithm of Arora & Singh (2019).

    Parameters
    ----------
    particles : int, default 100
        Number of butterflies P (≥ 2).
    iterations : int, default 100
        Iterations T after the initial population.
    sensory_modality : float, default 0.01
        Initial sensory modality c of the fragrance f = c·I^a.
    modality_increase : float, default 0.025
        After every iteration c ← c + modality_increase / (c·T), the rule of the authors'
        code; 0 keeps c constant.
    power_exponent : float, default 0.1
        Power exponent a of the fragrance.
    switch_prob : float, default 0.8
        Probability p of the global move towards g* (the local move otherwise).
    greedy : bool, default False
        Keep a butterfly's move only if it improves that butterfly's fitness, as the
        authors' code does; the paper's algorithm moves unconditionally.

    Notes
    -----
    Per butterfly and iteration, with r ~ U(0, 1) and the fragrance
    f_i = c·I_i^a (Eq. 1, I from :func:`stimulus_intensity`):

    - with probability p, global search: x ← x + (r²·g* − x)·f_i (Eq. 2);
    - otherwise local search: x ← x + (ε²·x_j − x_k)·f_i with two distinct random
      butterflies j ≠ k (Eq. 3).

    g* is the best-so-far of the base class. r (and ε) is one number per butterfly, as in
    the authors' code. The global move is, as published, not translation invariant:
    r²·g* lies between the coordinate origin and g*, so the swarm is drawn towards the
    origin. On benchmarks whose optimum is the origin (sphere, Rastrigin) this flatters
    BOA; on a problem whose optimum is elsewhere it slows BOA down. Random draws per
    iteration, in order: r (P,), the switch (P,), j (P,), the offset of k from j (P,).

    References
    ----------
    .. [1] S. Arora, S. Singh, "Butterfly optimization algorithm: a novel approach for
       global optimization", Soft Computing 23, pp. 715–734, 2019.
       doi:10.1007/s00500-018-3102-4
    """

    name = "boa"

    def __init__(
        self,
        *,
        particles: int = 100,
        iterations: int = 100,
        sensory_modality: float = 0.01,
        modality_increase: float = 0.025,
        power_exponent: float = 0.1,
        switch_prob: float = 0.8,
        greedy: bool = False,
        seeding: str = "uniform",
    ) -> None:
        super().__init__(particles=particles, iterations=iterations, seeding=seeding)
        if self.particles < 2:
            raise ValueError("particles must be >= 2 for boa (its local search pairs butterflies)")
        if not sensory_modality > 0:
            raise ValueError(f"sensory_modality must be > 0, got {sensory_modality!r}")
        if modality_increase < 0:
            raise ValueError(f"modality_increase must be >= 0, got {modality_increase!r}")
        if not 0.0 <= switch_prob <= 1.0:
            raise ValueError(f"switch_prob must be in [0, 1], got {switch_prob!r}")
        self.sensory_modality = float(sensory_modality)
        self.modality_increase = float(modality_increase)
        self.power_exponent = float(power_exponent)
        self.switch_prob = float(switch_prob)
        self.greedy = bool(greedy)

    def _initialize(
        self, problem: Problem, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        self._X = self._clip(self._initial_population(problem, rng))
        self._F = self._evaluate(self._X, self._progress(0))
        self._parts = self._last_parts
        self._c = self.sensory_modality
        return self._X, self._F

    def _step(
        self, problem: Problem, rng: np.random.Generator, iteration: int
    ) -> tuple[np.ndarray, np.ndarray]:
        P = self._X.shape[0]
        progress = self._progress(iteration)
        # Rank the butterflies (and, when greedy, compare) at this iteration's penalty.
        self._F = self._rescore(self._parts, progress)
        fragrance = self._c * stimulus_intensity(self._F) ** self.power_exponent
        r = rng.random(P)
        use_global = rng.random(P) < self.switch_prob
        j = rng.integers(0, P, P)
        k = (j + rng.integers(1, P, P)) % P  # distinct from j
        X = self._clip(boa_positions(self._X, self.best_x, fragrance, r, use_global, j, k))
        F = self._evaluate(X, progress)
        parts = self._last_parts
        if self.greedy:
            keep = F < self._F
            X = np.where(keep[:, None], X, self._X)
            F = np.where(keep, F, self._F)
            parts = tuple(
                np.where(keep, new, old) for new, old in zip(parts, self._parts, strict=True)
            )
        self._X, self._F, self._parts = X, F, parts
        self._c += self.modality_increase / (self._c * self.iterations)
        return X, F
