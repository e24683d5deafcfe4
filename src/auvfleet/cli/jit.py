"""Say so when numba compiles a kernel (the first run after an install or an upgrade),
rather than leave a new user before a silent minute.

The kernels are compiled with ``cache=True``: numba stores each compiled kernel beside its
module (``__pycache__``, or ``NUMBA_CACHE_DIR``) and later processes load it in
milliseconds. numba emits a ``numba:compile`` event only when it really compiles — a
kernel it loads from the cache emits none — so a listener on that event prints the line
exactly when, and only when, the wait begins.
"""

from __future__ import annotations

import sys
from typing import TextIO

__all__ = ["COMPILING", "announce_compilation"]

COMPILING = (
    "compiling numba kernels: the first run after an install or upgrade takes up to a "
    "minute longer; later runs load them from numba's cache"
)

_installed = False
_said = False  # shared by every listener, so the line is printed once per process


def announce_compilation(stream: TextIO | None = None) -> None:
    """From now on, print :data:`COMPILING` on ``stream`` (stderr) at the first kernel
    compilation of this process; once per process, whatever the number of kernels."""
    global _installed
    if _installed:
        return
    _installed = True
    from numba.core import event

    class _FirstCompile(event.Listener):
        def on_start(self, ev) -> None:
            global _said
            if not _said:
                _said = True
                print(COMPILING, file=stream or sys.stderr, flush=True)

        def on_end(self, ev) -> None:
            pass

    event.register("numba:compile", _FirstCompile())
