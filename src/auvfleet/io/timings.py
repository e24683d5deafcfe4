"""Which fields of ``plan.json`` and ``result.json`` are wall-clock timings.

Everything else in those files is a function of the scenario, the algorithm, its
parameters and the seed: two runs of the same mission write the same bytes once these
fields are taken out. They are kept where they have always been (the names are public)
and listed here, so that tools comparing runs remove exactly them.
"""

from __future__ import annotations

import copy
import hashlib
import json
from pathlib import Path
from typing import Any

__all__ = ["TIMING_FIELDS", "deterministic_digest", "without_timings"]

#: Per output file, the paths (keys from the document's root) of its timing fields [s].
TIMING_FIELDS: dict[str, tuple[tuple[str, ...], ...]] = {
    "plan.json": (("elapsed_s",),),
    "result.json": (("plan", "elapsed_s"), ("mission", "wall_time")),
}


def without_timings(doc: dict[str, Any], file: str) -> dict[str, Any]:
    """A copy of the document of ``file`` (``plan.json`` or ``result.json``) with its
    timing fields removed."""
    out = copy.deepcopy(doc)
    for path in TIMING_FIELDS[file]:
        node = out
        for key in path[:-1]:
            node = node.get(key, {}) if isinstance(node, dict) else {}
        if isinstance(node, dict):
            node.pop(path[-1], None)
    return out


def deterministic_digest(path: str | Path) -> str:
    """SHA-256 (hex) of an output file's content without its timings: of the bytes for a
    CSV, of the canonical JSON (sorted keys) without :data:`TIMING_FIELDS` for the JSON
    files."""
    path = Path(path)
    data = path.read_bytes()
    if path.name in TIMING_FIELDS:
        doc = without_timings(json.loads(data), path.name)
        data = json.dumps(doc, sort_keys=True, separators=(",", ":")).encode("utf-8")
    return hashlib.sha256(data).hexdigest()
