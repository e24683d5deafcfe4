"""Population-based optimizers for the global planner (Sun & Lv 2025 §3, §6.3), and their registry.

Every optimizer minimises a :class:`Problem` (a vectorised fitness over a box) with the
same budget and the same contract; build one by name::

    from auvfleet.planning.optimizers import get_optimizer
    result = get_optimizer("pso", particles=50, iterations=200).minimize(problem, rng)

Registered baselines: ``pso`` (Kennedy & Eberhart 1995; Shi & Eberhart 1998), ``ga``
(real-coded, SBX + polynomial mutation), ``gwo`` (Mirjalili et al. 2014), ``woa``
(Mirjalili & Lewis 2016) and ``boa`` (Arora & Singh 2019). Importing this package
registers them.

Multi-objective planners (issue 16), in their own registry (:mod:`.mo_base`,
``get_mo_optimizer``): ``mo-imopso`` (:mod:`.mo_imopso`), and pymoo's ``nsga2`` and
``mopso-cd`` (:mod:`.pymoo_peers`).
"""

from .base import (
    Optimizer,
    OptimizeResult,
    Problem,
    available,
    canonical_name,
    get_optimizer,
    optimizer_parameters,
    parameter_ranges,
    parse_param,
    register,
)
from .boa import BOA
from .ga import GA
from .gwo import GWO
from .imopso import IMOPSO
from .mo_base import FrontResult, get_mo_optimizer, mo_available, mo_parameters
from .mo_imopso import MOIMOPSO
from .pso import PSO, pso_velocity
from .pymoo_peers import MOPSOCD, NSGA2Planner
from .woa import WOA


def equal_budget_params(algorithm: str) -> dict:
    """Parameters that make ``algorithm`` spend its whole budget: what comparisons at
    equal budget pass (``imopso`` stops at convergence by default, §5.6)."""
    return (
        {"stop_on_convergence": False}
        if "stop_on_convergence" in optimizer_parameters(algorithm)
        else {}
    )


__all__ = [
    "BOA",
    "GA",
    "GWO",
    "IMOPSO",
    "MOIMOPSO",
    "MOPSOCD",
    "PSO",
    "WOA",
    "FrontResult",
    "NSGA2Planner",
    "OptimizeResult",
    "Optimizer",
    "Problem",
    "available",
    "canonical_name",
    "equal_budget_params",
    "get_mo_optimizer",
    "get_optimizer",
    "mo_available",
    "mo_parameters",
    "optimizer_parameters",
    "parameter_ranges",
    "parse_param",
    "pso_velocity",
    "register",
]
