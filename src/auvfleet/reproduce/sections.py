"""What an experiment hands to the report: tables (CSV values and shown text), figures,
and findings in words."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from auvfleet.io.atomic import write_csv_atomic

__all__ = ["FigureRef", "Section", "Table", "fmt", "pm", "write_csv"]


@dataclass
class Table:
    """One table: raw values for its CSV and formatted cells for the report.

    Attributes
    ----------
    name : str
        CSV file stem (``comparison`` → ``comparison.csv``).
    title : str
    columns, rows : list
        The CSV: header and raw values (numbers in full precision).
    shown_columns, shown_rows : list
        The report's version: text cells, paper values beside ours.
    note : str
        Printed under the table.
    """

    name: str
    title: str
    columns: list[str]
    rows: list[list[Any]]
    shown_columns: list[str]
    shown_rows: list[list[str]]
    note: str = ""


@dataclass
class FigureRef:
    file: str  # relative to the output folder
    caption: str


@dataclass
class Section:
    """One experiment's part of the report."""

    experiment: str
    title: str
    question: str
    method: str
    tables: list[Table] = field(default_factory=list)
    data_tables: list[Table] = field(default_factory=list)  # CSV only (per run, curves)
    figures: list[FigureRef] = field(default_factory=list)
    findings: list[str] = field(default_factory=list)
    headline: tuple[int, ...] = (0,)  # the findings the report's summary repeats
    problems: list[str] = field(default_factory=list)
    data: dict[str, Any] = field(default_factory=dict)  # what the figures need of summarise()


def _cell(value: Any) -> Any:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    return value


def write_csv(path: str | Path, columns: list[str], rows: list[list[Any]]) -> None:
    """Write a CSV atomically; floats in full precision (repr), so equal values give equal
    bytes."""
    write_csv_atomic(path, columns, ([_cell(v) for v in row] for row in rows))


def fmt(value: float, digits: int = 2) -> str:
    """A number for a report cell: thousands separators, ``—`` for NaN."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if isinstance(value, float) and math.isinf(value):
        return "∞" if value > 0 else "−∞"
    if abs(value) >= 1e6:
        return f"{value:.3e}"
    return f"{value:,.{digits}f}"


def pm(mean: float, std: float, digits: int = 2) -> str:
    """``mean ± std`` (just the mean when the std is NaN, e.g. a single seed)."""
    if isinstance(std, float) and math.isnan(std):
        return fmt(mean, digits)
    return f"{fmt(mean, digits)} ± {fmt(std, digits)}"


def p_value(p: float) -> str:
    if isinstance(p, float) and math.isnan(p):
        return "—"
    return f"{p:.2g}" if p >= 1e-3 else f"{p:.1e}"
