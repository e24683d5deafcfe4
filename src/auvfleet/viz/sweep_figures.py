"""Figures of a sweep over seeds: convergence as a median line with an IQR band.

:func:`plot_convergence_bands` draws, per panel, one median best-so-far curve per variant
(algorithm, parameter value, ablation arm) over its runs, with the band between the 25th
and the 75th percentile — what the paper's single convergence curves (Figs 6, 7, 20)
become over many seeds. Same conventions as :mod:`auvfleet.viz.convergence_figures`: a
private Agg figure, fixed algorithm colours, the log/linear axis rule of
:func:`~auvfleet.viz._figure.fitness_yscale`, an atomic PNG write.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from auvfleet.planning.convergence import convergence_bands
from auvfleet.viz._figure import DPI, algorithm_colours, finish, fitness_yscale

__all__ = ["BandFigureInfo", "plot_convergence_bands"]


@dataclass
class BandFigureInfo:
    """What :func:`plot_convergence_bands` drew (for tests and callers)."""

    panel_titles: tuple[str, ...]
    labels: tuple[tuple[str, ...], ...]
    yscales: tuple[str, ...]
    n_runs: tuple[tuple[int, ...], ...]
    path: Path | None = None


def plot_convergence_bands(
    panels: Sequence[tuple[str, Mapping[str, np.ndarray]]],
    path: str | os.PathLike,
    *,
    title: str,
    colour_keys: Mapping[str, str] | None = None,
) -> BandFigureInfo:
    """Draw median best-so-far curves with IQR bands, one panel per group; write a PNG.

    Parameters
    ----------
    panels : sequence of (str, mapping of str to array (n_runs, n_iterations)[, int])
        Per panel its title, per curve label the runs' best-so-far histories, and
        optionally the first iteration to show (a zoom on the tail, where the curves of
        close variants separate).
    path : str or PathLike
        The PNG to write; missing folders are created.
    title : str
        The figure's title.
    colour_keys : mapping of str to str, optional
        Per curve label the algorithm whose fixed colour it takes (default: the label).

    Returns
    -------
    BandFigureInfo
        What was drawn, with ``path`` set.
    """
    if not panels:
        raise ValueError("plot_convergence_bands: no panels to draw")
    n = len(panels)
    fig = Figure(figsize=(6.4 * min(n, 3), 4.6 * ((n + 2) // 3)), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    titles, labels, scales, runs = [], [], [], []
    for k, (panel_title, curves, *first) in enumerate(panels):
        start = int(first[0]) if first else 0
        ax = fig.add_subplot((n + 2) // 3, min(n, 3), k + 1)
        keys = {lab: (colour_keys or {}).get(lab, lab) for lab in curves}
        colours = algorithm_colours(list(keys.values()))
        medians = []
        for lab, c in curves.items():
            c = np.asarray(c, dtype=np.float64)
            med, lo, hi = (a[start:] for a in convergence_bands(c))
            medians.append(np.concatenate([med, lo, hi]))
            it = np.arange(start, start + med.size)
            col = colours[keys[lab]]
            ax.fill_between(it, lo, hi, color=col, alpha=0.18, lw=0)
            final = med[-1]
            ax.plot(it, med, color=col, lw=1.8, label=f"{lab}: median {final:.4g} (n={len(c)})")
        yscale = fitness_yscale(*medians)
        ax.set_yscale(yscale)
        ax.set_xlabel("iteration")
        ax.set_ylabel("best-so-far fitness" + (" (log scale)" if yscale == "log" else ""))
        ax.set_title(panel_title, fontsize=10.5)
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
        titles.append(panel_title)
        labels.append(tuple(curves))
        scales.append(yscale)
        runs.append(tuple(len(np.asarray(c)) for c in curves.values()))
    fig.suptitle(f"{title}\nmedian and interquartile band over seeds", fontsize=11)
    info = BandFigureInfo(tuple(titles), tuple(labels), tuple(scales), tuple(runs))
    return finish(fig, info, path)
