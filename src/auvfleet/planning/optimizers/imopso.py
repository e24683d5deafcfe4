"""IMOPSO, the improved multi-objective PSO of Sun & Lv (2025) (the ``imopso`` optimizer).

The paper's central algorithm (§3): an inertia-weight PSO (:class:`~.pso.PSO`)
with

1. Chebyshev chaotic initialisation whose order follows the obstacle density (§3.1.1);
2. pre-iteration transient elimination of the chaotic sequences (§3.1.2);
3. boundary particle injection: bound-vertex particles and particles routed through
   critical channels (§3.1.3);
4. dynamic parameters ω(t), c1(t), c2(t) (§3.2);
5. a hybrid perturbation — Lévy flight, differential mutation, local search around gbest —
   with greedy acceptance (§3.3);
6. a convergence test on the best fitness and the swarm's spread (§5.6).

Each component is switched by a boolean parameter of the same name, so ablations run from
the command line (``--param imopso.levy=false``) or a scenario's ``[algorithms.imopso]``.
With every component off, IMOPSO *is* ``pso``: same random draws in the same order, same
result bit for bit.

References
----------
.. [1] B. Sun, Z. Lv, "Multi-AUV Dynamic Cooperative Path Planning with Hybrid Particle
   Swarm and Dynamic Window Algorithm in Three-Dimensional Terrain and Ocean Current
   Environment", Biomimetics 10(8):536, 2025. doi:10.3390/biomimetics10080536
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from auvfleet.planning.chaos import levy_steps

from .base import Problem, register
from .pso import PSO
from .seeding import channel_seeded_population, density_ratio, injected_count

__all__ = ["IMOPSO", "convergence_test", "distinct_partners"]

# Kinds of trial a particle takes in an iteration (see IMOPSO Notes, "Hybrid perturbation").
_PSO, _LOCAL, _DIFFERENTIAL, _LEVY = 0, 1, 2, 3


@register
class IMOPSO(PSO):
    """Improved multi-objective PSO of Sun & Lv (2025), every component switchable.

    Parameters
    ----------
    particles : int, default 100
        Swarm size N (Table 1).
    iterations : int, default 100
        T_max, iterations after the initial swarm (Table 1).
    w, c1, c2 : float, default 0.7298, 1.49618, 1.49618
        The constant coefficients used when ``dynamic_parameters`` is off (those of
        ``pso``).
    vmax_fraction : float, default 0.2
        Velocity clamp per dimension as a fraction of the box width, as in ``pso``.
    chebyshev : bool, default True
        Chebyshev chaotic initialisation (§3.1.1); off: uniform random, as ``pso``.
    pre_iteration : bool, default True
        Discard ``pre_iterations`` iterates of each chaotic sequence first (§3.1.2);
        without ``chebyshev`` it has nothing to act on and is ignored.
    boundary_injection : bool, default True
        Replace N_boundary initial particles by boundary particles (§3.1.3).
    dynamic_parameters : bool, default True
        ω(t), c1(t), c2(t) of §3.2 instead of the constants ``w, c1, c2``.
    levy : bool, default True
        Lévy-flight trials (§3.3.1).
    differential : bool, default True
        Differential-mutation trials (§3.3.2).
    local_search : bool, default True
        Local-search trials around gbest (Table 1: β0 and α).
    convergence : bool, default True
        Run the convergence test of §5.6 and report the iteration where it first fires
        (``stop_iteration``, the paper's "iteration count"); off, it never fires and
        ``stop_iteration`` is ``nit``, as for every baseline.
    pre_iterations : int, default 50
        M_pre, chaotic iterates discarded before the first particle. The paper gives no
        value. **Decision:** 50, a wide margin at negligible cost (50·n_var map
        evaluations). The distribution of the m-th iterate approaches the invariant one
        geometrically; for n = 2 from the uniform start the KS distance to the arcsine law
        is 0.21, 0.05 and ≤ 0.016 (the sampling noise of 4000 values) after 1, 2 and 3
        iterates, so without pre-iteration the first particles are measurably skewed
        (tests/test_imopso.py); non-integer orders, whose folded last branch is
        incomplete, mix more slowly.
    n_base : int, default 2
        N_base, bound-vertex particles among the injected ones: the all-lower and the
        all-upper corner (then mixed corners if N_base > 2).
    k_boundary : float, default 40.0
        k of N_boundary = N_base + k·ρ_obs/ρ_max (rounded). The paper gives no value (its
        Table 1 "k = 1200" belongs to its sine chaotic perturbation). **Decision:** 40, the
        knee of a measurement on the default scenario (ρ_obs/ρ_max = 0.355, 100 × 100,
        30 seeds, median final fitness): k = 20 → 808, 40 → 796, 60 → 796, 100 → 792.
        At the maximum density it replaces 42 particles of a swarm of 100.
    w_max, w_min : float, default 0.9, 0.4
        ω(t) = w_min + (w_max − w_min)·exp(−3t/T_max) (§3.2; 0.4 + 0.5·e^(−3t/T)).
    c1_initial, c1_final : float, default 2.0, 0.5
        c1(t) = c1_initial + (c1_final − c1_initial)·t/T_max (§3.2: 2.0 − 1.5·t/T).
    c2_initial, c2_final : float, default 0.5, 2.0
        c2(t) = c2_initial + (c2_final − c2_initial)·t/T_max (§3.2: 0.5 + 1.5·t/T).
    levy_alpha : float, default 0.1
        α_Levy of x ← x + α_Levy·0.01·step ⊙ (x − gbest) (Table 2: 0.1 best).
    levy_beta : float, default 1.5
        Lévy index β (§3.3.1).
    levy_fraction : float, default 0.1
        Probability that a particle without another trial takes a Lévy trial in an
        iteration.
    f_max, f_min : float, default 0.5, 0.1
        Differential weight F(t) = f_max − (f_max − f_min)·t/T_max (Table 1).
    stagnation : int, default 10
        A particle whose personal best has not improved for this many iterations is
        *stagnant* and takes a differential trial (10 = K, the window of the convergence
        test; 5 pulled the swarm onto gbest too early on the planning problem).
    de_fraction : float, default 0.2
        At most this share of the swarm takes differential trials in one iteration.
    diversity_threshold : float, default 0.1
        When the swarm's spread (mean distance to the centroid, box-normalised) falls
        below this fraction of its initial spread, every particle is a candidate for a
        differential trial, stagnant or not.
    beta0, alpha : float, default 1.0, 4.0
        Local-search amplitude a(t) = β0·exp(−α·t/T_max), the length of a local-search
        step in box-normalised coordinates (Table 1; see Notes).
    local_search_count : int, default 2
        Local-search slots per iteration — per three AUVs of a fleet while
        ``local_search_per_fleet`` (see Notes).
    local_search_per_fleet : bool, default True
        Scale the slots with the fleet: ``local_search_count`` · ⌈M/3⌉ for a problem of M
        AUVs (``n_auvs``; 1 for a problem without), the same as before up to three AUVs.
    conv_eps : float, default 1e-3
        ε, relative change of the best fitness over ``conv_window`` iterations (§5.6).
    conv_window : int, default 10
        K, the observation window of the fitness test (§5.6).
    conv_delta : float, default 1e-4
        δ, bound on the variance of the positions across the swarm [m²] (§5.6).
    stop_on_convergence : bool, default True
        End the run when the convergence test fires, as the paper's algorithm does
        (§5.6); ``nit`` and ``nfev`` then count what was spent. The comparisons of
        ``auvfleet reproduce`` and the benchmarks set it off, so that every algorithm
        spends the same budget (docs/decisions.md, "Budget").
    eta : float, default 0.8
        η, learning rate of the channel-score weight adaptation between planning runs
        (§3.1.3, Table 1). The adaptation belongs to the problem's channel scoring (see
        ``boundary_candidates`` below); the optimizer stores the value so that a scenario
        can set it with the other Table 1 parameters, and does not use it in a run.

    Notes
    -----
    **Initial population** (:meth:`_initial_population`, §3.1). With ``chebyshev`` on,
    :func:`~auvfleet.planning.chaos.chebyshev_population` with order
    n = 2 + 3·ρ_obs/ρ_max (:func:`~auvfleet.planning.chaos.chaos_order`), the density ratio
    being the problem's attribute ``density_ratio`` (0 when it has none), and M_pre
    discarded iterates when ``pre_iteration`` is on; with it off, uniform in the box, the
    same draws as ``pso``. With ``boundary_injection`` on, N_boundary =
    min(⌊P/2⌋, N_base + round(k·ρ_obs/ρ_max)) particles are then replaced (**decision:**
    at most half the swarm, so that the chaotic particles stay the majority of a small
    swarm). **Decision:** the *last* N_boundary particles are replaced — the ones furthest
    along the chaotic sequences; after the transient all positions of a sequence are
    equally distributed, so which rows is immaterial, and keeping the first ones leaves
    the effect of pre-iteration (which acts on the first iterates) visible. The first
    min(N_base, N_boundary) replacements are bound-vertex particles
    (:func:`~auvfleet.planning.chaos.bound_vertex_particles`); the others come from
    ``problem.boundary_candidates(count, rng)`` when the problem has it (for the planning
    problem: decision vectors routed through the critical channels of the obstacle field,
    §3.1.3), else they are further (mixed) bound-vertex particles.

    **Dynamic parameters** (:meth:`_coefficients`, §3.2): at iteration t of T_max,
    ω = w_min + (w_max − w_min)·e^(−3t/T), c1 and c2 linear as above; c1 > c2 early
    (cognition), c1 < c2 late (social convergence). Measured trade-off: on the default
    planning scenario they lower the median final fitness (30 seeds: 833 → 794), on the
    30-D sphere they slow the convergence (alone: median 85 against 0.25 for ``pso`` at
    50 × 200), which the local search and the differential mutation make up for.

    **Hybrid perturbation** (:meth:`_after_move`, §3.3). Every particle first makes its
    PSO move (velocities and the absorbing wall as in ``pso``). Then some particles'
    moved positions are replaced by *trial* positions; the roles are disjoint and assigned
    in this order (**decision**: §3.3 leaves it to the implementer):

    - *local search*: the ``local_search_count`` particles with the worst current fitness
      try gbest + a(t)·(ub − lb) ⊙ z/√n, z ~ N(0, I_n), a(t) = β0·e^(−α t/T) — exploitation
      around gbest that shrinks over the run, given to the particles that lose least by
      it. **Decision:** the amplitude is the *length* of the step in box-normalised
      coordinates (≈ a(t)), not the range of every coordinate: per-coordinate offsets
      U(−a, a) make the step √(n/3) times longer, which in high dimension turns the
      local search into a random restart (30-D sphere, 50 × 200, median of 3 seeds: 4.6
      with them, 0.27 with the normalised step). **Decision:** where the problem offers
      ``smoothed_candidates(x, count, rng)`` (the planning problem: a few knots of one
      AUV moved towards the midpoints of their neighbours along its path), every other
      slot — the 2nd, 4th, … worst particle — tries such a smoothing of gbest instead of
      a Gaussian step. A Gaussian step of all M·D·3 coordinates almost never shortens a
      path, so the best plans kept the wiggles of their initial swarm: on the default
      scene with the vehicle's envelope enforced, 10 seeds, median path length 718.6 →
      699.1 m and J 820.6 → 790.2 (docs/decisions.md, "Smoothing gbest's knots").
      **Decision:** the slots grow with the fleet, ``local_search_count`` per three AUVs:
      one smoothing trial per iteration moves knots of one AUV, so a fleet of ten kept
      the wiggles of most of its paths; on the planning campaign's 100 random scenes
      (2–10 AUVs, the paper's budget) the worst decile of the length ratio to OMPL fell
      below 1.10 with it (docs/decisions.md, "Local search for the whole fleet");
    - *differential mutation*: stagnant particles (or all, once the spread has collapsed
      below ``diversity_threshold`` of the initial one), at most ``de_fraction``·P drawn at
      random among them, try gbest + F(t)·(x_r1 − x_r2) with r1 ≠ r2 ≠ i drawn per
      particle from the current positions — it re-injects the swarm's spread around gbest
      where PSO has stalled (§3.3.2: "particle aggregation in the later stage").
      **Decision:** F(t) falls linearly from F_max to F_min (Table 1 gives the two
      bounds, the extracted §3.3.2 formula prints the constant 0.1 = F_min);
    - *Lévy flight*: each remaining particle with probability ``levy_fraction`` tries its
      PSO-moved position x plus α_Levy·0.01·step ⊙ (x − gbest), steps by Mantegna's
      algorithm (:func:`~auvfleet.planning.chaos.levy_steps`) — heavy-tailed jumps that are
      mostly tiny and occasionally large, along the particle's offset from gbest.

    Trials are clipped to the box and evaluated with everybody else, so an iteration still
    costs exactly P evaluations. **Greedy acceptance** (decision, docs/model.md): a particle
    that took a trial keeps it only if its fitness is strictly better than the fitness of
    its previous position, both scored at the current penalty (the previous one re-scored
    from its stored parts, :meth:`~.base.Optimizer._rescore`); otherwise it keeps its
    previous position and fitness. Its velocity is the PSO velocity computed this iteration
    either way (**decision**: a trial is a jump of the position, not a change of momentum).
    Personal and global bests are updated from every evaluated trial, as in PSO. Particles
    without a trial move as in PSO, without acceptance test: greedy selection of every
    particle would turn the swarm into a (1+1) search. Random draws per iteration, in order:
    r1, r2 (PSO), local-search offsets, then the smoothing trials' draws, differential
    candidates and partners, Lévy selection and steps — each only when its component is
    on.

    **Convergence test** (:meth:`_converged`, §5.6): after iteration t ≥ K, it fires when
    |f_t − f_(t−K)| < ε·|f_(t−K)| on the best-so-far fitness (or f_t = f_(t−K)), or when
    the variance of the positions across the swarm [m²], averaged over the coordinates, is
    below δ (**decision**: the paper's "Var(x_t)" of a vector is read as that mean
    variance, of the positions as they are — box-normalised, δ = 1e−4 fired at iteration
    ~30 on the default scene, while the best plan still fell from J ≈ 1060 to 800). The
    iteration where it first fires is the result's ``stop_iteration``; the run ends there
    when ``stop_on_convergence``. **Decision:** it does not fire while the best plan is
    penalised (a problem with ``evaluate_parts``: its penalty part > 0) — on the default
    scene the best stalled for 10 iterations at iterations 10 and 18 of two seeds in 20,
    still infeasible, and stopping there lost the plan (J 24 844 and 9 598 against 857
    and 831 with the whole budget).

    References
    ----------
    .. [1] B. Sun, Z. Lv, Biomimetics 10(8):536, 2025, §3.1–§3.3, §5.6, Tables 1–2.
       doi:10.3390/biomimetics10080536
    .. [2] R. N. Mantegna, Phys. Rev. E 49(5), pp. 4677–4683, 1994.
    .. [3] R. Storn, K. Price, "Differential evolution — a simple and efficient heuristic
       for global optimization over continuous spaces", J. Global Optim. 11,
       pp. 341–359, 1997. doi:10.1023/A:1008202821328
    """

    name = "imopso"

    def __init__(
        self,
        *,
        particles: int = 100,
        iterations: int = 100,
        w: float = 0.7298,
        c1: float = 1.49618,
        c2: float = 1.49618,
        vmax_fraction: float = 0.2,
        chebyshev: bool = True,
        pre_iteration: bool = True,
        boundary_injection: bool = True,
        dynamic_parameters: bool = True,
        levy: bool = True,
        differential: bool = True,
        local_search: bool = True,
        convergence: bool = True,
        pre_iterations: int = 50,
        n_base: int = 2,
        k_boundary: float = 40.0,
        w_max: float = 0.9,
        w_min: float = 0.4,
        c1_initial: float = 2.0,
        c1_final: float = 0.5,
        c2_initial: float = 0.5,
        c2_final: float = 2.0,
        levy_alpha: float = 0.1,
        levy_beta: float = 1.5,
        levy_fraction: float = 0.1,
        f_max: float = 0.5,
        f_min: float = 0.1,
        stagnation: int = 10,
        de_fraction: float = 0.2,
        diversity_threshold: float = 0.1,
        beta0: float = 1.0,
        alpha: float = 4.0,
        local_search_count: int = 2,
        local_search_per_fleet: bool = True,
        conv_eps: float = 1e-3,
        conv_window: int = 10,
        conv_delta: float = 1e-4,
        stop_on_convergence: bool = True,
        eta: float = 0.8,
        seeding: str = "channels",
    ) -> None:
        super().__init__(
            particles=particles,
            iterations=iterations,
            seeding=seeding,
            w=w,
            c1=c1,
            c2=c2,
            vmax_fraction=vmax_fraction,
        )
        for key, value in (
            ("pre_iterations", pre_iterations),
            ("n_base", n_base),
            ("stagnation", stagnation),
            ("local_search_count", local_search_count),
        ):
            if int(value) != value or value < 0:
                raise ValueError(f"{key} must be a non-negative integer, got {value!r}")
        if int(conv_window) != conv_window or conv_window < 1:
            raise ValueError(f"conv_window must be a positive integer, got {conv_window!r}")
        for key, value in (("levy_fraction", levy_fraction), ("de_fraction", de_fraction)):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{key} must be in [0, 1], got {value!r}")
        if not 0.0 < levy_beta <= 2.0:
            raise ValueError(f"levy_beta must be in (0, 2], got {levy_beta!r}")
        for key, value in (
            ("k_boundary", k_boundary),
            ("beta0", beta0),
            ("diversity_threshold", diversity_threshold),
            ("conv_eps", conv_eps),
            ("conv_delta", conv_delta),
        ):
            if not value >= 0:
                raise ValueError(f"{key} must be >= 0, got {value!r}")
        self.chebyshev = bool(chebyshev)
        self.pre_iteration = bool(pre_iteration)
        self.boundary_injection = bool(boundary_injection)
        self.dynamic_parameters = bool(dynamic_parameters)
        self.levy = bool(levy)
        self.differential = bool(differential)
        self.local_search = bool(local_search)
        self.convergence = bool(convergence)
        self.pre_iterations = int(pre_iterations)
        self.n_base = int(n_base)
        self.k_boundary = float(k_boundary)
        self.w_max = float(w_max)
        self.w_min = float(w_min)
        self.c1_initial = float(c1_initial)
        self.c1_final = float(c1_final)
        self.c2_initial = float(c2_initial)
        self.c2_final = float(c2_final)
        self.levy_alpha = float(levy_alpha)
        self.levy_beta = float(levy_beta)
        self.levy_fraction = float(levy_fraction)
        self.f_max = float(f_max)
        self.f_min = float(f_min)
        self.stagnation = int(stagnation)
        self.de_fraction = float(de_fraction)
        self.diversity_threshold = float(diversity_threshold)
        self.beta0 = float(beta0)
        self.alpha = float(alpha)
        self.local_search_count = int(local_search_count)
        self.local_search_per_fleet = bool(local_search_per_fleet)
        self.conv_eps = float(conv_eps)
        self.conv_window = int(conv_window)
        self.conv_delta = float(conv_delta)
        self.stop_on_convergence = bool(stop_on_convergence)
        self.eta = float(eta)
        # The base class reads this flag; an instance value overrides the class default.
        self.halt_on_convergence = self.stop_on_convergence

    # ------------------------------------------------------------------ helpers

    @property
    def _perturbs(self) -> bool:
        """Whether any hybrid-perturbation component is on."""
        return self.levy or self.differential or self.local_search

    def density_ratio(self, problem: Problem) -> float:
        """ρ_obs/ρ_max of ``problem``: its attribute ``density_ratio``, clipped; else 0."""
        return density_ratio(problem)

    def boundary_count(self, problem: Problem) -> int:
        """N_boundary = min(⌊P/2⌋, N_base + round(k·ρ_obs/ρ_max)) (§3.1.3), at least the
        problem's ``routed_share`` of the swarm (:func:`.seeding.injected_count`)."""
        return injected_count(problem, self.particles, self.n_base, self.k_boundary)

    def _local_search_slots(self, problem: Problem) -> int:
        """Local-search slots per iteration: ``local_search_count``, times ⌈M/3⌉ for a
        fleet of M AUVs while ``local_search_per_fleet`` (see Notes)."""
        if not self.local_search_per_fleet:
            return self.local_search_count
        return self.local_search_count * max(1, math.ceil(getattr(problem, "n_auvs", 1) / 3))

    def _spread(self, X: np.ndarray) -> float:
        """Mean distance to the centroid of box-normalised positions (the history's)."""
        Z = (X - self._lower) * self._inv_span
        return float(np.linalg.norm(Z - Z.mean(axis=0), axis=1).mean())

    # ------------------------------------------------------------------ §3.1 initialisation

    def _initial_population(self, problem: Problem, rng: np.random.Generator) -> np.ndarray:
        """Chaotic (or uniform) positions with boundary particles injected (§3.1): the
        ``channels`` seeding every optimizer can be given (:mod:`.seeding`)."""
        if self.seeding == "uniform":
            return super()._initial_population(problem, rng)
        return channel_seeded_population(
            problem,
            self.particles,
            self._lower,
            self._upper,
            rng,
            chebyshev=self.chebyshev,
            pre_iteration=self.pre_iteration,
            pre_iterations=self.pre_iterations,
            boundary_injection=self.boundary_injection,
            n_base=self.n_base,
            k_boundary=self.k_boundary,
        )

    # ------------------------------------------------------------------ §3.2 coefficients

    def _coefficients(self, iteration: int) -> tuple[float, float, float]:
        """``(ω, c1, c2)`` at ``iteration`` (§3.2), or the constants when switched off."""
        if not self.dynamic_parameters:
            return super()._coefficients(iteration)
        t = self._progress(iteration)
        w = self.w_min + (self.w_max - self.w_min) * float(np.exp(-3.0 * t))
        c1 = self.c1_initial + (self.c1_final - self.c1_initial) * t
        c2 = self.c2_initial + (self.c2_final - self.c2_initial) * t
        return w, c1, c2

    # ------------------------------------------------------------------ §3.3 perturbation

    def _initialize(
        self, problem: Problem, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        X, F = super()._initialize(problem, rng)
        # Fitness parts of the *current* positions, to re-score them for greedy acceptance.
        self._X_parts = tuple(part.copy() for part in self._last_parts)
        self._stall = np.zeros(self.particles, dtype=np.int64)
        self._spread0 = self._spread(X)
        self._kind = np.zeros(self.particles, dtype=np.int8)
        return X, F

    def _after_move(
        self,
        problem: Problem,
        rng: np.random.Generator,
        iteration: int,
        X: np.ndarray,
        V: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Replace some PSO-moved positions by perturbed trials (§3.3); see Notes."""
        if not self._perturbs:
            return X, V
        P, n = X.shape
        t = self._progress(iteration)
        gbest = self._P_best[self._g]
        span = self._upper - self._lower
        kind = np.zeros(P, dtype=np.int8)
        trial = X.copy()
        if self.local_search and self.local_search_count > 0:
            current = self._rescore(self._X_parts, t)
            count = min(self._local_search_slots(problem), P)
            slots = np.argsort(current, kind="stable")[P - count :]
            smoothing = getattr(problem, "smoothed_candidates", None)
            # Every other slot smooths gbest's knots where the problem can (see Notes).
            smoothed = slots[1::2] if smoothing is not None else slots[:0]
            gaussian = slots[::2] if smoothing is not None else slots
            amplitude = self.beta0 * np.exp(-self.alpha * t)
            # Steps of box-normalised length ≈ amplitude, whatever the dimension.
            offsets = rng.normal(0.0, 1.0, (gaussian.size, n)) / np.sqrt(n)
            trial[gaussian] = gbest + amplitude * span * offsets
            if smoothed.size:
                trial[smoothed] = smoothing(gbest, smoothed.size, rng)
            kind[slots] = _LOCAL
        if self.differential and P >= 3:
            collapsed = self._spread(self._X) < self.diversity_threshold * self._spread0
            candidate = (kind == _PSO) & ((self._stall >= self.stagnation) | collapsed)
            # A random subset of at most de_fraction·P candidates: rank random keys.
            keys = np.where(candidate, rng.random(P), np.inf)
            cap = min(int(candidate.sum()), int(self.de_fraction * P))
            chosen = np.argsort(keys, kind="stable")[:cap]
            if cap > 0:
                r1, r2 = distinct_partners(chosen, P, rng)
                f = self.f_max - (self.f_max - self.f_min) * t
                trial[chosen] = gbest + f * (self._X[r1] - self._X[r2])
                kind[chosen] = _DIFFERENTIAL
        if self.levy:
            chosen = np.flatnonzero((rng.random(P) < self.levy_fraction) & (kind == _PSO))
            steps = levy_steps((chosen.size, n), self.levy_beta, rng)
            x = X[chosen]
            trial[chosen] = x + self.levy_alpha * 0.01 * steps * (x - gbest)
            kind[chosen] = _LEVY
        self._kind = kind
        return self._clip(trial), V

    def _step(
        self, problem: Problem, rng: np.random.Generator, iteration: int
    ) -> tuple[np.ndarray, np.ndarray]:
        if not self._perturbs:
            return super()._step(problem, rng, iteration)
        t = self._progress(iteration)
        X_prev = self._X
        F_prev = self._rescore(self._X_parts, t)
        parts_prev = self._X_parts
        pbest_prev = self._rescore(self._P_best_parts, t)
        X, F = super()._step(problem, rng, iteration)
        # Greedy acceptance: a trial that is not strictly better is undone.
        undo = (self._kind != _PSO) & ~(F < F_prev)
        X = np.where(undo[:, None], X_prev, X)
        F = np.where(undo, F_prev, F)
        self._X_parts = tuple(
            np.where(undo, old, new) for old, new in zip(parts_prev, self._last_parts, strict=True)
        )
        self._X, self._F = X, F
        improved = self._P_best_f < pbest_prev
        self._stall = np.where(improved, 0, self._stall + 1)
        return X, F

    # ------------------------------------------------------------------ §5.6 convergence

    def _converged(self, iteration: int) -> bool:
        """The convergence test of §5.6 after ``iteration`` (see Notes)."""
        if not self.convergence:
            return False
        if self._best_penalty > 0.0:
            # A swarm whose best still violates a constraint has stalled, not converged:
            # the dynamic penalty is still growing to push it out (see Notes).
            return False
        return convergence_test(
            self._history["best"],
            self._X,
            eps=self.conv_eps,
            window=self.conv_window,
            delta=self.conv_delta,
        )


def convergence_test(
    best: Sequence[float], Z: np.ndarray, *, eps: float, window: int, delta: float
) -> bool:
    """The convergence criteria of paper §5.6 (pure).

    Parameters
    ----------
    best : sequence of float
        Best-so-far fitness per iteration 0 … t (the result's ``history["best"]``).
    Z : numpy.ndarray, shape (P, n_var)
        Current positions, in the problem's units (metres for the planning problem).
    eps : float
        ε: the fitness test fires when |f_t − f_(t−K)| < ε·|f_(t−K)|, or f_t = f_(t−K)
        (which also covers a history flat at 0).
    window : int
        K ≥ 1; the fitness test needs t ≥ K, i.e. K + 1 entries.
    delta : float
        δ: the spread test fires when the per-coordinate variance of ``Z`` across
        particles, averaged over the coordinates, is below δ [units²].

    Returns
    -------
    bool
        Whether either test fires. Non-finite fitness never counts as converged.
    """
    if len(best) > window:
        now, then = float(best[-1]), float(best[-1 - window])
        if np.isfinite(now) and np.isfinite(then):
            if now == then or abs(now - then) < eps * abs(then):
                return True
    return bool(Z.var(axis=0).mean() < delta)


def distinct_partners(
    chosen: np.ndarray, P: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Indices r1 ≠ r2 ≠ i, uniform, for each particle i of ``chosen`` (P ≥ 3).

    r1 is drawn among the P − 1 indices other than i; r2 among the P − 2 others than i and
    r1, by drawing v in [0, P − 2) and stepping over the two excluded indices in order.
    """
    r1 = (chosen + rng.integers(1, P, chosen.size)) % P
    low, high = np.minimum(chosen, r1), np.maximum(chosen, r1)
    r2 = rng.integers(0, P - 2, chosen.size)
    r2 = r2 + (r2 >= low)
    r2 = r2 + (r2 >= high)
    return r1, r2
