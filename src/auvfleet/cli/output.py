"""The output folders of ``auvfleet env``, ``plan``, ``run``, ``init-quality`` and
``pareto`` (:data:`DEFAULT_FOLDERS`): what belongs together is marked, and a new run never
mixes with an older one.

Every such command writes, beside its files, a manifest ``auvfleet.json``::

    {"manifest_version": 1, "command": "plan", "argv": [...], "scenario": "default",
     "seed": 0, "algorithm": "imopso", "auvfleet_version": "0.1.0",
     "started": "2026-12-16T20:00:00Z", "status": "ok", "exit_code": 0,
     "files": ["plan.json", "paths.csv", ...]}

``files`` are the folder's files this run wrote (paths relative to the folder, ``/``
separated). ``status`` is ``ok``, ``not-success`` (exit 3: an infeasible plan, a failed
mission — its files are written and are this run's), ``failed`` (an error part-way) or
``interrupted`` (Ctrl-C).

Rules, applied when a command opens its folder (after its input is checked, so a usage
error touches nothing):

- the files an earlier manifest lists are removed first (and directories left empty by
  it), so the folder holds one run's files only: a new ``plan.json`` never sits beside an
  older ``result.json``; files the manifest does not list (yours) are left alone;
- a folder without a manifest that holds files another auvfleet command writes (and this
  one does not, e.g. ``result.json`` where ``plan`` writes) is refused with exit 2, naming
  them: they may be results of an earlier version, which is not ours to delete;
- a folder the command created is removed again when the command fails or is
  interrupted, so a failed run leaves no empty (or partial) folder behind.

``auvfleet export DIR`` adds what it writes to ``DIR``'s manifest, so that the next run
there removes those files too.
"""

from __future__ import annotations

import json
import os
import shutil
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from auvfleet._atomic import write_text_atomic
from auvfleet.cli.jit import announce_compilation
from auvfleet.cli.status import UsageError

__all__ = [
    "COMMAND_FILES",
    "DEFAULT_FOLDERS",
    "MANIFEST",
    "OutputFolder",
    "OutputFolderError",
    "add_to_manifest",
    "out_dir",
]

MANIFEST = "auvfleet.json"

#: Each command's default ``--out`` folder: one per command, so that their files never
#: meet unless the user asks for one folder. ``run`` keeps the README's ``auvfleet-out``.
DEFAULT_FOLDERS = {
    "env": "auvfleet-env",
    "plan": "auvfleet-plan",
    "run": "auvfleet-out",
    "init-quality": "auvfleet-init-quality",
    "pareto": "auvfleet-pareto",
}

_ENV = ("environment.json", "environment.npz")
_PLAN = (
    "plan.json",
    "paths.csv",
    "plan_top.png",
    "plan_3d.png",
    "convergence.png",
    "plan.geojson",
    "vehicles",
)
#: The top-level names each command may write (``vehicles`` is a folder).
COMMAND_FILES: dict[str, frozenset[str]] = {
    "env": frozenset((*_ENV, "environment.png", "currents.png")),
    "plan": frozenset((*_PLAN, "plan.html")),
    "run": frozenset(
        (
            *_ENV,
            *_PLAN,
            "result.json",
            "trajectories.csv",
            "obstacles.csv",
            "mission_top.png",
            "mission_3d.png",
            "mission_timeline.png",
            "mission.geojson",
            "mission.html",
        )
    ),
    "init-quality": frozenset(("init_quality.json", "init_quality.csv", "init_scatter.png")),
    "pareto": frozenset(("pareto.json", "pareto.csv", "pareto.png", "plans", *_PLAN)),
}


class OutputFolderError(Exception):
    """The output folder cannot be used (one line, for exit status 2)."""


