"""Say so when the numba kernels are about to be compiled (the first run after an install
or an upgrade), rather than leave a new user before a silent minute.

The kernels are compiled with ``cache=True``: numba writes each compiled kernel to an
index file (``.nbi``) and a data file beside its module (``__pycache__``, or
``NUMBA_CACHE_DIR``), and later processes load them in milliseconds. An index that is
missing, or stale (its module's source changed since), means a compilation. Reading the
indexes costs well under a millisecond per kernel.
"""

from __future__ import annotations

import importlib
import sys
from typing import TextIO

__all__ = ["KERNEL_MODULES", "announce_compilation", "uncached_kernels"]

#: Every module that defines numba kernels with ``cache=True`` (tests/test_first_contact.py
#: checks that the list is complete).
KERNEL_MODULES = (
    "auvfleet.environment._grid",
    "auvfleet.environment.obstacles",
    "auvfleet.environment.currents",
    "auvfleet.planning._fused",
    "auvfleet.planning.prediction",
    "auvfleet.mission._kernels",
)

_announced = False


def uncached_kernels() -> tuple[list[str], int]:
    """The cached kernels that have no usable cache entry yet, and how many there are.

    Returns
    -------
    uncached : list of str
        ``module.function`` of every kernel whose cache index is missing or stale.
    total : int
        Kernels with ``cache=True`` found in :data:`KERNEL_MODULES`.
    """
    uncached, total = [], 0
    for name in KERNEL_MODULES:
        module = importlib.import_module(name)
        for attr, obj in vars(module).items():
            cache = getattr(obj, "_cache", None)
            cache_file = getattr(cache, "_cache_file", None)
            if cache_file is None:  # not a dispatcher with an on-disk cache
                continue
            total += 1
            try:
                # numba's own check: {} when the index is missing or its source stamp is
                # not the module's current one.
                index = cache_file._load_index()
            except Exception:  # a numba without this internal: count it as cached
                index = {"unknown": None}
            if not index:
                uncached.append(f"{name}.{attr}")
    return uncached, total


def announce_compilation(stream: TextIO | None = None) -> bool:
    """Print one line to ``stream`` (stderr) if kernels are about to be compiled.

    Only once per process. Returns whether the line was printed.
    """
    global _announced
    if _announced:
        return False
    _announced = True
    uncached, total = uncached_kernels()
    if not uncached:
        return False
    print(
        f"compiling numba kernels ({len(uncached)} of {total} not cached yet): the first run "
        "after an install or upgrade takes about a minute longer; later runs load them "
        "from the cache",
        file=stream or sys.stderr,
        flush=True,
    )
    return True
