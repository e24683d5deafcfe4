"""The package data flow: each package imports only those before it.

scenario -> environment -> validation -> planning -> mission -> io / viz -> reproduce ->
cli. The validator ranks before the planner and the mission, which judge their own
output with it; it imports neither, so it stays independent of what it judges. Every
``import`` and ``from ... import`` statement of every module under ``src/auvfleet`` is
read from its syntax tree — those inside functions too, which run later but still tie the
packages together — and one that reaches a package later in the flow is a violation. The
CLI modules at the top level (``cli*.py``, ``__main__.py``) may import anything;
``auvfleet`` itself (``__version__``), ``auvfleet._atomic`` and ``auvfleet._polyline`` sit
below every layer and import nothing of auvfleet. Imports by a name computed at run time
(``importlib.import_module(name)``) are not seen.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).parents[1] / "src"
PACKAGE = SRC / "auvfleet"

#: Rank of each package in the data flow; a package may import those of lower or equal rank.
RANKS = {
    "scenario": 0,
    "environment": 1,
    "validation": 2,
    "planning": 3,
    "mission": 4,
    "io": 5,
    "viz": 5,
    "reproduce": 6,
    "cli": 7,
}
#: Top-level modules below every layer: anything may import them, they import no auvfleet.
FOUNDATION = {"auvfleet", "auvfleet._atomic", "auvfleet._polyline"}


def module_name(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path) -> set[str]:
    """Every auvfleet module that ``path`` imports, anywhere in the file."""
    name = module_name(path)
    # The package a relative import starts from: the module's own for an __init__.py.
    here = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text("utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = here[: len(here) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            if module == "auvfleet":  # `from auvfleet import viz` imports a package
                found.update(
                    f"auvfleet.{a.name}" if _is_module(f"auvfleet.{a.name}") else module
                    for a in node.names
                )
            else:
                found.add(module)
    return {m for m in found if m == "auvfleet" or m.startswith("auvfleet.")}


def _is_module(name: str) -> bool:
    path = SRC.joinpath(*name.split("."))
    return path.is_dir() or path.with_suffix(".py").is_file()


def layer(module: str) -> str:
    """The layer a module belongs to: ``auvfleet.<package>``, a foundation module, or the
    CLI for the top-level command-line modules."""
    if module in FOUNDATION:
        return module
    top = module.split(".")[1]
    if top in RANKS:
        return f"auvfleet.{top}"
    if top.startswith("cli") or top == "__main__":
        return "auvfleet.cli"
    raise AssertionError(f"{module}: not in the data flow; give its package a rank in RANKS")


def rank(layer_name: str) -> int:
    return -1 if layer_name in FOUNDATION else RANKS[layer_name.split(".")[1]]


def violations() -> dict[tuple[str, str], str]:
    """(importer, imported layer) -> the imported module, for every import against the
    flow (the first module of that layer the importer names)."""
    found: dict[tuple[str, str], str] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        importer = module_name(path)
        own = layer(importer)
        for target in sorted(imported_modules(path)):
            theirs = layer(target)
            if own in FOUNDATION or rank(theirs) > rank(own):
                found.setdefault((importer, theirs), target)
    return found


def test_no_package_imports_one_later_in_the_flow():
    new = violations()
    assert not new, "imports against scenario -> environment -> ... -> cli:\n" + "\n".join(
        f"  {importer} imports {target}" for (importer, _), target in sorted(new.items())
    )


def test_function_local_and_relative_imports_are_seen(tmp_path, monkeypatch):
    # The reader itself: a late import inside a function and a relative one both count.
    fake = tmp_path / "auvfleet" / "scenario"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("")
    (fake / "late.py").write_text(
        "def f():\n    from auvfleet.planning.plan import plan_fleet\n"
        "    from ..mission import simulate\n"
    )
    monkeypatch.setitem(globals(), "SRC", tmp_path)
    assert imported_modules(fake / "late.py") == {"auvfleet.planning.plan", "auvfleet.mission"}
