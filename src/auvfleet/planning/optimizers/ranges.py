"""The allowed values of the optimizers' parameters: one definition, used by every entry.

Each optimizer class declares ``param_ranges``, a :class:`Range` per constructor parameter
(booleans need none: their range is true/false). The registry
(:mod:`auvfleet.planning.optimizers.base`) checks that every parameter has one, and the
same check serves ``--param KEY=VALUE`` on the command line, a scenario's
``[algorithms.<name>]`` table, :func:`~auvfleet.planning.plan.resolve_params` and
:func:`~auvfleet.planning.optimizers.get_optimizer`.

The ranges keep a value where the algorithm is defined and meaningful (a probability in
[0, 1], an inertia weight in [0, 1], an acceleration coefficient in [0, 4]); they are not
a recommendation: the defaults and the papers' values sit well inside them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = ["Range", "value_problem"]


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


#: Shared ranges, by what the parameter is.
PROBABILITY = Range(0.0, 1.0)
FRACTION = PROBABILITY
INERTIA = Range(0.0, 1.0)
ACCELERATION = Range(0.0, 4.0)
POSITIVE_INT = Range(1.0)
NON_NEGATIVE_INT = Range(0.0)
NON_NEGATIVE = Range(0.0)


def value_problem(default: Any, value: Any, allowed: Range | None) -> str | None:
    """What is wrong with ``value`` for a parameter of default ``default`` and range
    ``allowed``, or None when it is fine.

    Returns
    -------
    str or None
        ``expected true or false, got 1``, ``expected an integer, got 1.5``,
        ``expected a number, got 'x'``, ``1e+09 is outside the allowed range [0, 1]`` or
        ``'voronoi' is not allowed (one of uniform, channels)``.
    """
    # bool before int: bool is a subclass of int.
    if isinstance(default, bool):
        if not isinstance(value, bool):
            return f"expected true or false, got {value!r}"
        return None
    if isinstance(default, int | float):
        if isinstance(value, bool) or not isinstance(value, int | float):
            kind = "an integer" if isinstance(default, int) else "a number"
            return f"expected {kind}, got {value!r}"
        if isinstance(default, int) and not float(value).is_integer():
            return f"expected an integer, got {value!r}"
    elif isinstance(default, str) and not isinstance(value, str):
        return f"expected text, got {value!r}"
    if allowed is not None and not allowed.contains(value):
        if allowed.choices is not None:
            return f"{value!r} is not allowed ({allowed})"
        shown = f"{value:g}" if isinstance(value, float) else f"{value}"
        return f"{shown} is outside the allowed range {allowed}"
    return None
