"""Multi-objective IMOPSO: IMOPSO's components with an external archive (``mo-imopso``).

The swarm of :class:`~.imopso.IMOPSO` — channel-seeded start (§3.1), dynamic coefficients
ω(t), c1(t), c2(t) (§3.2), the hybrid perturbation of local search, differential mutation
and Lévy flight with greedy acceptance (§3.3) — where the single global best becomes an
external archive of non-dominated plans (Coello Coello, Pulido & Lechuga 2004; Raquel &
Naval 2005):

- **archive**: after every iteration, the non-dominated plans (constraint-domination,
  :func:`~auvfleet.planning.pareto.dominance_matrix`) of the archive and the evaluated
  swarm, at most ``archive_size`` of them, the most crowded removed first
  (:func:`~auvfleet.planning.pareto.truncate_by_crowding`) so the archive stays spread;
- **leaders**: each particle's social guide is drawn from the archive by a binary
  tournament on crowding distance (the less crowded wins), afresh every iteration, and
  the perturbations act around that leader where IMOPSO's act around gbest;
- **personal best**: replaced when the new position constraint-dominates it, kept when it
  dominates the new one, otherwise replaced with probability ½;
- **greedy acceptance** (the multi-objective reading of IMOPSO's "strictly better"): a
  particle that took a trial keeps it unless its previous position constraint-dominates
  it; every trial is offered to the archive either way;
- **the weighted sum as a guide**: a sub-swarm, the last ``weighted_share`` of the
  particles (those the channel seeding routes round the obstacles, §3.1.3), is the paper's
  IMOPSO inside the multi-objective one: its guide is the plan of least J among its
  personal bests and the archive (IMOPSO's gbest), its personal bests and greedy
  acceptance are judged by J with the dynamic penalty μ(t) re-scored every iteration.
  **Decision**, measured on the default scene (seed 0, 100 × 100): with archive leaders
  only, every plan kept the threat bands' cost at ≈ 1.9·10⁴ (the least J found 1.9·10⁴,
  scalar IMOPSO's 795) — constraint-domination with a fixed violation measure never lets
  the swarm cross the infeasible ground between its start and the safe routes, which the
  dynamic penalty does; with half the swarm so guided the least J is 792 and the front
  reaches risk 0. The archive-led half spreads the front from there;
- **local search** goes to the ``local_search_count`` particles dominated by the most
  others in the swarm (IMOPSO: the worst fitness).

The weighted sum J of the paper's IMOPSO is a point of view on the same archive: the
archive plan of least J is the pick ``weighted`` (:func:`~auvfleet.planning.pareto.
pick_index`).

References
----------
.. [1] B. Sun, Z. Lv, Biomimetics 10(8):536, 2025. doi:10.3390/biomimetics10080536
.. [2] C. A. Coello Coello, G. T. Pulido, M. S. Lechuga, "Handling multiple objectives with
   particle swarm optimization", IEEE Trans. Evol. Comput. 8(3), pp. 256–279, 2004.
.. [3] C. R. Raquel, P. C. Naval, "An effective use of crowding distance in multiobjective
   particle swarm optimization", Proc. GECCO 2005, pp. 257–264.
"""

from __future__ import annotations

import numpy as np

from auvfleet.planning.chaos import levy_steps
from auvfleet.planning.pareto import (
    crowding_distance,
    dominance_matrix,
    dominates,
    non_dominated,
    truncate_by_crowding,
)

from .imopso import distinct_partners
from .mo_base import MultiObjectiveOptimizer, register_mo
from .pso import pso_velocity

__all__ = ["MOIMOPSO"]


