"""``auvfleet reproduce``: sweep the tasks of the chosen experiments, then tables, figures
and the report.

Output folder layout::

    OUT/tasks/*.json          one file per finished task (resume from these)
    OUT/<table>.csv           every table, and per-run data and convergence bands
    OUT/figures/*.png
    OUT/report.md, OUT/report.html
"""

from __future__ import annotations

import platform
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from auvfleet.environment.build import check_loaded
from auvfleet.scenario.load import LoadedScenario

from .engine import Progress, SweepInterrupted, SweepReport, run_sweep
from .experiments import EXPERIMENTS, Setup
from .figures import draw_figures
from .report import write_reports
from .sections import Section, write_csv
from .store import TaskStore

__all__ = ["CHOICES", "ReproduceOutcome", "ReproductionFailed", "reproduce"]

#: What ``auvfleet reproduce`` accepts, in report order.
CHOICES = (*EXPERIMENTS, "all")


@dataclass
class ReproduceOutcome:
    sweep: SweepReport
    sections: list[Section] = field(default_factory=list)
    written: list[Path] = field(default_factory=list)
    wall_s: float = 0.0

    @property
    def problems(self) -> list[str]:
        """What the summaries found wrong (a table that could not be made, ...)."""
        out = []
        for s in self.sections:
            out += [f"{s.experiment}: {p}" for p in s.problems]
        return out


class ReproductionFailed(RuntimeError):
    """Tasks of the sweep failed, so nothing was summarised (the tables would be partial).

    The message is one line: how many tasks failed, the first few with their errors, and
    a hint when the worker processes could not start at all. The finished tasks stay
    stored under ``OUT/tasks/``; running the same call again retries only the failed ones.

    Attributes
    ----------
    failed : list of (TaskSpec, str)
        Every failed task and its error (first line).
    sweep : SweepReport
        The whole sweep, finished tasks included.
    """

    #: Failures named in the message; the rest are counted.
    SHOWN = 3

    def __init__(self, sweep: SweepReport) -> None:
        self.sweep = sweep
        self.failed = list(sweep.failed)
        total = len(sweep.results) + len(self.failed)
        named = "; ".join(f"{spec.label}: {why}" for spec, why in self.failed[: self.SHOWN])
        more = len(self.failed) - self.SHOWN
        text = f"{len(self.failed)} of {total} tasks failed: {named}"
        if more > 0:
            text += f"; and {more} more"
        if any("BrokenProcessPool" in why for _, why in self.failed):
            # A spawned worker re-imports the caller's main module: a script without the
            # guard starts the sweep again inside every worker, which kills the pool.
            text += (
                " (the worker processes could not start: a script that calls reproduce() "
                'with workers > 1 must run it under `if __name__ == "__main__":`)'
            )
        super().__init__(text)


def reproduce(
    experiment: str,
    loaded: LoadedScenario,
    out: Path,
    *,
    seeds: Sequence[int],
    workers: int | None = None,
    scheduler: str | None = None,
    particles: int | None = None,
    iterations: int | None = None,
    figures: bool = True,
    progress: Progress | None = None,
    command: str = "",
) -> ReproduceOutcome:
    """Run one experiment (or ``all``) and write its tables, figures and report.

    Raises
    ------
    ScenarioError
        When ``loaded`` places an AUV outside its scene (on land, below the seabed, inside
        a solid, ...), before any task runs: the tasks build the environment in the workers.
    ReproductionFailed
        When a task fails: nothing is summarised (the tables would be partial), the
        exception names the failed tasks and why, and the finished tasks stay stored for
        the next run.
    SweepInterrupted
        On Ctrl-C (or SIGTERM turned into KeyboardInterrupt by the caller).
    """
    if experiment not in CHOICES:
        raise ValueError(f"experiment: unknown {experiment!r} (choose from {', '.join(CHOICES)})")
    check_loaded(loaded)
    t0 = time.perf_counter()
    names = list(EXPERIMENTS) if experiment == "all" else [experiment]
    setup = Setup(loaded, tuple(int(s) for s in seeds), particles, iterations)
    specs = [spec for name in names for spec in EXPERIMENTS[name].specs(setup)]
    sweep = run_sweep(
        specs,
        loaded,
        TaskStore(out / "tasks"),
        workers=workers,
        scheduler=scheduler,
        progress=progress,
    )
    if sweep.failed:
        raise ReproductionFailed(sweep)
    outcome = ReproduceOutcome(sweep)
    for name in names:
        section = EXPERIMENTS[name].summarise(setup, sweep.results)
        for table in section.tables + section.data_tables:
            path = out / f"{table.name}.csv"
            write_csv(path, table.columns, table.rows)
            outcome.written.append(path)
        outcome.sections.append(section)
    if figures:
        try:
            draw_figures(setup, out, outcome.sections, workers)
        except KeyboardInterrupt:
            raise SweepInterrupted(len(sweep.results), 0) from None
        outcome.written += [out / f.file for s in outcome.sections for f in s.figures]
    outcome.wall_s = time.perf_counter() - t0
    header = [
        f"Command: `{command}`" if command else "",
        f"Scenario: {loaded.scenario.name} ({loaded.source}), digest {setup.digest}",
        f"Seeds: {len(setup.seeds)} ({setup.seeds[0]}…{setup.seeds[-1]})",
        f"Tasks: {len(sweep.results)} ({sweep.computed} computed now, {sweep.reused} "
        f"reused from {out / 'tasks'}); compute time {sweep.compute_s:.0f} s in tasks, "
        f"wall time {outcome.wall_s:.0f} s",
        f"Made {datetime.now(UTC).strftime('%Y-%m-%d %H:%M UTC')} with auvfleet "
        f"{_version()} on Python {platform.python_version()}",
    ]
    info = write_reports(outcome.sections, [h for h in header if h], out)
    outcome.written += [info.markdown, info.html]
    return outcome


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("auvfleet")
    except PackageNotFoundError:
        return "(not installed)"
