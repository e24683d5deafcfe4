"""Particle swarm optimisation with an inertia weight (the ``pso`` baseline of Sun & Lv 2025 §6.3).

The swarm update of Kennedy & Eberhart (1995) in the inertia form of Shi & Eberhart
(1998), for every particle i and dimension d::

    v ← w·v + c1·r1·(pbest − x) + c2·r2·(gbest − x),   r1, r2 ~ U(0, 1)
    x ← x + v

The class is built for extension by IMOPSO (§3): a subclass replaces
``_initial_population`` (chaotic initialisation and boundary injection),
``_coefficients`` (the dynamic ω(t), c1(t), c2(t)) and ``_after_move`` (hybrid
perturbations), and with none of them changed reproduces ``pso`` bit for bit, because the
random draws per iteration are always exactly r1 then r2.
"""

from __future__ import annotations

import numpy as np

from .base import Optimizer, Problem, register

__all__ = ["PSO", "pso_velocity"]


def pso_velocity(
    V: np.ndarray,
    X: np.ndarray,
    P_best: np.ndarray,
    g_best: np.ndarray,
    w: float,
    c1: float,
    c2: float,
    r1: np.ndarray,
    r2: np.ndarray,
) -> np.ndarray:
    """New velocities of the inertia-weight PSO (pure, vectorised).

    Parameters
    ----------
    V, X, P_best : numpy.ndarray, shape (P, n_var)
        Velocities [units of x per iteration], positions and personal bests.
    g_best : numpy.ndarray, shape (n_var,)
        Global best position (broadcast over particles).
    w, c1, c2 : float
        Inertia weight, cognitive and social acceleration coefficients.
    r1, r2 : numpy.ndarray, shape (P, n_var)
        Uniform random numbers in [0, 1).

    Returns
    -------
    numpy.ndarray, shape (P, n_var)
        ``w·V + c1·r1·(P_best − X) + c2·r2·(g_best − X)``, not clamped.
    """
    return w * V + c1 * r1 * (P_best - X) + c2 * r2 * (g_best - X)


