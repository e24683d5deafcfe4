"""The optimizer abstraction shared by every global planner (Sun & Lv 2025 §6.3).

Three pieces, in the manner of pymoo's ``core`` and scipy.optimize:

- :class:`Problem`, the protocol every problem implements: a box-bounded real vector of
  ``n_var`` variables and a *vectorised* fitness ``evaluate(X, progress)`` over a
  population ``X`` of shape ``(n_pop, n_var)``, minimised.
- :class:`Optimizer`, a template method: :meth:`Optimizer.minimize` runs
  ``_initialize`` (iteration 0) and then ``_step`` once per iteration; subclasses
  override only those hooks and a few small ones (``_initial_population``,
  ``_converged``). The base class owns the bookkeeping that must be identical for every
  algorithm: the evaluation budget, bounds checks, the treatment of non-finite fitness,
  the best-so-far record and the history.
- A registry of optimizer classes keyed by their ``name``, with helpers that turn
  ``--param key=value`` text into typed constructor arguments (the parameters' types and
  ranges: :mod:`auvfleet.scenario.optimizer_params`).

Budget
------
Every iteration evaluates exactly ``particles`` candidates, the initial population being
iteration 0, so a run costs ``particles × (iterations + 1)`` evaluations, plus one final
re-evaluation of the best candidate at ``progress = 1`` so that the reported ``fun`` uses
the final (fixed) constraint penalty (docs/model.md). The base class checks this per iteration
and raises if a subclass breaks it: comparisons between algorithms are only fair at equal
budgets (docs/decisions.md, "Budget").

Non-finite fitness
------------------
A problem may return NaN or ±inf. Every non-finite value is replaced by +inf before an
algorithm sees it, so NaN and +inf rank worst and neither -inf nor NaN can become the
best-so-far.

Dynamic penalties and weights
-----------------------------
The planning problem's fitness changes with ``progress`` (docs/model.md: μ(t) rises so that
early search may cross constraints and late search may not, and a weight schedule may move
J's weights from safety to energy). Comparing a memory scored at an earlier ``progress``
with a candidate scored now would favour the stale memory: measured on the default
scenario, GWO and BOA never improved on their initial best. So a problem may expose its
fitness in parts, ``evaluate_parts(X) -> (part_0, …, penalty)`` (a tuple of (n_pop,)
arrays, the constraint penalty last) with ``part_factors(progress) -> (c_0, …)`` and
``evaluate(X, progress) == Σ_k c_k(progress) · part_k``, and then

- the algorithms' memories (PSO's personal bests, GA's parents and elites, GWO's leaders,
  BOA's greedy memory) are re-scored at the current ``progress`` before every comparison
  (:meth:`Optimizer._rescore`), at no extra evaluation;
- the best-so-far — the run's answer and its ``history["best"]`` — is tracked on the final
  scale (``progress = 1``, the scale of every reported figure), so it is non-increasing and
  ``x`` is the best candidate by the measure that is reported.

A problem without ``evaluate_parts`` is scored as it is evaluated and nothing is re-scored.
"""

from __future__ import annotations

import inspect
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, TypeVar, runtime_checkable

import numpy as np

from auvfleet.planning.objectives import combine_parts
from auvfleet.scenario.optimizer_params import OPTIMIZER_PARAMS, SEEDINGS, Range, coerce_param

from .seeding import channel_seeded_population

__all__ = [
    "OptimizeResult",
    "Optimizer",
    "Problem",
    "available",
    "canonical_name",
    "get_optimizer",
    "optimizer_parameters",
    "parameter_ranges",
    "parse_param",
    "register",
]


@runtime_checkable
class Problem(Protocol):
    """A box-bounded, vectorised minimisation problem.

    Attributes
    ----------
    n_var : int
        Number of decision variables.
    lower, upper : numpy.ndarray, shape (n_var,), float64
        Box bounds, ``lower <= upper``, in the units of the variables (for the planning
        problem: knot coordinates in metres).

    Notes
    -----
    ``evaluate(X, progress)`` maps a population ``X`` of shape ``(n_pop, n_var)`` to a
    fitness of shape ``(n_pop,)``, minimised. ``progress`` in [0, 1] is the optimizer's
    fraction of its iteration budget; the planning problem raises its constraint penalty
    with it (the dynamic penalty, docs/model.md). The fitness may contain NaN or ±inf.
    """

    n_var: int
    lower: np.ndarray
    upper: np.ndarray

    def evaluate(self, X: np.ndarray, progress: float = 1.0) -> np.ndarray:
        """Fitness (n_pop,) of the population X (n_pop, n_var), minimised."""
        ...


