"""``pareto.png``: a front's pairwise projections and a 3-D view, the picks marked.

One panel per pair of objectives (points the validator passes filled, the others hollow
grey), and for three or more objectives a 3-D view of the first three. The knee point and
the weighted-sum plan (the pick ``weighted``) are marked in every panel.
"""

from __future__ import annotations

import itertools
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from auvfleet.viz._figure import finish

__all__ = ["ParetoFigureInfo", "plot_pareto"]


@dataclass
class ParetoFigureInfo:
    """What :func:`plot_pareto` drew."""

    panels: tuple[tuple[str, ...], ...]
    n_feasible: int
    n_infeasible: int
    marked: dict[str, int]
    path: Path | None = None


def plot_pareto(
    F: np.ndarray,
    objectives,
    feasible: np.ndarray,
    picks: dict[str, int],
    path: str | os.PathLike,
    *,
    title: str = "",
) -> ParetoFigureInfo:
    """Draw the front F (n, k) with objective names ``objectives``; write a PNG.

    Parameters
    ----------
    F : numpy.ndarray, shape (n, k)
    objectives : sequence of str
    feasible : numpy.ndarray of bool, shape (n,)
        The validator's verdict per point.
    picks : dict of str to int
        Pick rule → point index; ``knee`` and ``weighted`` are marked when present.
    path : str or PathLike
    title : str
    """
    F = np.asarray(F, dtype=float)
    feasible = np.asarray(feasible, dtype=bool)
    names = list(objectives)
    pairs = list(itertools.combinations(range(len(names)), 2))
    three_d = len(names) >= 3
    n_panels = len(pairs) + int(three_d)
    cols = min(n_panels, 4)
    rows = int(np.ceil(n_panels / cols))
    fig = Figure(figsize=(4.2 * cols, 3.8 * rows))
    FigureCanvasAgg(fig)
    marks = {
        rule: style
        for rule, style in (
            ("knee", dict(marker="*", s=220, color="tab:red", label="knee")),
            ("weighted", dict(marker="D", s=80, color="tab:orange", label="weighted sum J")),
        )
        if rule in picks
    }

    def draw(ax, cols_idx):
        coords = [F[:, c] for c in cols_idx]
        ax.scatter(*(c[feasible] for c in coords), s=18, color="tab:blue", label="feasible")
        if (~feasible).any():
            ax.scatter(
                *(c[~feasible] for c in coords),
                s=18,
                facecolors="none",
                edgecolors="0.5",
                label="infeasible",
            )
        for rule, style in marks.items():
            k = picks[rule]
            ax.scatter(*(c[k : k + 1] for c in coords), edgecolors="k", zorder=5, **style)

    panels = []
    for i, (a, b) in enumerate(pairs):
        ax = fig.add_subplot(rows, cols, i + 1)
        draw(ax, (a, b))
        ax.set_xlabel(names[a])
        ax.set_ylabel(names[b])
        ax.grid(alpha=0.3)
        panels.append((names[a], names[b]))
        if i == 0:
            ax.legend(fontsize=7, loc="best")
    if three_d:
        ax = fig.add_subplot(rows, cols, len(pairs) + 1, projection="3d")
        draw(ax, (0, 1, 2))
        ax.set_xlabel(names[0])
        ax.set_ylabel(names[1])
        ax.set_zlabel(names[2])
        panels.append(tuple(names[:3]))
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    info = ParetoFigureInfo(
        panels=tuple(panels),
        n_feasible=int(feasible.sum()),
        n_infeasible=int((~feasible).sum()),
        marked={rule: picks[rule] for rule in marks},
    )
    return finish(fig, info, path)
