"""Ctrl-C as a user expects it: one line, exit 130, whatever the command was doing.

Python turns SIGINT into a ``KeyboardInterrupt`` at the next bytecode. When that moment
falls inside numba's compiler (the first run after an install compiles the kernels), the
exception is raised in an llvmlite ``ctypes`` callback: Python prints it as "Exception
ignored ..." and numba then either fails with an unrelated ``RuntimeError`` or carries on
compiling as if nothing had happened (the command would then run to its end). So the command
records that the user interrupted it, keeps such unraisable reports quiet once it has, sends
an interrupt that could not leave a callback again a moment later (until one lands in code
that can raise it), and the CLI reads any error raised after the signal as the interruption
it is.
"""

from __future__ import annotations

import signal
import sys
import threading
from types import FrameType
from typing import Any

__all__ = ["CtrlC"]


class CtrlC:
    """Install, for the life of a command, a SIGINT handler that remembers it fired.

    Use as a context manager; :attr:`received` says whether the user pressed Ctrl-C. A
    process that inherited SIGINT ignored (a job started in the background) keeps it
    ignored, as Python's default handler would.
    """

    #: Delay [s] before an interrupt swallowed by a callback is sent again.
    RESEND_AFTER = 0.05

    def __init__(self) -> None:
        self.received = False
        self._previous_handler: Any = None
        self._previous_hook: Any = None
        self._active = False
        self._lock = threading.Lock()

    def _on_sigint(self, signum: int, frame: FrameType | None) -> None:
        self.received = True
        raise KeyboardInterrupt

    def _on_unraisable(self, report: Any) -> None:
        # After Ctrl-C, an interrupt raised where Python cannot propagate it (a ctypes
        # callback of the JIT compiler) is part of the same interruption: say nothing.
        if self.received and isinstance(report.exc_value, KeyboardInterrupt):
            if self._previous_handler is not None:  # our handler is installed: send it again
                resend = threading.Timer(self.RESEND_AFTER, self._resend)
                resend.daemon = True
                resend.start()
            return
        self._previous_hook(report)

    def _resend(self) -> None:
        # Under the lock, so that the signal is never sent after __exit__ restored the
        # previous handler (it would interrupt whatever the caller does next).
        with self._lock:
            if self._active:
                signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)

    def __enter__(self) -> CtrlC:
        self._previous_hook = sys.unraisablehook
        sys.unraisablehook = self._on_unraisable
        if threading.current_thread() is not threading.main_thread():
            return self  # only the main thread may set a handler; it keeps Python's
        current = signal.getsignal(signal.SIGINT)
        if current is signal.default_int_handler:  # not ignored, not someone else's
            self._previous_handler = current
            signal.signal(signal.SIGINT, self._on_sigint)
            self._active = True
        return self

    def __exit__(self, *exc: object) -> None:
        with self._lock:
            self._active = False
        sys.unraisablehook = self._previous_hook
        if self._previous_handler is not None:
            signal.signal(signal.SIGINT, self._previous_handler)
