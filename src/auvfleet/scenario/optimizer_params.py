"""The optimizers' parameters as a scenario, the command line and Python set them: each
one's type and allowed values, and the one conversion every value goes through.

A scenario's ``[algorithms.<name>]`` tables are part of the scenario file and are checked
when it is loaded, and the scenario package comes first in the data flow (it imports
nothing of the planner), so the schema of those tables lives here. :data:`OPTIMIZER_PARAMS`
gives, per optimizer, the type and range of every constructor parameter; the optimizers
(:mod:`auvfleet.planning.optimizers`) keep their defaults in their constructors'
signatures and read their ranges from here, and registering one whose constructor does not
match its table fails.

:func:`coerce_param` is the one check of a value, wherever it was set — a scenario's
``[algorithms.<name>]``, the text of ``--param KEY=VALUE``, an override of
:func:`~auvfleet.planning.plan.resolve_params` or
:func:`~auvfleet.planning.optimizers.get_optimizer`: its type, then its range, with an error
of one line that names where the value came from.

The ranges keep a value where the algorithm is defined and meaningful (a probability in
[0, 1], an inertia weight in [0, 1], an acceleration coefficient in [0, 4]); they are not
a recommendation: the defaults and the papers' values sit well inside them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = ["OPTIMIZER_PARAMS", "SEEDINGS", "Param", "Range", "coerce_param"]

#: The values of every optimizer's ``seeding`` parameter, the initial populations of
#: :mod:`auvfleet.planning.optimizers.seeding`.
SEEDINGS = ("uniform", "channels")


@dataclass(frozen=True)
class Range:
    """The values a parameter may take.

    Parameters
    ----------
    low, high : float, optional
        Bounds (None: unbounded on that side).
    low_open, high_open : bool, default False
        Whether the bound itself is excluded.
    choices : tuple of str, optional
        For a text parameter: the values allowed.
    """

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] | None = None

    def contains(self, value: Any) -> bool:
        """Whether ``value`` (already of the parameter's type) is allowed."""
        if self.choices is not None:
            return value in self.choices
        v = float(value)
        if math.isnan(v):
            return False
        if self.low is not None and (v < self.low or (self.low_open and v == self.low)):
            return False
        if self.high is not None and (v > self.high or (self.high_open and v == self.high)):
            return False
        return True

    def __str__(self) -> str:
        if self.choices is not None:
            return "one of " + ", ".join(self.choices)
        if self.low is not None and self.high is not None:
            left = "(" if self.low_open else "["
            right = ")" if self.high_open else "]"
            return f"{left}{self.low:g}, {_g(self.high)}{right}"
        if self.low is not None:
            return f"{'>' if self.low_open else '>='} {self.low:g}"
        if self.high is not None:
            return f"{'<' if self.high_open else '<='} {self.high:g}"
        return "any value"


def _g(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:g}"


@dataclass(frozen=True)
class Param:
    """An optimizer parameter's type (bool, int, float or str) and its allowed values
    (None for a boolean: true or false)."""

    kind: type
    allowed: Range | None = None

    def __post_init__(self) -> None:
        if self.kind not in (bool, int, float, str):
            raise TypeError(f"a parameter is a bool, int, float or str, not {self.kind!r}")
        if (self.allowed is None) != (self.kind is bool):
            raise TypeError("every parameter but a boolean has a range, a boolean none")


def _real(low: float, high: float, *, low_open: bool = False) -> Param:
    return Param(float, Range(low, high, low_open=low_open))


# Shared kinds of parameter, by what the parameter is.
PROBABILITY = _real(0.0, 1.0)
FRACTION = PROBABILITY
INERTIA = _real(0.0, 1.0)
ACCELERATION = _real(0.0, 4.0)
POSITIVE_INT = Param(int, Range(1.0))
NON_NEGATIVE_INT = Param(int, Range(0.0))
NON_NEGATIVE = Param(float, Range(0.0))
SWITCH = Param(bool)

# The base class's parameters (auvfleet.planning.optimizers.base.Optimizer).
_BUDGET = {"particles": POSITIVE_INT, "iterations": NON_NEGATIVE_INT}
_SEEDING = {"seeding": Param(str, Range(choices=SEEDINGS))}
_PSO = {
    "w": INERTIA,
    "c1": ACCELERATION,
    "c2": ACCELERATION,
    "vmax_fraction": _real(0.0, math.inf, low_open=True),  # inf: no clamp
}

#: Per registered optimizer, its constructor's parameters in signature order.
OPTIMIZER_PARAMS: dict[str, dict[str, Param]] = {
    "boa": {
        **_BUDGET,
        "sensory_modality": _real(0.0, 1.0, low_open=True),
        "modality_increase": _real(0.0, 1.0),
        "power_exponent": _real(0.0, 1.0),
        "switch_prob": PROBABILITY,
        "greedy": SWITCH,
        **_SEEDING,
    },
    "ga": {
        **_BUDGET,
        "crossover_prob": PROBABILITY,
        "eta_c": _real(0.0, 100.0),
        "crossover_var_prob": PROBABILITY,
        "eta_m": _real(0.0, 100.0),
        "mutation_rate": NON_NEGATIVE,  # mutated variables per child, p_m capped at 1
        "elite": NON_NEGATIVE_INT,  # and < particles, checked by the constructor
        "tournament_size": POSITIVE_INT,
        **_SEEDING,
    },
    "gwo": {**_BUDGET, "a_start": _real(0.0, 4.0), "a_end": _real(0.0, 4.0), **_SEEDING},
    "imopso": {
        **_BUDGET,
        **_PSO,
        "chebyshev": SWITCH,
        "pre_iteration": SWITCH,
        "boundary_injection": SWITCH,
        "dynamic_parameters": SWITCH,
        "levy": SWITCH,
        "differential": SWITCH,
        "local_search": SWITCH,
        "convergence": SWITCH,
        "pre_iterations": NON_NEGATIVE_INT,
        "n_base": NON_NEGATIVE_INT,
        "k_boundary": NON_NEGATIVE,
        "w_max": INERTIA,
        "w_min": INERTIA,
        "c1_initial": ACCELERATION,
        "c1_final": ACCELERATION,
        "c2_initial": ACCELERATION,
        "c2_final": ACCELERATION,
        "levy_alpha": _real(0.0, 10.0),
        "levy_beta": _real(0.0, 2.0, low_open=True),
        "levy_fraction": FRACTION,
        "f_max": _real(0.0, 2.0),
        "f_min": _real(0.0, 2.0),
        "stagnation": NON_NEGATIVE_INT,
        "de_fraction": FRACTION,
        "diversity_threshold": FRACTION,
        "beta0": _real(0.0, 10.0),
        "alpha": _real(0.0, 100.0),
        "local_search_count": NON_NEGATIVE_INT,
        "local_search_per_fleet": SWITCH,
        "conv_eps": FRACTION,
        "conv_window": POSITIVE_INT,
        "conv_delta": FRACTION,
        "stop_on_convergence": SWITCH,
        "eta": FRACTION,
        **_SEEDING,
    },
    "pso": {**_BUDGET, **_PSO, **_SEEDING},
    "woa": {
        **_BUDGET,
        "b": _real(0.0, 10.0, low_open=True),
        "a_start": _real(0.0, 4.0),
        "a_end": _real(0.0, 4.0),
        "spiral_prob": PROBABILITY,
        **_SEEDING,
    },
}


def coerce_param(algorithm: str, key: str, value: Any, field: str, *, text: bool = False) -> Any:
    """Parameter ``key`` of optimizer ``algorithm`` set to ``value``, as the parameter's
    type, once its type and range are checked.

    Parameters
    ----------
    algorithm, key : str
        An optimizer of :data:`OPTIMIZER_PARAMS` and one of its parameters (the callers
        report an unknown one in their own words).
    value : bool, int, float or str
        As a scenario file or Python gives it; with ``text``, as typed after ``--param``.
    field : str
        Where the value was set, the start of the error: ``algorithms.pso.w``,
        ``parameter 'w'``.
    text : bool
        Read ``value`` as text: ``true`` or ``false`` (any case) for a boolean, an integer
        literal for an integer, a number (``inf`` allowed) for a real, blanks around it
        ignored; a text parameter takes the text as it is.

    Returns
    -------
    bool, int, float or str
        An integer parameter given ``2.0`` is ``2``, a real one given ``1`` is ``1.0``.

    Raises
    ------
    ValueError
        ``<field>: <problem>``, e.g. ``algorithms.pso.c1: expected a number, got 'x'``,
        ``parameter 'particles': expected an integer, got '1.5'``,
        ``parameter 'w': 1e+09 is outside the allowed range [0, 1]`` or
        ``algorithms.gwo.seeding: 'voronoi' is not allowed (one of uniform, channels)``.
    """
    param = OPTIMIZER_PARAMS[algorithm][key]
    value, problem = _parsed(param.kind, value) if text else (value, _type_problem(param, value))
    if problem is None and param.allowed is not None and not param.allowed.contains(value):
        if param.allowed.choices is not None:
            problem = f"{value!r} is not allowed ({param.allowed})"
        else:
            shown = f"{value:g}" if isinstance(value, float) else f"{value}"
            problem = f"{shown} is outside the allowed range {param.allowed}"
    if problem is not None:
        raise ValueError(f"{field}: {problem}")
    return param.kind(value)


def _type_problem(param: Param, value: Any) -> str | None:
    """What is wrong with the type of ``value``, or None."""
    # bool before int: bool is a subclass of int.
    if param.kind is bool:
        return None if isinstance(value, bool) else f"expected true or false, got {value!r}"
    if param.kind is str:
        return None if isinstance(value, str) else f"expected text, got {value!r}"
    if isinstance(value, bool) or not isinstance(value, int | float):
        kind = "an integer" if param.kind is int else "a number"
        return f"expected {kind}, got {value!r}"
    if param.kind is int and not float(value).is_integer():
        return f"expected an integer, got {value!r}"
    return None


def _parsed(kind: type, text: str) -> tuple[Any, str | None]:
    """``text`` read as ``kind``, and what is wrong with it (or None)."""
    value = text.strip()
    if kind is bool:
        lowered = value.lower()
        if lowered not in ("true", "false"):
            return None, f"expected true or false, got {text!r}"
        return lowered == "true", None
    if kind is str:
        return text, None
    try:
        return kind(value), None
    except ValueError:
        return None, f"expected {'an integer' if kind is int else 'a number'}, got {text!r}"
