"""The ``auvfleet`` command line: a thin layer over the library.

:func:`main` is the console script ``auvfleet`` and ``python -m auvfleet``. Exit status: 0
success, 2 bad input (with one line per problem on stderr), 3 a result that is not a
success (an infeasible plan, a failed mission), 130 interrupted.

The package's modules, one job each: :mod:`~auvfleet.cli.parser` (the arguments),
:mod:`~auvfleet.cli.help` (the help text read from the registries),
:mod:`~auvfleet.cli.entry` (dispatch and errors), a module per command group
(:mod:`~auvfleet.cli.scenario`, :mod:`~auvfleet.cli.plan`, :mod:`~auvfleet.cli.run`,
:mod:`~auvfleet.cli.export`, :mod:`~auvfleet.cli.pareto`, :mod:`~auvfleet.cli.reproduce`),
and what they share: :mod:`~auvfleet.cli.status`, :mod:`~auvfleet.cli.output` (output
folders and their manifest), :mod:`~auvfleet.cli.progress`, :mod:`~auvfleet.cli.jit` and
:mod:`~auvfleet.cli.interrupt`.
"""

from auvfleet.cli.entry import main

__all__ = ["main"]