@register
class PSO(Optimizer):
    """Global-best particle swarm optimisation with constant inertia weight.

    Parameters
    ----------
    particles : int, default 100
        Swarm size P.
    iterations : int, default 100
        Iterations T after the initial swarm.
    w : float, default 0.7298
        Inertia weight.
    c1, c2 : float, default 1.49618
        Cognitive (towards the particle's own best) and social (towards the swarm's best)
        acceleration coefficients.
    vmax_fraction : float, default 0.2
        Velocity clamp per dimension, as a fraction of the box width:
        ``|v_d| ≤ vmax_fraction · (upper_d − lower_d)``. ``inf`` disables it.

    Notes
    -----
    The defaults w = 0.7298, c1 = c2 = 1.49618 are the inertia-weight form of Clerc &
    Kennedy's constriction coefficient χ = 0.7298 with φ1 = φ2 = 2.05 (χ·2.05 = 1.49618),
    a swarm that converges without a velocity clamp (Clerc & Kennedy 2002; Eberhart &
    Shi 2000). The often quoted w = 0.729, c1 = c2 = 1.494 are the same values rounded.

    Velocities start at zero, so the first move is driven by the attraction terms alone
    and no particle is thrown out of the box at iteration 1 (Engelbrecht 2012). A particle
    that leaves the box is put back on the bound it crossed and loses that velocity
    component ("absorbing wall"), so it does not keep pushing against the bound.

    The global best is the best personal best (gbest topology), updated after each
    evaluation.

    Extension hooks, for IMOPSO:

    - ``_initial_population(problem, rng)`` from :class:`~.base.Optimizer`;
    - ``_coefficients(iteration) -> (w, c1, c2)``, constant here;
    - ``_after_move(problem, rng, iteration, X, V) -> (X, V)`` after the move and the
      bound handling, before evaluation; the identity here. Returned positions must be
      inside the box.

    References
    ----------
    .. [1] J. Kennedy, R. Eberhart, "Particle swarm optimization", Proc. ICNN'95,
       pp. 1942–1948, 1995. doi:10.1109/ICNN.1995.488968
    .. [2] Y. Shi, R. Eberhart, "A modified particle swarm optimizer", Proc. IEEE
       ICEC 1998, pp. 69–73. doi:10.1109/ICEC.1998.699146
    .. [3] M. Clerc, J. Kennedy, "The particle swarm — explosion, stability, and
       convergence in a multidimensional complex space", IEEE Trans. Evol. Comput. 6(1),
       pp. 58–73, 2002. doi:10.1109/4235.985692
    .. [4] R. Eberhart, Y. Shi, "Comparing inertia weights and constriction factors in
       particle swarm optimization", Proc. CEC 2000, pp. 84–88.
    .. [5] A. Engelbrecht, "Particle swarm optimization: velocity initialization",
       Proc. CEC 2012. doi:10.1109/CEC.2012.6256112
    """

    name = "pso"

    def __init__(
        self,
        *,
        particles: int = 100,
        iterations: int = 100,
        w: float = 0.7298,
        c1: float = 1.49618,
        c2: float = 1.49618,
        vmax_fraction: float = 0.2,
        seeding: str = "uniform",
    ) -> None:
        super().__init__(particles=particles, iterations=iterations, seeding=seeding)
        if not vmax_fraction > 0:
            raise ValueError(f"vmax_fraction must be > 0, got {vmax_fraction!r}")
        self.w = float(w)
        self.c1 = float(c1)
        self.c2 = float(c2)
        self.vmax_fraction = float(vmax_fraction)

    # ------------------------------------------------------------------ extension hooks

    def _coefficients(self, iteration: int) -> tuple[float, float, float]:
        """Inertia and acceleration coefficients ``(w, c1, c2)`` used in ``iteration``."""
        return self.w, self.c1, self.c2

    def _after_move(
        self,
        problem: Problem,
        rng: np.random.Generator,
        iteration: int,
        X: np.ndarray,
        V: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Post-move hook: positions and velocities about to be evaluated (identity)."""
        return X, V

    # ------------------------------------------------------------------ algorithm

    def _initialize(
        self, problem: Problem, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        X = self._clip(self._initial_population(problem, rng))
        F = self._evaluate(X, self._progress(0))
        self._X = X
        self._F = F
        self._V = np.zeros_like(X)
        self._v_max = self.vmax_fraction * (self._upper - self._lower)
        self._P_best = X.copy()
        self._P_best_f = F.copy()
        # The personal bests' fitness in parts, to re-score them as the penalty grows.
        self._P_best_parts = tuple(part.copy() for part in self._last_parts)
        self._g = int(np.argmin(F))
        return X, F

    def _step(
        self, problem: Problem, rng: np.random.Generator, iteration: int
    ) -> tuple[np.ndarray, np.ndarray]:
        w, c1, c2 = self._coefficients(iteration)
        progress = self._progress(iteration)
        # Personal bests scored at an earlier, smaller penalty are re-scored at this one.
        self._P_best_f = self._rescore(self._P_best_parts, progress)
        self._g = int(np.argmin(self._P_best_f))
        shape = self._X.shape
        r1 = rng.random(shape)
        r2 = rng.random(shape)
        V = pso_velocity(self._V, self._X, self._P_best, self._P_best[self._g], w, c1, c2, r1, r2)
        V = np.clip(V, -self._v_max, self._v_max)
        X = self._X + V
        # Absorbing wall: stop on the bound and drop the velocity that pushed past it.
        outside = (X < self._lower) | (X > self._upper)
        X = self._clip(X)
        V = np.where(outside, 0.0, V)
        X, V = self._after_move(problem, rng, iteration, X, V)
        F = self._evaluate(X, progress)
        improved = F < self._P_best_f
        self._P_best[improved] = X[improved]
        self._P_best_f[improved] = F[improved]
        for memory, new in zip(self._P_best_parts, self._last_parts, strict=True):
            memory[improved] = new[improved]
        self._g = int(np.argmin(self._P_best_f))
        self._X, self._V, self._F = X, V, F
        return X, F