@dataclass
class OptimizeResult:
    """Outcome of :meth:`Optimizer.minimize`, after ``scipy.optimize.OptimizeResult``.

    Attributes
    ----------
    x : numpy.ndarray, shape (n_var,)
        Best candidate found.
    fun : float
        Fitness of ``x`` re-evaluated at ``progress = 1`` (the final penalty), or +inf
        when no finite fitness was found.
    success : bool
        Whether a finite best fitness was found.
    message : str
        Why the run ended.
    nit : int
        Iterations done after the initial population (iteration 0).
    nfev : int
        Fitness evaluations (candidates), including the final re-evaluation.
    history : dict of str to numpy.ndarray
        Per iteration ``0 … nit`` (length ``nit + 1``): ``best``, the best-so-far fitness
        on the final scale (``progress = 1``; non-increasing); ``mean``, the mean finite
        fitness, on the same scale, of the candidates evaluated in that iteration (NaN
        when none is finite); ``diversity``, the mean Euclidean distance of the
        population to its centroid in box-normalised coordinates [0, 1]^n_var.
    elapsed_s : float
        Wall time of the run [s].
    stop_iteration : int
        Iteration at which the optimizer's convergence test first fired; ``nit`` when it
        never fired.
    algorithm : str
        Registry name of the optimizer.
    params : dict
        The optimizer's constructor parameters, enough to rebuild it.
    """

    x: np.ndarray
    fun: float
    success: bool
    message: str
    nit: int
    nfev: int
    history: dict[str, np.ndarray] = field(repr=False)
    elapsed_s: float
    stop_iteration: int
    algorithm: str
    params: dict[str, Any]


Callback = Callable[[int, float], object]


