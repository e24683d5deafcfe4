"""``auvfleet export`` and ``auvfleet view``: the vehicle, GIS and viewer files of a plan or
a mission, written by ``plan`` and ``run`` too, and again from a folder they wrote."""

from __future__ import annotations

import sys
from pathlib import Path

from auvfleet.cli.output import add_to_manifest
from auvfleet.cli.status import EXIT_OK, UsageError

__all__ = ["cmd_export", "cmd_view", "write_mission_files", "write_viewer"]


def write_mission_files(out: Path, plan_doc: dict, tracks=None, mission=None) -> list[Path]:
    """The vehicle and GIS files of a plan (:mod:`auvfleet.io.mission_files`)."""
    from auvfleet.io.mission_files import write_mission_files as write

    return _mission_files(write, out, plan_doc, tracks, mission)


def _mission_files(write, *args) -> list[Path]:
    """Call a mission-file writer; a document it cannot export is bad input (exit 2), and
    what it skipped (the geo files of a scenario without ``[geo]``, the vehicle files of
    an infeasible plan) is said on stderr."""
    from auvfleet.io.mission_files import ExportError

    try:
        written, skipped = write(*args)
    except ExportError as exc:
        raise UsageError(str(exc)) from None
    if skipped:
        print(f"note: {skipped}", file=sys.stderr)
    return written


def cmd_export(args) -> int:
    """Write the vehicle and GIS files of an existing plan or result folder."""
    from auvfleet.io.mission_files import export_folder

    written = _mission_files(export_folder, args.folder, args.out)
    # Files written into a run's folder belong to it: the next run there removes them.
    add_to_manifest(Path(args.out or args.folder), written)
    for path in written:
        print(f"wrote          {path}")
    return EXIT_OK


def write_viewer(out: Path) -> list[Path]:
    """``mission.html`` of a finished run; a failure to write it is said on stderr and
    does not change the run's result (its files are all written already)."""
    try:
        from auvfleet.viz.mission_html import view_folder

        return [view_folder(out)]
    except Exception as exc:  # the viewer (even a missing plotly) must not hide the outcome
        print(f"note: mission.html not written: {exc}", file=sys.stderr)
        return []


def cmd_view(args) -> int:
    """Write the viewer page of an existing result folder."""
    from auvfleet.viz.mission_html import FolderError, view_folder

    try:
        print(f"wrote          {view_folder(args.folder, args.out)}")
    except FolderError as exc:
        raise UsageError(str(exc)) from None
    folder = Path(args.folder)
    if not (folder / "result.json").is_file() and not (folder / "environment.npz").is_file():
        print(
            f"note: {folder} has no environment.json / environment.npz: plan.html shows the "
            "paths only (`auvfleet env SCENARIO --out DIR` writes them)",
            file=sys.stderr,
        )
    return EXIT_OK