class OutputFolder:
    """One command's output folder, from :meth:`open` to :meth:`close`.

    Parameters
    ----------
    command : str
        A key of :data:`COMMAND_FILES`.
    argv : list of str
        The command line (after ``auvfleet``), recorded in the manifest.
    info : dict
        More to record (``scenario``, ``seed``, ``algorithm``); values may be None.
    """

    def __init__(self, command: str, argv: list[str], info: dict[str, Any]) -> None:
        self.command = command
        self.argv = list(argv)
        self.info = dict(info)
        self.path: Path | None = None
        self.created = False
        self._before: dict[str, tuple[int, int, int]] = {}
        self._started = ""

    def open(self, path: str | os.PathLike) -> Path:
        """Make (or check) the folder, remove the files of the run its manifest names.

        Raises
        ------
        OutputFolderError
            When the folder cannot be made, or holds another command's files without a
            manifest.
        """
        out = Path(path)
        if self.path is not None:
            if out != self.path:
                raise OutputFolderError(f"--out: a second output folder {str(out)!r}")
            return out
        if out.exists() and not out.is_dir():
            raise OutputFolderError(f"--out: {str(path)!r} is not a directory")
        if out.is_dir():
            _clear_previous_run(out, self.command)
        else:
            try:
                out.mkdir(parents=True)
            except OSError as exc:
                raise OutputFolderError(
                    f"--out: cannot create directory {str(path)!r}: {exc.strerror}"
                ) from None
            self.created = True
        self.path = out
        self._started = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
        self._before = _files(out)
        return out

    def close(self, status: str, exit_code: int) -> None:
        """End the run: write the manifest, or remove a folder this run made if the run
        failed or was interrupted. Nothing happens if the folder was never opened."""
        if self.path is None:
            return
        if self.created and status in ("failed", "interrupted"):
            shutil.rmtree(self.path, ignore_errors=True)
            return
        now = _files(self.path)
        # Ours: new files, and files rewritten since the run began (an atomic write is a
        # new file renamed over the old one: another inode, another time).
        mine = sorted(name for name, stamp in now.items() if self._before.get(name) != stamp)
        doc = {
            "manifest_version": 1,
            "command": self.command,
            "argv": self.argv,
            **self.info,
            "auvfleet_version": _version(),
            "started": self._started,
            "status": status,
            "exit_code": exit_code,
            "files": [n for n in mine if n != MANIFEST],
        }
        write_text_atomic(self.path / MANIFEST, json.dumps(doc, indent=1) + "\n")


def add_to_manifest(folder: Path, written: list[Path]) -> None:
    """Add ``written`` (files inside ``folder``) to ``folder``'s manifest, if it has one."""
    manifest = folder / MANIFEST
    doc = _read_manifest(manifest)
    if doc is None:
        return
    names = set(doc.get("files", []))
    for path in written:
        try:
            names.add(Path(path).resolve().relative_to(folder.resolve()).as_posix())
        except ValueError:  # written elsewhere
            continue
    doc["files"] = sorted(names)
    write_text_atomic(manifest, json.dumps(doc, indent=1) + "\n")


def out_dir(path: str, args=None) -> Path:
    """The output folder ``path``, made if needed; for a command with a manifest, through
    ``args.outputs`` (an :class:`OutputFolder`), which removes an earlier run's files and
    refuses another command's."""
    folder = getattr(args, "outputs", None)
    if folder is not None:
        try:
            out = folder.open(path)
        except OutputFolderError as exc:
            raise UsageError(str(exc)) from None
        announce_compilation()  # the input is checked; the work (and numba) starts
        return out
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out: cannot create directory {path!r}: {exc.strerror}") from None
    if not out.is_dir():
        raise UsageError(f"--out: {path!r} is not a directory")
    return out


def _clear_previous_run(out: Path, command: str) -> None:
    manifest = out / MANIFEST
    doc = _read_manifest(manifest)
    if doc is not None:
        for name in doc.get("files", []):
            target = (out / name).resolve()
            # Only files inside the folder, whatever the manifest says.
            if out.resolve() in target.parents and target.is_file():
                target.unlink()
                _remove_empty_parents(target.parent, out.resolve())
        manifest.unlink()
        return
    ours = COMMAND_FILES[command]
    foreign = sorted(
        name for name in set().union(*COMMAND_FILES.values()) - ours if (out / name).exists()
    )
    if foreign:
        raise OutputFolderError(
            f"--out: {str(out)!r} holds {', '.join(foreign)} of another auvfleet command "
            f"and no {MANIFEST} says which run they belong to; remove them or choose "
            "another folder"
        )


def _read_manifest(path: Path) -> dict | None:
    if not path.is_file():
        return None
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return doc if isinstance(doc, dict) and isinstance(doc.get("files"), list) else None


def _remove_empty_parents(folder: Path, root: Path) -> None:
    while folder != root and root in folder.parents:
        try:
            folder.rmdir()
        except OSError:  # not empty
            return
        folder = folder.parent


def _files(root: Path) -> dict[str, tuple[int, int, int]]:
    """Every file under ``root`` (relative ``/`` path → inode, size, modification time
    [ns]), temporary files of atomic writes excepted."""
    out = {}
    for dirpath, _, names in os.walk(root):
        for name in names:
            if ".tmp" in name:
                continue
            p = Path(dirpath) / name
            try:
                st = p.stat()
                out[p.relative_to(root).as_posix()] = (st.st_ino, st.st_size, st.st_mtime_ns)
            except OSError:
                continue
    return out


def _version() -> str:
    from auvfleet import __version__

    return __version__
