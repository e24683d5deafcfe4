"""The text ``auvfleet --help`` and the commands' ``--help`` add to argparse's: the
algorithm names, the built-in scenarios, the default output folders and each algorithm's
``--param`` keys with their defaults and allowed ranges — all read from the registries,
so the help never goes stale."""

from __future__ import annotations

import textwrap

from auvfleet.cli.output import DEFAULT_FOLDERS

__all__ = [
    "DEFAULT_REPRODUCE_OUT",
    "algorithm_in",
    "main_epilog",
    "param_epilog",
    "scenario_help",
]

DEFAULT_REPRODUCE_OUT = "auvfleet-reproduction"
_WIDTH = 79


def _builtin_scenarios() -> list[str]:
    from auvfleet.scenario.load import BUILTIN_SCENARIOS

    return list(BUILTIN_SCENARIOS)


def scenario_help() -> str:
    """Help of the SCENARIO argument, naming the built-in scenarios."""
    return (
        "a scenario file or a built-in scenario: "
        + ", ".join(_builtin_scenarios())
        + " (default: %(default)s)"
    )


def main_epilog() -> str:
    """The epilog of ``auvfleet --help``."""
    from auvfleet.planning.optimizers import available

    folders = ", ".join(f"{cmd} {folder}/" for cmd, folder in DEFAULT_FOLDERS.items())
    parts = [
        f"algorithms (--algorithm, any case): {', '.join(available())}",
        f"built-in scenarios: {', '.join(_builtin_scenarios())} "
        "('auvfleet scenario list' describes them)",
        f"default output folders (--out): {folders}, reproduce {DEFAULT_REPRODUCE_OUT}/",
        "each algorithm's --param keys, defaults and ranges: 'auvfleet plan --help' "
        "(or 'auvfleet run --algorithm NAME --help' for one algorithm)",
        "exit status: 0 success, 2 bad input, 3 a result that is not a success, 130 interrupted",
    ]
    return "\n".join(_fill(p) for p in parts)


def _fill(text: str) -> str:
    return textwrap.fill(text, _WIDTH, subsequent_indent="  ", break_on_hyphens=False)


def param_epilog(only: str | None = None) -> str:
    """The ``--param`` keys of every algorithm (or of ``only``), with default and range.

    ``particles`` and ``iterations`` have their own options and are left out.
    """
    from auvfleet.planning.optimizers import available, optimizer_parameters, parameter_ranges

    names = available()
    if only is not None and only.strip().lower() in names:
        names = [only.strip().lower()]
    blocks = [
        _fill(
            "--param KEY=VALUE keys per algorithm, as KEY=default and the allowed range "
            "(booleans: true or false); a scenario's [algorithms.NAME] takes the same:"
        )
    ]
    for name in names:
        defaults = optimizer_parameters(name)
        ranges = parameter_ranges(name)
        items = []
        for key, default in defaults.items():
            if key in ("particles", "iterations"):
                continue
            shown = str(default).lower() if isinstance(default, bool) else f"{default}"
            allowed = ranges[key]
            if allowed is None:
                items.append(f"{key}={shown}")
            elif allowed.choices is not None:
                items.append(f"{key}={shown} {{{'|'.join(allowed.choices)}}}")
            else:
                items.append(f"{key}={shown} {allowed}")
        blocks.append(_wrap_items(f"  {name}: ", items))
    return "\n".join(blocks)


def _wrap_items(head: str, items: list[str]) -> str:
    """``head`` then ``items`` joined by ``; ``, wrapped between items only (a range such
    as ``[0, 1]`` is never split)."""
    lines, line = [], head
    for i, item in enumerate(items):
        piece = item + (";" if i < len(items) - 1 else "")
        if len(line) + len(piece) + 1 > _WIDTH and line.strip():
            lines.append(line.rstrip())
            line = "      "
        line += piece + " "
    lines.append(line.rstrip())
    return "\n".join(lines)


def algorithm_in(argv: list[str]) -> str | None:
    """The value of ``--algorithm`` on the command line ``argv``, if any: ``run
    --algorithm pso --help`` then lists pso's ``--param`` keys only."""
    for i, item in enumerate(argv):
        if item == "--algorithm" and i + 1 < len(argv):
            return argv[i + 1]
        if item.startswith("--algorithm="):
            return item.partition("=")[2]
    return None
