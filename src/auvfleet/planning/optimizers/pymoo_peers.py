"""NSGA-II and MOPSO-CD from pymoo on the fleet problem, as planners (``nsga2``, ``mopso-cd``).

The problem pymoo sees is the identical
:class:`~auvfleet.planning.multiobjective.MultiObjectiveFleetProblem`: a vectorised
``Problem._evaluate`` that scores the whole population in one call, its objectives as ``F``
and its violation as the one inequality constraint ``G = cv ≤ 0``. The algorithms run with
pymoo's defaults (only the population size is set, to ``particles``), for the same budget
``particles × (iterations + 1)`` evaluations (termination ``("n_eval", budget)``), with a
seed drawn from the run's generator, and — with ``seeding="channels"`` — from IMOPSO's
channel-seeded population passed as pymoo's ``sampling``.

pymoo's MOPSO-CD compares plans by their objectives only (its archive and personal bests
ignore ``G``); its reported set, like every planner's, is reduced to the plans no other
constraint-dominates (:meth:`~.mo_base.MultiObjectiveOptimizer.solve`).

References
----------
.. [1] J. Blank, K. Deb, "pymoo: Multi-objective optimization in Python", IEEE Access 8,
   pp. 89497–89509, 2020. doi:10.1109/ACCESS.2020.2990567
.. [2] K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective
   genetic algorithm: NSGA-II", IEEE Trans. Evol. Comput. 6(2), pp. 182–197, 2002.
"""

from __future__ import annotations

import numpy as np

from .mo_base import MultiObjectiveOptimizer, register_mo

__all__ = ["MOPSOCD", "NSGA2Planner", "PymooPlanner"]


def _pymoo_problem(problem, recorder):
    """The pymoo ``Problem`` of a ``MultiObjectiveFleetProblem``; ``recorder(X, ev)`` is
    told every evaluated population."""
    from pymoo.core.problem import Problem

    class FleetProblem(Problem):
        def __init__(self):
            super().__init__(
                n_var=problem.n_var,
                n_obj=problem.n_obj,
                n_ieq_constr=1,
                xl=np.asarray(problem.lower, dtype=np.float64),
                xu=np.asarray(problem.upper, dtype=np.float64),
            )

        def _evaluate(self, x, out, *args, **kwargs):
            ev = problem.evaluate(x)
            recorder(x, ev)
            # pymoo wants finite numbers; an unscorable plan is simply very bad.
            out["F"] = np.where(np.isfinite(ev.F), ev.F, 1e300)
            out["G"] = np.where(np.isfinite(ev.cv), ev.cv, 1e300)[:, None]

    return FleetProblem()


def _given_sampling(X: np.ndarray):
    """A pymoo ``Sampling`` that returns the population X (n, n_var)."""
    from pymoo.core.sampling import Sampling

    class Given(Sampling):
        def _do(self, problem, n_samples, **kwargs):
            return X[:n_samples].copy()

    return Given()


class PymooPlanner(MultiObjectiveOptimizer):
    """Common part of the pymoo planners: the problem, budget, seed and start."""

    def _algorithm(self, sampling):
        raise NotImplementedError

    def _run(self, problem, rng):
        from pymoo.optimize import minimize

        def record(X, ev):
            self._record(X, ev.J, 0)

        # The start first, so that a channel-seeded start is the one every planner given
        # the same generator draws (MO-IMOPSO's own first swarm).
        sampling = None
        if self.seeding == "channels":
            sampling = _given_sampling(self.initial_population(problem, rng))
        seed = int(rng.integers(0, 2**31 - 1))
        algorithm = self._algorithm(sampling)
        res = minimize(
            _pymoo_problem(problem, record),
            algorithm,
            termination=("n_eval", self.budget),
            seed=seed,
            verbose=False,
        )
        # pymoo's optimum set (its feasible non-dominated plans, or its least infeasible
        # one), with its last population as a fallback when it reports none.
        found = res.opt if res.opt is not None and len(res.opt) else res.pop
        X = np.atleast_2d(np.asarray(found.get("X"), dtype=np.float64))
        # The reported plans' objectives, violation and J: re-scored once, outside the
        # budget (pymoo keeps F and G but not J).
        nfev = problem.nfev
        ev = problem.evaluate(X)
        problem.nfev = nfev
        return X, ev.F, ev.cv, ev.J


@register_mo
class NSGA2Planner(PymooPlanner):
    """pymoo's NSGA-II (Deb et al. 2002) with its defaults; ``pop_size = particles``."""

    name = "nsga2"

    def __init__(self, *, particles: int = 100, iterations: int = 100, seeding: str = "uniform"):
        super().__init__(particles=particles, iterations=iterations, seeding=seeding)

    def _algorithm(self, sampling):
        from pymoo.algorithms.moo.nsga2 import NSGA2

        return (
            NSGA2(pop_size=self.particles)
            if sampling is None
            else NSGA2(pop_size=self.particles, sampling=sampling)
        )


@register_mo
class MOPSOCD(PymooPlanner):
    """pymoo's MOPSO-CD (crowding-distance MOPSO) with its defaults; ``pop_size =
    particles``."""

    name = "mopso-cd"

    def __init__(self, *, particles: int = 100, iterations: int = 100, seeding: str = "uniform"):
        super().__init__(particles=particles, iterations=iterations, seeding=seeding)

    def _algorithm(self, sampling):
        from pymoo.algorithms.moo.mopso_cd import MOPSO_CD

        return (
            MOPSO_CD(pop_size=self.particles)
            if sampling is None
            else MOPSO_CD(pop_size=self.particles, sampling=sampling)
        )
