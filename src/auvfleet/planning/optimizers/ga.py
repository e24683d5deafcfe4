"""Real-coded genetic algorithm (the ``ga`` baseline of Sun & Lv 2025 §6.3).

One generation: binary tournament selection, simulated binary crossover (SBX), polynomial
mutation, elitist replacement. The operators are the bounded forms of Deb's NSGA-II code
(also those of pymoo), written as pure functions vectorised over the population.
"""

from __future__ import annotations

import numpy as np

from .base import Optimizer, Problem, register

__all__ = ["GA", "polynomial_mutation", "sbx_crossover", "tournament_selection"]

# Parents closer than this in a variable are not crossed in it (SBX divides by |p1 − p2|).
_SBX_EPS = 1e-14


def tournament_selection(F: np.ndarray, n: int, size: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of ``n`` tournament winners.

    Parameters
    ----------
    F : numpy.ndarray, shape (P,)
        Fitness, minimised, non-finite values already +inf.
    n : int
        Number of tournaments.
    size : int
        Contestants per tournament, drawn with replacement.
    rng : numpy.random.Generator

    Returns
    -------
    numpy.ndarray of int, shape (n,)
        Index of the fittest contestant of each tournament (the first one on ties).
    """
    contestants = rng.integers(0, F.shape[0], (n, size))
    winner = np.argmin(F[contestants], axis=1)
    return contestants[np.arange(n), winner]


def sbx_crossover(
    A: np.ndarray,
    B: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    eta: float,
    prob: float,
    prob_var: float,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Bounded simulated binary crossover of parent pairs ``(A[k], B[k])``.

    Parameters
    ----------
    A, B : numpy.ndarray, shape (K, n_var)
        Parents, inside [lower, upper].
    lower, upper : numpy.ndarray, shape (n_var,)
        Box bounds.
    eta : float
        Distribution index η_c; larger keeps children closer to their parents.
    prob : float
        Probability that a pair is crossed at all.
    prob_var : float
        Probability that a variable of a crossed pair is crossed.
    rng : numpy.random.Generator
        Draws, in order: pair mask (K,), variable mask (K, n), spread u (K, n), swap mask
        (K, n).

    Returns
    -------
    tuple of numpy.ndarray, each (K, n_var)
        The two children, inside the box.

    Notes
    -----
    For y1 = min(a, b), y2 = max(a, b), Δ = y2 − y1 and u ~ U(0, 1), each child uses the
    spread factor β_q of the SBX distribution truncated so that the child stays inside
    the box: with β = 1 + 2(y1 − lower)/Δ (or 1 + 2(upper − y2)/Δ) and
    α = 2 − β^−(η+1), β_q = (uα)^(1/(η+1)) if u ≤ 1/α, else (1/(2 − uα))^(1/(η+1));
    c1 = ½(y1 + y2 − β_q Δ), c2 = ½(y1 + y2 + β_q Δ). Children are then swapped per
    variable with probability ½, as in Deb's code, so that c1 is not always the smaller.

    References
    ----------
    .. [1] K. Deb, R. B. Agrawal, "Simulated binary crossover for continuous search
       space", Complex Systems 9(2), pp. 115–148, 1995.
    .. [2] K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist
       multiobjective genetic algorithm: NSGA-II", IEEE Trans. Evol. Comput. 6(2),
       pp. 182–197, 2002 (the bounded operator, in its reference code).
    """
    K, n = A.shape
    crossed_pair = rng.random(K) < prob
    crossed_var = rng.random((K, n)) < prob_var
    u = rng.random((K, n))
    swap = rng.random((K, n)) < 0.5

    y1 = np.minimum(A, B)
    y2 = np.maximum(A, B)
    delta = y2 - y1
    active = crossed_pair[:, None] & crossed_var & (delta > _SBX_EPS)
    safe_delta = np.where(active, delta, 1.0)
    exponent = 1.0 / (eta + 1.0)

    def spread(beta: np.ndarray) -> np.ndarray:
        alpha = 2.0 - beta ** -(eta + 1.0)
        ua = u * alpha
        inside = u <= 1.0 / alpha
        # Both branches are evaluated; guard each against the other's domain.
        low = np.where(inside, ua, 0.0) ** exponent
        high = (1.0 / np.where(inside, 1.0, 2.0 - ua)) ** exponent
        return np.where(inside, low, high)

    mid = y1 + y2
    c1 = 0.5 * (mid - spread(1.0 + 2.0 * (y1 - lower) / safe_delta) * delta)
    c2 = 0.5 * (mid + spread(1.0 + 2.0 * (upper - y2) / safe_delta) * delta)
    c1 = np.clip(c1, lower, upper)
    c2 = np.clip(c2, lower, upper)
    c1, c2 = np.where(swap, c2, c1), np.where(swap, c1, c2)
    return np.where(active, c1, A), np.where(active, c2, B)


def polynomial_mutation(
    X: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    eta: float,
    prob_var: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Bounded polynomial mutation.

    Parameters
    ----------
    X : numpy.ndarray, shape (P, n_var)
        Individuals inside [lower, upper].
    lower, upper : numpy.ndarray, shape (n_var,)
        Box bounds.
    eta : float
        Distribution index η_m; larger gives smaller perturbations.
    prob_var : float
        Probability that a variable is mutated.
    rng : numpy.random.Generator
        Draws, in order: mutation mask (P, n), u (P, n).

    Returns
    -------
    numpy.ndarray, shape (P, n_var)
        Mutated copy, inside the box.

    Notes
    -----
    With δ1 = (x − lower)/(upper − lower), δ2 = (upper − x)/(upper − lower) and
    u ~ U(0, 1): if u < ½, δ_q = [2u + (1 − 2u)(1 − δ1)^(η+1)]^(1/(η+1)) − 1, else
    δ_q = 1 − [2(1 − u) + 2(u − ½)(1 − δ2)^(η+1)]^(1/(η+1)); x ← x + δ_q (upper − lower).
    The bounded form keeps the mutant inside the box without clipping mass onto it.

    References
    ----------
    .. [1] K. Deb, M. Goyal, "A combined genetic adaptive search (GeneAS) for
       engineering design", Computer Science and Informatics 26(4), pp. 30–45, 1996.
    .. [2] K. Deb, *Multi-Objective Optimization Using Evolutionary Algorithms*,
       Wiley, 2001, §4.2.
    """
    mutate = rng.random(X.shape) < prob_var
    u = rng.random(X.shape)
    span = upper - lower
    safe_span = np.where(span > 0, span, 1.0)
    delta1 = (X - lower) / safe_span
    delta2 = (upper - X) / safe_span
    power = eta + 1.0
    left = u < 0.5
    val_left = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - delta1) ** power
    val_right = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - delta2) ** power
    delta_q = np.where(left, val_left ** (1.0 / power) - 1.0, 1.0 - val_right ** (1.0 / power))
    mutant = np.clip(X + delta_q * span, lower, upper)
    return np.where(mutate & (span > 0), mutant, X)


@register
class GA(Optimizer):
    """Real-coded generational genetic algorithm with elitism.

    Parameters
    ----------
    particles : int, default 100
        Population size P (≥ 2).
    iterations : int, default 100
        Generations T after the initial population.
    crossover_prob : float, default 0.9
        Probability p_c that a parent pair undergoes SBX.
    eta_c : float, default 15.0
        SBX distribution index η_c.
    crossover_var_prob : float, default 0.5
        Probability that a variable of a crossed pair is crossed (Deb's code: 0.5).
    eta_m : float, default 20.0
        Polynomial-mutation distribution index η_m.
    mutation_rate : float, default 1.0
        Expected number of mutated variables per child: p_m = mutation_rate / n_var
        (the standard p_m = 1/n).
    elite : int, default 2
        Best parents carried unchanged into the next generation (0 ≤ elite < P).
    tournament_size : int, default 2
        Contestants per tournament (binary tournament).

    Notes
    -----
    Each generation draws P tournament winners, pairs them (1st with 2nd, …), makes P
    children by SBX and polynomial mutation and evaluates all P of them — the budget of
    every algorithm. The next population is the ``elite`` best parents plus the
    ``P − elite`` best children, so the best individual is never lost. Random draws per
    generation, in order: tournaments, SBX, mutation.

    References
    ----------
    .. [1] K. Deb, R. B. Agrawal, "Simulated binary crossover for continuous search
       space", Complex Systems 9(2), pp. 115–148, 1995.
    .. [2] K. Deb, M. Goyal, "A combined genetic adaptive search (GeneAS) for
       engineering design", Computer Science and Informatics 26(4), pp. 30–45, 1996.
    .. [3] D. E. Goldberg, K. Deb, "A comparative analysis of selection schemes used in
       genetic algorithms", FOGA 1, pp. 69–93, 1991 (tournament selection).
    """

    name = "ga"

    def __init__(
        self,
        *,
        particles: int = 100,
        iterations: int = 100,
        crossover_prob: float = 0.9,
        eta_c: float = 15.0,
        crossover_var_prob: float = 0.5,
        eta_m: float = 20.0,
        mutation_rate: float = 1.0,
        elite: int = 2,
        tournament_size: int = 2,
        seeding: str = "uniform",
    ) -> None:
        super().__init__(particles=particles, iterations=iterations, seeding=seeding)
        if self.particles < 2:
            raise ValueError("particles must be >= 2 for ga (it pairs parents)")
        if not 0 <= elite < self.particles:
            raise ValueError(f"elite must be in [0, particles), got {elite!r}")
        if tournament_size < 1:
            raise ValueError(f"tournament_size must be >= 1, got {tournament_size!r}")
        for key, value in (("eta_c", eta_c), ("eta_m", eta_m)):
            if value < 0:
                raise ValueError(f"{key} must be >= 0, got {value!r}")
        if mutation_rate < 0:
            raise ValueError(f"mutation_rate must be >= 0, got {mutation_rate!r}")
        self.crossover_prob = float(crossover_prob)
        self.eta_c = float(eta_c)
        self.crossover_var_prob = float(crossover_var_prob)
        self.eta_m = float(eta_m)
        self.mutation_rate = float(mutation_rate)
        self.elite = int(elite)
        self.tournament_size = int(tournament_size)

    def _initialize(
        self, problem: Problem, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        self._X = self._clip(self._initial_population(problem, rng))
        self._F = self._evaluate(self._X, self._progress(0))
        self._parts = self._last_parts
        return self._X, self._F

    def _step(
        self, problem: Problem, rng: np.random.Generator, iteration: int
    ) -> tuple[np.ndarray, np.ndarray]:
        P, n = self._X.shape
        progress = self._progress(iteration)
        # The parents were scored at the previous penalty: re-score them at this one.
        self._F = self._rescore(self._parts, progress)
        n_pairs = (P + 1) // 2
        winners = tournament_selection(self._F, 2 * n_pairs, self.tournament_size, rng)
        parents = self._X[winners]
        A, B = sbx_crossover(
            parents[0::2],
            parents[1::2],
            self._lower,
            self._upper,
            self.eta_c,
            self.crossover_prob,
            self.crossover_var_prob,
            rng,
        )
        # Children of pair k sit at rows 2k and 2k + 1; an odd P drops the last one.
        children = np.stack([A, B], axis=1).reshape(2 * n_pairs, n)[:P]
        children = polynomial_mutation(
            children, self._lower, self._upper, self.eta_m, min(1.0, self.mutation_rate / n), rng
        )
        F_children = self._evaluate(children, progress)
        # Stable sorts: equal fitness keeps the earlier individual, reproducibly.
        elite = np.argsort(self._F, kind="stable")[: self.elite]
        best_children = np.argsort(F_children, kind="stable")[: P - self.elite]
        self._X = np.concatenate([self._X[elite], children[best_children]])
        self._F = np.concatenate([self._F[elite], F_children[best_children]])
        self._parts = tuple(
            np.concatenate([old[elite], new[best_children]])
            for old, new in zip(self._parts, self._last_parts, strict=True)
        )
        return self._X, self._F