class Optimizer:
    """Base class of the population-based optimizers (template method).

    Parameters
    ----------
    particles : int, default 100
        Population size P: candidates evaluated per iteration (Table 1: N = 100).
    iterations : int, default 100
        Iterations T after the initial population (Table 1: T = 100).
    seeding : {"uniform", "channels"}, default "uniform"
        The initial population: uniform in the box, or IMOPSO's channel-seeded swarm
        (:mod:`.seeding`), so that optimizers can be compared from the same start.

    Notes
    -----
    A subclass sets the class attribute ``name``, takes every setting as an explicit
    keyword argument stored under the same attribute name (so :meth:`get_params`
    round-trips), and implements two hooks:

    ``_initialize(problem, rng) -> (X, F)``
        Draw the initial population (use :meth:`_initial_population`), evaluate it with
        :meth:`_evaluate` at progress 0 and set up the algorithm's state.
    ``_step(problem, rng, iteration) -> (X, F)``
        One iteration ``1 … T``: move the population, clip it to the box (:meth:`_clip`),
        evaluate it with :meth:`_evaluate` at :meth:`_progress` ``(iteration)``.

    Both return the *current population* and its sanitised fitness, which feed the
    history (mean fitness, diversity). Each must evaluate exactly ``particles``
    candidates in total. Optional hooks: :meth:`_initial_population` (IMOPSO's chaotic
    initialisation replaces it) and :meth:`_converged` (a convergence test, §5.6).

    State lives on the instance during a run, so one instance must not run two
    :meth:`minimize` calls concurrently; sequential calls are independent.
    """

    name: ClassVar[str] = ""
    #: When True, the run ends at the first iteration where :meth:`_converged` fires;
    #: otherwise that iteration is only recorded (``stop_iteration``) and the run uses its
    #: full budget, keeping budgets equal across algorithms.
    halt_on_convergence: ClassVar[bool] = False

    def __init__(
        self, *, particles: int = 100, iterations: int = 100, seeding: str = "uniform"
    ) -> None:
        if seeding not in SEEDINGS:
            raise ValueError(f"seeding must be one of {', '.join(SEEDINGS)}, got {seeding!r}")
        self.seeding = seeding
        if int(particles) != particles or particles < 1:
            raise ValueError(f"particles must be a positive integer, got {particles!r}")
        if int(iterations) != iterations or iterations < 0:
            raise ValueError(f"iterations must be a non-negative integer, got {iterations!r}")
        self.particles = int(particles)
        self.iterations = int(iterations)

    # ------------------------------------------------------------------ public API

    def get_params(self) -> dict[str, Any]:
        """Constructor parameters of this instance (scikit-learn style)."""
        return {key: getattr(self, key) for key in _constructor_defaults(type(self))}

    def minimize(
        self,
        problem: Problem,
        rng: np.random.Generator,
        callback: Callback | None = None,
    ) -> OptimizeResult:
        """Minimise ``problem`` over its box.

        Parameters
        ----------
        problem : Problem
            The problem; see :class:`Problem`.
        rng : numpy.random.Generator
            Source of every random draw of the run. The same generator state gives the
            same result.
        callback : callable, optional
            ``callback(iteration, best_fitness)`` after every iteration, including the
            initial population (iteration 0). Its return value is ignored.

        Returns
        -------
        OptimizeResult
        """
        if not isinstance(rng, np.random.Generator):
            raise TypeError(
                f"rng must be a numpy.random.Generator, got {type(rng).__name__}; "
                "use numpy.random.default_rng(seed)"
            )
        lower, upper = _check_problem(problem)
        start = time.perf_counter()
        self._problem = problem
        self._lower, self._upper = lower, upper
        span = upper - lower
        # A fixed variable (zero span) contributes nothing to the normalised diversity.
        self._inv_span = np.divide(1.0, span, out=np.zeros_like(span), where=span > 0)
        self._nfev = 0
        self._has_parts = hasattr(problem, "evaluate_parts") and hasattr(problem, "part_factors")
        self._last_parts: tuple[np.ndarray, ...] = ()
        self._best_x: np.ndarray | None = None
        self._best_f = np.inf
        self._best_penalty = 0.0  # the penalised part of the best's fitness (0: none)
        self._history: dict[str, list[float]] = {"best": [], "mean": [], "diversity": []}

        X, F = self._initialize(problem, rng)
        self._check_budget(0, self._nfev)
        self._record(X, F)
        if callback is not None:
            callback(0, self._best_f)

        nit = 0
        stop_iteration: int | None = None
        for iteration in range(1, self.iterations + 1):
            before = self._nfev
            X, F = self._step(problem, rng, iteration)
            self._check_budget(iteration, self._nfev - before)
            self._record(X, F)
            nit = iteration
            if callback is not None:
                callback(iteration, self._best_f)
            if stop_iteration is None and self._converged(iteration):
                stop_iteration = iteration
                if self.halt_on_convergence:
                    break

        assert self._best_x is not None  # set by the first _evaluate
        x = self._best_x.copy()
        # Re-evaluate at the final penalty: the best-so-far may date from an early
        # iteration whose dynamic penalty was lower (docs/model.md: reports use the fixed μ).
        fun = float(self._call_problem(x[None, :], 1.0)[1][0])
        success = bool(np.isfinite(fun))
        if not success:
            message = "no candidate with a finite fitness was found"
        elif stop_iteration is not None and self.halt_on_convergence:
            message = f"converged at iteration {stop_iteration}"
        elif stop_iteration is not None:
            message = (
                f"maximum number of iterations reached (convergence test fired at "
                f"iteration {stop_iteration})"
            )
        else:
            message = "maximum number of iterations reached"
        history = {key: np.asarray(values, dtype=float) for key, values in self._history.items()}
        return OptimizeResult(
            x=x,
            fun=fun,
            success=success,
            message=message,
            nit=nit,
            nfev=self._nfev,
            history=history,
            elapsed_s=time.perf_counter() - start,
            stop_iteration=nit if stop_iteration is None else stop_iteration,
            algorithm=self.name,
            params=self.get_params(),
        )

    # ------------------------------------------------------------ hooks to override

    def _initialize(
        self, problem: Problem, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """Create and evaluate the initial population; return ``(X, F)``."""
        raise NotImplementedError(f"{type(self).__name__} must implement _initialize")

    def _step(
        self, problem: Problem, rng: np.random.Generator, iteration: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """Do iteration ``iteration`` (1 … T); return the new ``(X, F)``."""
        raise NotImplementedError(f"{type(self).__name__} must implement _step")

    def _initial_population(self, problem: Problem, rng: np.random.Generator) -> np.ndarray:
        """Initial positions (P, n_var): uniform in the box (``seeding="uniform"``, the
        baselines' published choice), or IMOPSO's problem-derived swarm
        (``seeding="channels"``, :func:`~.seeding.channel_seeded_population`)."""
        if self.seeding == "channels":
            return channel_seeded_population(problem, self.particles, self._lower, self._upper, rng)
        return rng.uniform(self._lower, self._upper, (self.particles, problem.n_var))

    def _converged(self, iteration: int) -> bool:
        """Convergence test after ``iteration``; the baselines never stop early."""
        return False

    # ------------------------------------------------------------ helpers for hooks

    def _progress(self, iteration: int) -> float:
        """Fraction of the iteration budget at ``iteration``, in [0, 1]."""
        return iteration / self.iterations if self.iterations > 0 else 1.0

    def _clip(self, X: np.ndarray) -> np.ndarray:
        """``X`` clipped to the problem's box."""
        return np.clip(X, self._lower, self._upper)

    def _evaluate(self, X: np.ndarray, progress: float) -> np.ndarray:
        """Evaluate candidates, count them and update the best-so-far.

        Parameters
        ----------
        X : numpy.ndarray, shape (n, n_var)
            Candidates, already inside the box.
        progress : float
            Fraction of the iteration budget, passed to the problem.

        Returns
        -------
        numpy.ndarray, shape (n,)
            Fitness with every non-finite value replaced by +inf.
        """
        X = np.asarray(X, dtype=float)
        if np.any(X < self._lower) or np.any(X > self._upper):
            # A bug in an algorithm, never the user's fault: say so loudly.
            raise RuntimeError(f"{type(self).__name__} evaluated a position outside the box")
        F, F_final = self._call_problem(X, progress)
        i = int(np.argmin(F_final))
        if self._best_x is None or F_final[i] < self._best_f:
            # The first call sets a best even if all are +inf, so it is always defined.
            self._best_x = X[i].copy()
            self._best_f = float(F_final[i])
            self._best_penalty = float(self._last_parts[-1][i])
        return F

    def _rescore(self, parts: tuple[np.ndarray, ...], progress: float) -> np.ndarray:
        """Fitness of remembered candidates at ``progress`` from their parts.

        ``parts`` is what :attr:`_last_parts` held after the evaluation that scored them
        (or rows of it). For a problem without parts it is ``(fitness as evaluated, 0)``,
        so nothing changes.
        """
        if not self._has_parts:
            return parts[0]
        factors = [float(c) for c in self._problem.part_factors(progress)]
        with np.errstate(invalid="ignore"):
            total = combine_parts(parts, factors)
        return np.where(np.isfinite(total), total, np.inf)

    @property
    def best_x(self) -> np.ndarray:
        """Best candidate evaluated so far in the current run (n_var,)."""
        assert self._best_x is not None
        return self._best_x

    @property
    def best_f(self) -> float:
        """Its sanitised fitness (+inf until a finite value is seen)."""
        return self._best_f

    # -------------------------------------------------------------------- internals

    def _call_problem(self, X: np.ndarray, progress: float) -> tuple[np.ndarray, np.ndarray]:
        """Sanitised fitness at ``progress`` and on the final scale; keeps the parts."""
        if self._has_parts:
            parts = [np.asarray(part, dtype=float) for part in self._problem.evaluate_parts(X)]
        else:
            fitness = np.asarray(self._problem.evaluate(X, progress), dtype=float)
            parts = [fitness, np.zeros_like(fitness)]
        for part in parts:
            if part.shape != (X.shape[0],):
                raise ValueError(
                    f"problem.evaluate returned shape {part.shape} for {X.shape[0]} "
                    f"candidates; expected ({X.shape[0]},)"
                )
        self._nfev += X.shape[0]
        bad = ~np.logical_and.reduce([np.isfinite(part) for part in parts])
        # A non-finite candidate ranks worst at every progress: +inf first, 0 elsewhere.
        self._last_parts = tuple(
            np.where(bad, np.inf if k == 0 else 0.0, part) for k, part in enumerate(parts)
        )
        return self._rescore(self._last_parts, progress), self._rescore(self._last_parts, 1.0)

    def _check_budget(self, iteration: int, used: int) -> None:
        if used != self.particles:
            raise RuntimeError(
                f"{type(self).__name__} evaluated {used} candidates in iteration "
                f"{iteration}; every iteration must evaluate exactly particles = "
                f"{self.particles}"
            )

    def _record(self, X: np.ndarray, F: np.ndarray) -> None:
        # The mean goes on the same (final) scale as the best: that of the candidates
        # evaluated in this iteration, re-scored at progress 1.
        F = self._rescore(self._last_parts, 1.0)
        finite = F[np.isfinite(F)]
        Z = (X - self._lower) * self._inv_span
        spread = np.linalg.norm(Z - Z.mean(axis=0), axis=1).mean()
        self._history["best"].append(self._best_f)
        self._history["mean"].append(float(finite.mean()) if finite.size else np.nan)
        self._history["diversity"].append(float(spread))


def _check_problem(problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """Validated float64 copies of the problem's bounds."""
    n = int(problem.n_var)
    lower = np.asarray(problem.lower, dtype=float).copy()
    upper = np.asarray(problem.upper, dtype=float).copy()
    if lower.shape != (n,) or upper.shape != (n,):
        raise ValueError(
            f"problem bounds must have shape ({n},); got {lower.shape} and {upper.shape}"
        )
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        raise ValueError("problem bounds must be finite")
    if np.any(lower > upper):
        raise ValueError("problem bounds must satisfy lower <= upper")
    return lower, upper


# ------------------------------------------------------------------------ registry

_REGISTRY: dict[str, type[Optimizer]] = {}

OptimizerType = TypeVar("OptimizerType", bound=type[Optimizer])


def register(cls: OptimizerType) -> OptimizerType:
    """Class decorator: add an :class:`Optimizer` subclass to the registry by its ``name``.

    The constructor must take only keyword parameters with defaults (no ``*args`` or
    ``**kwargs``), so that :func:`optimizer_parameters` can list them, and exactly the
    parameters that :data:`~auvfleet.scenario.optimizer_params.OPTIMIZER_PARAMS` gives
    under the same name, each default of the type given there.
    """
    if not (isinstance(cls, type) and issubclass(cls, Optimizer)):
        raise TypeError(f"register expects an Optimizer subclass, got {cls!r}")
    name = cls.name
    if not name or not isinstance(name, str):
        raise ValueError(f"{cls.__name__} needs a non-empty class attribute 'name'")
    existing = _REGISTRY.get(name)
    if existing is not None and existing.__qualname__ != cls.__qualname__:
        raise ValueError(f"optimizer name {name!r} is already used by {existing.__qualname__}")
    defaults = _constructor_defaults(cls)  # fails now, not at the first lookup
    _check_table(cls, defaults)
    _REGISTRY[name] = cls
    return cls


def available() -> list[str]:
    """Names of the registered optimizers, sorted."""
    return sorted(_REGISTRY)


def canonical_name(name: str) -> str:
    """The registered name of optimizer ``name``, whatever its case (``IMOPSO`` → ``imopso``).

    Raises
    ------
    ValueError
        If no optimizer has that name.
    """
    key = name.strip().lower()
    if key not in _REGISTRY:
        raise ValueError(f"unknown optimizer {name!r} (available: {', '.join(available())})")
    return key


def _lookup(name: str) -> type[Optimizer]:
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ValueError(
            f"unknown optimizer {name!r} (available: {', '.join(available())})"
        ) from None


def _check_table(cls: type[Optimizer], defaults: dict[str, Any]) -> None:
    """Raise TypeError unless ``OPTIMIZER_PARAMS[cls.name]`` types every constructor
    parameter of ``cls`` and no other."""
    where = f"{cls.__name__}: OPTIMIZER_PARAMS[{cls.name!r}]"
    table = OPTIMIZER_PARAMS.get(cls.name)
    if table is None:
        raise TypeError(f"{where} does not exist (auvfleet.scenario.optimizer_params)")
    missing = [key for key in defaults if key not in table]
    if missing:
        raise TypeError(f"{where} gives no range for {', '.join(missing)}")
    extra = [key for key in table if key not in defaults]
    if extra:
        raise TypeError(f"{where} lists {', '.join(extra)}, which the constructor lacks")
    for key, default in defaults.items():
        if type(default) is not table[key].kind:
            kind = table[key].kind.__name__
            raise TypeError(f"{where} types {key} as {kind}, but its default is {default!r}")


def parameter_ranges(name: str) -> dict[str, Range | None]:
    """The allowed values of every constructor parameter of optimizer ``name``, in
    signature order (None for a boolean: true or false)."""
    defaults = _constructor_defaults(_lookup(name))
    return {key: OPTIMIZER_PARAMS[name][key].allowed for key in defaults}


def get_optimizer(name: str, **params: Any) -> Optimizer:
    """Build the registered optimizer ``name`` with the given constructor parameters.

    Raises
    ------
    ValueError
        If ``name`` is not registered, a parameter is not one of its constructor's, or a
        value is not of its type or outside its range (:func:`parameter_ranges`).
    """
    cls = _lookup(name)
    known = _constructor_defaults(cls)
    unknown = sorted(set(params) - set(known))
    if unknown:
        raise ValueError(
            f"unknown parameter {unknown[0]!r} for {name} (parameters: {', '.join(known)})"
        )
    # One definition of what a value may be (OPTIMIZER_PARAMS): NaN is outside every
    # range, and so is infinity but where it means "no limit".
    typed = {k: coerce_param(name, k, v, f"parameter {k!r} of {name}") for k, v in params.items()}
    return cls(**typed)


def optimizer_parameters(name: str) -> dict[str, Any]:
    """Constructor parameters of optimizer ``name`` and their defaults, in order."""
    return dict(_constructor_defaults(_lookup(name)))


def parse_param(name: str, key: str, text: str) -> Any:
    """Convert the text of ``--param key=value`` to the parameter's type, checked against
    its range (:func:`~auvfleet.scenario.optimizer_params.coerce_param`).

    Parameters
    ----------
    name : str
        Registered optimizer name.
    key : str
        Constructor parameter name.
    text : str
        Value as typed: ``true``/``false`` for a bool (any case), an integer literal for
        an int, a number for a float (``inf`` allowed), anything for a str.

    Raises
    ------
    ValueError
        ``unknown parameter 'foo' for pso (parameters: …)``,
        ``parameter 'w': expected a number, got 'abc'`` or
        ``parameter 'w': 1e+09 is outside the allowed range [0, 1]``.
    """
    defaults = optimizer_parameters(name)
    if key not in defaults:
        raise ValueError(
            f"unknown parameter {key!r} for {name} (parameters: {', '.join(defaults)})"
        )
    return coerce_param(name, key, text, f"parameter {key!r}", text=True)


def _constructor_defaults(cls: type[Optimizer]) -> dict[str, Any]:
    """Keyword parameters of ``cls.__init__`` with their defaults, in signature order."""
    defaults: dict[str, Any] = {}
    for parameter in list(inspect.signature(cls.__init__).parameters.values())[1:]:
        if parameter.kind in (parameter.VAR_POSITIONAL, parameter.VAR_KEYWORD):
            raise TypeError(f"{cls.__name__}.__init__ must not take *args or **kwargs")
        if parameter.default is parameter.empty:
            raise TypeError(f"{cls.__name__}.__init__ parameter {parameter.name!r} needs a default")
        defaults[parameter.name] = parameter.default
    return defaults
