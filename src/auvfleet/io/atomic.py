"""Atomic file writes for the exports (see :mod:`auvfleet._atomic`, shared by every layer)."""

from auvfleet._atomic import atomic_path, write_csv_atomic, write_text_atomic

__all__ = ["atomic_path", "write_csv_atomic", "write_text_atomic"]
