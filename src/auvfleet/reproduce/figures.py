"""Draw the experiments' figures, the independent pieces side by side in worker processes.

Half the figures' cost is re-running the median plan or mission of each algorithm (to
draw it, and to check it reproduces the stored numbers); those re-runs are independent,
so they are spread over the same number of local processes as the sweep.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

from .engine import _init_worker, _stop_pool
from .experiments import EXPERIMENTS, Setup
from .sections import FigureRef, Section

__all__ = ["draw_figures"]

Job = tuple[int, str, str, tuple]  # (section index, experiment, method, arguments)


def draw_figures(
    setup: Setup, out: Path, sections: Sequence[Section], workers: int | None = None
) -> None:
    """Draw every section's figures into ``out/figures`` and list them in the sections.

    The figures and problems of each section come in the order of its
    :meth:`~auvfleet.reproduce.experiments.Experiment.figure_jobs`, whatever order the
    pieces finish in.
    """
    jobs: list[Job] = [
        (k, s.experiment, method, args)
        for k, s in enumerate(sections)
        for method, args in EXPERIMENTS[s.experiment].figure_jobs(setup, s)
    ]
    n = min(workers or os.cpu_count() or 1, len(jobs))
    calls = [(setup, out, sections[k], name, method, args) for k, name, method, args in jobs]
    if n <= 1:
        done = [_draw(*call) for call in calls]
    else:
        pool = ProcessPoolExecutor(
            max_workers=n,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker,
            initargs=(setup.loaded, max(1, (os.cpu_count() or 1) // n)),
        )
        try:
            # Long pieces (the missions) first, so no worker is left with one at the end.
            order = sorted(range(len(calls)), key=lambda i: jobs[i][1] != "dynamic")
            futures = {i: pool.submit(_draw, *calls[i]) for i in order}
            done = [futures[i].result() for i in range(len(calls))]
        except BaseException:
            _stop_pool(pool)
            raise
        pool.shutdown(wait=True)
    for (k, *_), (figures, problems) in zip(jobs, done, strict=True):
        sections[k].figures.extend(figures)
        sections[k].problems.extend(problems)


def _draw(
    setup: Setup, out: Path, section: Section, name: str, method: str, args: tuple
) -> tuple[list[FigureRef], list[str]]:
    own = replace(section, figures=[], problems=[])
    getattr(EXPERIMENTS[name], method)(setup, out, own, *args)
    return own.figures, own.problems
