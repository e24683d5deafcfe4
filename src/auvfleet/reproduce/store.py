"""Finished tasks on disk: one file per task, written atomically, checked when read.

A sweep stores every task the moment it finishes, as ``<dir>/<spec.file_name>``, through a
temporary name and a rename, so an interrupted sweep leaves only whole files (and perhaps
a stray temporary, which is ignored). Each file carries its spec and a SHA-256 checksum
of spec and result; a file that does not parse, names another spec or fails its checksum
— a truncated copy, a hand edit, a disk error — is reported and the task is run again.
"""

from __future__ import annotations

import errno
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auvfleet.io.atomic import write_text_atomic

from .tasks import TaskSpec, canonical_digest

__all__ = ["FORMAT", "StoredTask", "TaskStore"]

FORMAT = "auvfleet-task/1"


@dataclass(frozen=True)
class StoredTask:
    spec: TaskSpec
    result: dict[str, Any]
    elapsed_s: float


class TaskStore:
    """The folder of finished task files of a reproduction."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)

    def path(self, spec: TaskSpec) -> Path:
        return self.folder / spec.file_name

    def save(self, spec: TaskSpec, result: dict[str, Any], elapsed_s: float) -> Path:
        """Write the task's file atomically; return its path.

        Raises
        ------
        OSError
            When the folder cannot be made or written (a full disk, no permission, a
            file in its place); no part of the task's file is left behind.
        """
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except FileExistsError:  # a file where the folder should be
            raise NotADirectoryError(errno.ENOTDIR, "not a directory", str(self.folder)) from None
        body = {"spec": spec.as_dict(), "result": result}
        doc = {
            "format": FORMAT,
            **body,
            "checksum": canonical_digest(body),
            "elapsed_s": float(elapsed_s),
        }
        path = self.path(spec)
        write_text_atomic(path, json.dumps(doc, allow_nan=True) + "\n")
        return path

    def load(self, spec: TaskSpec) -> tuple[StoredTask | None, str | None]:
        """The stored task, or ``(None, why)`` when its file is missing or unusable.

        ``why`` is ``None`` for a missing file (nothing to report) and a one-line reason
        for a corrupt or partial one.
        """
        path = self.path(spec)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return None, None
        except (OSError, UnicodeDecodeError) as exc:
            return None, f"{path.name}: unreadable ({exc})"
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            return None, f"{path.name}: not valid JSON ({exc.msg} at character {exc.pos})"
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            return None, f"{path.name}: not an {FORMAT} file"
        missing = [k for k in ("spec", "result", "checksum") if k not in doc]
        if missing:
            return None, f"{path.name}: missing {', '.join(missing)}"
        body = {"spec": doc["spec"], "result": doc["result"]}
        if canonical_digest(body) != doc["checksum"]:
            return None, f"{path.name}: checksum mismatch (partial or altered file)"
        if doc["spec"] != spec.as_dict():
            return None, f"{path.name}: holds another task's spec"
        return StoredTask(spec, doc["result"], float(doc.get("elapsed_s", float("nan")))), None