@register_mo
class MOIMOPSO(MultiObjectiveOptimizer):
    """IMOPSO with an external archive of non-dominated plans (see the module).

    Parameters
    ----------
    particles, iterations : int, default 100, 100
        Swarm size and iterations (Table 1).
    seeding : {"channels", "uniform"}, default "channels"
        IMOPSO's channel-seeded start, or uniform.
    archive_size : int, default 100
        Most plans the archive keeps (the front's size at most).
    w_max, w_min, c1_initial, c1_final, c2_initial, c2_final : float
        ω(t), c1(t), c2(t) as IMOPSO's (§3.2).
    dynamic_parameters : bool, default True
        Off: the constants ``w, c1, c2``.
    w, c1, c2 : float, default 0.7298, 1.49618, 1.49618
    vmax_fraction : float, default 0.2
    levy, differential, local_search : bool, default True
        The perturbations of §3.3, with IMOPSO's parameters of the same names.
    weighted_share : float, default 0.5
        Share of the swarm guided, each iteration, by the least-J plan (0: archive
        leaders only).
    """

    name = "mo-imopso"

    def __init__(
        self,
        *,
        particles: int = 100,
        iterations: int = 100,
        seeding: str = "channels",
        archive_size: int = 100,
        dynamic_parameters: bool = True,
        w: float = 0.7298,
        c1: float = 1.49618,
        c2: float = 1.49618,
        vmax_fraction: float = 0.2,
        w_max: float = 0.9,
        w_min: float = 0.4,
        c1_initial: float = 2.0,
        c1_final: float = 0.5,
        c2_initial: float = 0.5,
        c2_final: float = 2.0,
        levy: bool = True,
        differential: bool = True,
        local_search: bool = True,
        levy_alpha: float = 0.1,
        levy_beta: float = 1.5,
        levy_fraction: float = 0.1,
        f_max: float = 0.5,
        f_min: float = 0.1,
        stagnation: int = 10,
        de_fraction: float = 0.2,
        beta0: float = 1.0,
        alpha: float = 4.0,
        local_search_count: int = 2,
        weighted_share: float = 0.5,
    ) -> None:
        super().__init__(particles=particles, iterations=iterations, seeding=seeding)
        if int(archive_size) != archive_size or archive_size < 2:
            raise ValueError(f"archive_size must be an integer >= 2, got {archive_size!r}")
        if not vmax_fraction > 0:
            raise ValueError(f"vmax_fraction must be > 0, got {vmax_fraction!r}")
        for key, value in (
            ("levy_fraction", levy_fraction),
            ("de_fraction", de_fraction),
            ("weighted_share", weighted_share),
        ):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{key} must be in [0, 1], got {value!r}")
        self.archive_size = int(archive_size)
        self.dynamic_parameters = bool(dynamic_parameters)
        self.w, self.c1, self.c2 = float(w), float(c1), float(c2)
        self.vmax_fraction = float(vmax_fraction)
        self.w_max, self.w_min = float(w_max), float(w_min)
        self.c1_initial, self.c1_final = float(c1_initial), float(c1_final)
        self.c2_initial, self.c2_final = float(c2_initial), float(c2_final)
        self.levy, self.differential, self.local_search = (
            bool(levy),
            bool(differential),
            bool(local_search),
        )
        self.levy_alpha, self.levy_beta = float(levy_alpha), float(levy_beta)
        self.levy_fraction = float(levy_fraction)
        self.f_max, self.f_min = float(f_max), float(f_min)
        self.stagnation = int(stagnation)
        self.de_fraction = float(de_fraction)
        self.beta0, self.alpha = float(beta0), float(alpha)
        self.local_search_count = int(local_search_count)
        self.weighted_share = float(weighted_share)

    def _coefficients(self, t: float) -> tuple[float, float, float]:
        """(ω, c1, c2) at budget fraction t (§3.2), or the constants."""
        if not self.dynamic_parameters:
            return self.w, self.c1, self.c2
        w = self.w_min + (self.w_max - self.w_min) * float(np.exp(-3.0 * t))
        c1 = self.c1_initial + (self.c1_final - self.c1_initial) * t
        c2 = self.c2_initial + (self.c2_final - self.c2_initial) * t
        return w, c1, c2

    def _update_archive(self, plans) -> None:
        """Archive ∪ ``plans`` ([X, F, cv, base, penalty]) → its non-dominated plans,
        truncated by crowding."""
        pool = [np.concatenate([a, b]) for a, b in zip(self._archive, plans, strict=True)]
        keep = non_dominated(pool[1], pool[2])
        if keep.size > self.archive_size:
            keep = keep[truncate_by_crowding(pool[1][keep], self.archive_size)]
        self._archive = [a[keep] for a in pool]

    def _leaders(self, rng: np.random.Generator) -> np.ndarray:
        """(P, n_var) social guides: binary tournaments on the archive's crowding, and for
        the weighted sub-swarm its guide (:meth:`_guide`)."""
        AX, AF = self._archive[0], self._archive[1]
        cd = crowding_distance(AF)
        a, b = rng.integers(0, AX.shape[0], (2, self.particles))
        leaders = AX[np.where(cd[a] >= cd[b], a, b)]
        leaders[self._weighted] = self._gX
        return leaders

    def _perturb(self, rng, t, X, leaders, F, cv, J):
        """Trial positions replacing some moved ones (§3.3 around the leaders), and which."""
        P, n = X.shape
        span = self._upper - self._lower
        trial = X.copy()
        took = np.zeros(P, dtype=bool)
        if self.local_search and self.local_search_count > 0:
            # The worst particles: of the archive-led ones, those dominated by the most
            # others; of the weighted sub-swarm, those of highest J (IMOPSO's rule).
            count = min(self.local_search_count, P)
            dominated_by = dominance_matrix(F, cv).sum(axis=0).astype(float)
            slots = [np.argsort(np.where(self._weighted, -np.inf, dominated_by))[P - count :]]
            if self._weighted.any():
                by_j = np.where(self._weighted, np.where(np.isfinite(J), J, 1e300), -np.inf)
                slots.append(np.argsort(by_j)[P - min(count, int(self._weighted.sum())) :])
            slots = np.unique(np.concatenate(slots))
            amplitude = self.beta0 * np.exp(-self.alpha * t)
            offsets = rng.normal(0.0, 1.0, (slots.size, n)) / np.sqrt(n)
            trial[slots] = leaders[slots] + amplitude * span * offsets
            took[slots] = True
        if self.differential and P >= 3:
            candidate = ~took & (self._stall >= self.stagnation)
            keys = np.where(candidate, rng.random(P), np.inf)
            cap = min(int(candidate.sum()), int(self.de_fraction * P))
            chosen = np.argsort(keys, kind="stable")[:cap]
            if cap > 0:
                r1, r2 = distinct_partners(chosen, P, rng)
                f = self.f_max - (self.f_max - self.f_min) * t
                trial[chosen] = leaders[chosen] + f * (self._X[r1] - self._X[r2])
                took[chosen] = True
        if self.levy:
            chosen = np.flatnonzero((rng.random(P) < self.levy_fraction) & ~took)
            steps = levy_steps((chosen.size, n), self.levy_beta, rng)
            x = X[chosen]
            trial[chosen] = x + self.levy_alpha * 0.01 * steps * (x - leaders[chosen])
            took[chosen] = True
        return np.clip(trial, self._lower, self._upper), took

    def _run(self, problem, rng):
        self._lower = np.asarray(problem.lower, dtype=np.float64)
        self._upper = np.asarray(problem.upper, dtype=np.float64)
        factor = problem.problem.penalty_factor
        P = self.particles
        X = np.clip(self.initial_population(problem, rng), self._lower, self._upper)
        ev = problem.evaluate(X)
        k = ev.F.shape[1]
        self._weighted = np.zeros(P, dtype=bool)
        self._weighted[P - round(self.weighted_share * P) :] = True
        # The current positions and the personal bests: objectives, violation, J's parts.
        cur = [X, ev.F, ev.cv, ev.base, ev.penalty]
        best = [a.copy() for a in cur]
        self._archive = [np.zeros((0, X.shape[1])), np.zeros((0, k))] + [np.zeros(0)] * 3
        self._update_archive(cur)
        V = np.zeros_like(X)
        v_max = self.vmax_fraction * (self._upper - self._lower)
        self._stall = np.zeros(P, dtype=np.int64)
        self._record(X, ev.J, self._archive[0].shape[0])
        for iteration in range(1, self.iterations + 1):
            t = iteration / self.iterations
            f_t = float(factor(t))
            w, c1, c2 = self._coefficients(t)
            # J at this iteration's penalty, of the remembered plans (re-scored, as IMOPSO
            # re-scores its memories as the penalty grows).
            cur_j = cur[3] + f_t * cur[4]
            best_j = best[3] + f_t * best[4]
            self._gX = self._guide(best, best_j, f_t)
            leaders = self._leaders(rng)
            self._X = cur[0]
            r1, r2 = rng.random(X.shape), rng.random(X.shape)
            V = np.clip(pso_velocity(V, cur[0], best[0], leaders, w, c1, c2, r1, r2), -v_max, v_max)
            moved = cur[0] + V
            outside = (moved < self._lower) | (moved > self._upper)
            moved = np.clip(moved, self._lower, self._upper)
            V = np.where(outside, 0.0, V)
            moved, took = self._perturb(rng, t, moved, leaders, cur[1], cur[2], cur_j)
            ev = problem.evaluate(moved)
            new = [moved, ev.F, ev.cv, ev.base, ev.penalty]
            new_j = ev.base + f_t * ev.penalty
            self._update_archive(new)
            # Greedy acceptance of trials: undone when not better than the previous
            # position (by J for the weighted sub-swarm, by constraint-domination else).
            worse = np.where(
                self._weighted, ~(new_j < cur_j), dominates(cur[1], cur[2], ev.F, ev.cv)
            )
            undo = took & worse
            cur = [_where(undo, old, fresh) for old, fresh in zip(cur, new, strict=True)]
            # Personal bests, from every evaluated position (trials included).
            better = np.where(
                self._weighted, new_j < best_j, dominates(ev.F, ev.cv, best[1], best[2])
            )
            coin = ~dominates(best[1], best[2], ev.F, ev.cv) & (rng.random(P) < 0.5)
            replace = better | (~self._weighted & coin)
            best = [_where(replace, fresh, old) for old, fresh in zip(best, new, strict=True)]
            self._stall = np.where(better, 0, self._stall + 1)
            self._record(moved, ev.J, self._archive[0].shape[0])
        AX, AF, Acv, Ab, Ap = self._archive
        return AX, AF, Acv, Ab + factor(1.0) * Ap

    def _guide(self, best, best_j, f_t) -> np.ndarray:
        """The weighted sub-swarm's guide: the plan of least J at this penalty among its
        personal bests and the archive (IMOPSO's gbest)."""
        a_j = self._archive[3] + f_t * self._archive[4]
        j = np.where(self._weighted, best_j, np.inf)
        i, ia = int(np.argmin(j)), int(np.argmin(a_j))
        return best[0][i].copy() if j[i] <= a_j[ia] else self._archive[0][ia].copy()


def _where(mask: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise choice: a where mask, else b (any trailing shape)."""
    return np.where(mask.reshape(-1, *([1] * (a.ndim - 1))), a, b)
