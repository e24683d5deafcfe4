"""The command line's exit statuses and its bad-input error.

Exit status: 0 success, 2 bad input (with one line per problem on stderr), 3 a result that
is not a success (an infeasible plan, a failed mission), 130 interrupted (Ctrl-C, or
SIGTERM during ``reproduce``).
"""

from __future__ import annotations

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_INTERRUPTED",
    "EXIT_NOT_SUCCESS",
    "EXIT_OK",
    "UsageError",
]

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_NOT_SUCCESS = 3
EXIT_INTERRUPTED = 130


class UsageError(Exception):
    """Bad input found by the CLI itself (a directory that cannot be made, ...)."""
