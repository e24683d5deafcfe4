"""Figures of an optimizer's convergence: one run's fitness and diversity, or several runs'.

- :func:`plot_convergence` (``convergence.png``): best-so-far and mean fitness per
  iteration and the population's diversity;
- :func:`plot_convergence_many` overlays the best curves of several runs to compare
  algorithms, one fixed colour per algorithm
  (:func:`~auvfleet.viz._figure.algorithm_colours`).

The fitness axis is logarithmic when the values span more than
:data:`~auvfleet.viz._figure.LOG_DECADES` decades
(:func:`~auvfleet.viz._figure.fitness_yscale`). The figures
follow the conventions of :mod:`auvfleet.viz._figure` (a private Agg figure, never pyplot;
PNGs written atomically) and report what they drew as a
:class:`~auvfleet.viz.plan_figures.PlanFigureInfo`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from auvfleet.planning.optimizers import OptimizeResult
from auvfleet.planning.plan import PlanResult
from auvfleet.viz._figure import DPI, algorithm_colours, finish, fitness_yscale, format_fitness
from auvfleet.viz.plan_figures import PlanFigureInfo

__all__ = [
    "convergence_figure",
    "convergence_many_figure",
    "plot_convergence",
    "plot_convergence_many",
]

#: Figure size [in] of one run's convergence; the overlay of several is lower.
FIGSIZE_CONVERGENCE = (9.5, 7.5)

# Runs of the same algorithm differ by line style.
_LINESTYLES = ("-", "--", ":", "-.")


def plot_convergence(
    result: PlanResult | OptimizeResult, path: str | os.PathLike
) -> PlanFigureInfo:
    """Draw an optimizer run's convergence and write it as a PNG (``convergence.png``).

    Top panel: best-so-far and population-mean fitness per iteration 0 … nit (iterations
    whose mean is NaN — no finite fitness in the population — are left out), the final
    plan's fitness re-evaluated at the full penalty, and the iteration at which the
    convergence test fired when that is before the last. The fitness axis is logarithmic
    when the values span more than :data:`~auvfleet.viz._figure.LOG_DECADES` decades (see
    :func:`~auvfleet.viz._figure.fitness_yscale`). Bottom panel: the swarm's diversity.

    Parameters
    ----------
    result : PlanResult or OptimizeResult
        A plan (its ``optimization`` is drawn) or an optimizer's result.
    path : str or PathLike
        The PNG to write; missing folders are created.

    Returns
    -------
    PlanFigureInfo
        What was drawn, with ``path`` set to the file written.
    """
    fig, info = convergence_figure(result)
    return finish(fig, info, path)


def plot_convergence_many(
    results: Sequence[PlanResult | OptimizeResult],
    path: str | os.PathLike,
    labels: Sequence[str] | None = None,
) -> PlanFigureInfo:
    """Overlay several runs' best-so-far fitness curves and write them as a PNG.

    One colour per algorithm; runs of the same algorithm differ by line style. The fitness
    axis follows the same log/linear rule as :func:`plot_convergence`, over all curves.

    Parameters
    ----------
    results : sequence of PlanResult or OptimizeResult
        The runs to compare (at least one).
    path : str or PathLike
        The PNG to write; missing folders are created.
    labels : sequence of str, optional
        Legend label of each run; by default the algorithm (and seed, for a plan).

    Returns
    -------
    PlanFigureInfo
        What was drawn, with ``path`` set to the file written.
    """
    fig, info = convergence_many_figure(results, labels)
    return finish(fig, info, path)


def convergence_figure(result: PlanResult | OptimizeResult) -> tuple[Figure, PlanFigureInfo]:
    """Build the convergence figure without saving it; see :func:`plot_convergence`.

    Parameters
    ----------
    result : PlanResult or OptimizeResult

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : PlanFigureInfo
        ``path`` is None.
    """
    opt, seed = _optimization_of(result)
    best, mean, diversity = _history(opt)
    it = np.arange(best.size)
    colour = algorithm_colours([opt.algorithm])[opt.algorithm]

    fig = Figure(figsize=FIGSIZE_CONVERGENCE, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=(2.2, 1.0))

    finite_mean = np.isfinite(mean)
    (line_best,) = ax1.plot(it, best, color=colour, lw=2.0, label="best so far")
    line_best.set_gid("best")
    if finite_mean.any():
        ax1.plot(
            it[finite_mean],
            mean[finite_mean],
            color=colour,
            lw=1.0,
            ls="--",
            alpha=0.8,
            marker="." if finite_mean.sum() < 60 else None,
            label="population mean"
            + ("" if finite_mean.all() else f" ({(~finite_mean).sum()} iterations without)"),
            gid="mean",
        )
    fun = float(opt.fun)
    if np.isfinite(fun):
        ax1.plot(
            [it[-1]],
            [fun],
            ls="",
            marker="D",
            ms=7,
            mfc="white",
            mec=colour,
            mew=1.6,
            label=f"final plan at full penalty: {format_fitness(fun)}",
            gid="final",
            clip_on=False,
            zorder=5,
        )
    yscale = fitness_yscale(best, mean[finite_mean], [fun])
    ax1.set_yscale(yscale)

    stop = int(getattr(opt, "stop_iteration", opt.nit))
    marked = None
    if stop < int(opt.nit):
        marked = stop
        for ax in (ax1, ax2):
            ax.axvline(stop, color="0.35", ls=":", lw=1.2, gid="stop")
        ax1.plot([], [], color="0.35", ls=":", lw=1.2, label=f"convergence test fired (it. {stop})")

    (line_div,) = ax2.plot(it, diversity, color=colour, lw=1.5)
    line_div.set_gid("diversity")
    ax1.set_ylabel("fitness" + (" (log scale)" if yscale == "log" else ""))
    ax1.set_title("fitness (lower is better)", fontsize=10)
    ax1.legend(fontsize=8.5, loc="best")
    ax1.grid(True, which="major", alpha=0.3)
    ax2.set_ylabel("diversity")
    ax2.set_xlabel("iteration")
    ax2.set_title("diversity: mean distance to the centroid, box-normalised", fontsize=10)
    ax2.grid(True, alpha=0.3)
    ax2.set_xlim(0, max(int(it[-1]), 1))
    ax2.set_ylim(bottom=0.0)

    title = _convergence_title(opt, seed)
    fig.suptitle(title, fontsize=11.5)
    info = PlanFigureInfo(
        n_panels=2,
        panel_titles=(ax1.get_title(), ax2.get_title()),
        title=title,
        yscale=yscale,
        curve_labels=("best so far",),
        curve_colours=(colour,),
        n_points=(len(line_best.get_xdata()),),
        stop_iteration=marked,
    )
    return fig, info


def convergence_many_figure(
    results: Sequence[PlanResult | OptimizeResult], labels: Sequence[str] | None = None
) -> tuple[Figure, PlanFigureInfo]:
    """Build the overlay of several runs' best curves; see :func:`plot_convergence_many`.

    Parameters
    ----------
    results : sequence of PlanResult or OptimizeResult
    labels : sequence of str, optional

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : PlanFigureInfo
        ``path`` is None.

    Raises
    ------
    ValueError
        With no results, or with as many labels as results.
    """
    runs = [_optimization_of(r) for r in results]
    if not runs:
        raise ValueError("plot_convergence_many: no results to draw")
    if labels is not None and len(labels) != len(runs):
        raise ValueError(f"plot_convergence_many: {len(runs)} results but {len(labels)} labels")
    algorithms = [opt.algorithm for opt, _ in runs]
    colours = algorithm_colours(algorithms)

    fig = Figure(figsize=(FIGSIZE_CONVERGENCE[0], 5.5), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    seen: dict[str, int] = {}
    curve_labels, curve_colours, n_points, bests = [], [], [], []
    for k, (opt, seed) in enumerate(runs):
        best = _history(opt)[0]
        bests.append(best)
        n_same = seen.get(opt.algorithm, 0)
        seen[opt.algorithm] = n_same + 1
        if labels is not None:
            label = str(labels[k])
        else:
            label = opt.algorithm + (f" (seed {seed})" if seed is not None else "")
        label_full = f"{label}: {format_fitness(float(best[-1]))}, {int(opt.nfev)} evals"
        col = colours[opt.algorithm]
        (line,) = ax.plot(
            np.arange(best.size),
            best,
            color=col,
            lw=1.8,
            ls=_LINESTYLES[n_same % len(_LINESTYLES)],
            label=label_full,
        )
        line.set_gid(f"best:{k}")
        curve_labels.append(label)
        curve_colours.append(col)
        n_points.append(best.size)
    yscale = fitness_yscale(*bests)
    ax.set_yscale(yscale)
    ax.set_xlabel("iteration")
    ax.set_ylabel("best-so-far fitness" + (" (log scale)" if yscale == "log" else ""))
    ax.set_xlim(0, max(max(n_points) - 1, 1))
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=8.5, loc="best")
    names = ", ".join(dict.fromkeys(algorithms))
    title = f"Best-so-far fitness of {len(runs)} run{'s' * (len(runs) != 1)} ({names})"
    fig.suptitle(title, fontsize=11.5)
    info = PlanFigureInfo(
        n_panels=1,
        panel_titles=(ax.get_title(),),
        title=title,
        yscale=yscale,
        curve_labels=tuple(curve_labels),
        curve_colours=tuple(curve_colours),
        n_points=tuple(n_points),
    )
    return fig, info


# --- helpers ------------------------------------------------------------------------------


def _optimization_of(result: PlanResult | OptimizeResult) -> tuple[OptimizeResult, int | None]:
    """The optimizer's result and the seed (None when unknown) of a plan or a run."""
    if isinstance(result, PlanResult) or hasattr(result, "optimization"):
        return result.optimization, int(result.seed)
    return result, None


def _history(opt: OptimizeResult) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Best, mean and diversity per iteration as float arrays of one length.

    Infinite values (no finite fitness yet) become NaN so they are not drawn.
    """
    hist = opt.history
    best = np.asarray(hist["best"], dtype=np.float64).ravel()
    n = best.size
    mean = np.asarray(hist.get("mean", np.full(n, np.nan)), dtype=np.float64).ravel()
    div = np.asarray(hist.get("diversity", np.full(n, np.nan)), dtype=np.float64).ravel()
    if mean.size != n or div.size != n:
        raise ValueError(
            f"optimization history: best, mean and diversity differ in length "
            f"({n}, {mean.size}, {div.size})"
        )
    best, mean, div = (np.where(np.isfinite(a), a, np.nan) for a in (best, mean, div))
    return best, mean, div


def _convergence_title(opt: OptimizeResult, seed: int | None) -> str:
    """Title of a convergence figure: algorithm, seed, budget, evaluations, time."""
    params = getattr(opt, "params", {}) or {}
    budget = ", ".join(f"{k} {params[k]}" for k in ("particles", "iterations") if k in params)
    return (
        f"Convergence of {opt.algorithm}"
        + (f" (seed {seed})" if seed is not None else "")
        + (f", {budget}" if budget else "")
        + f": {int(opt.nfev)} evaluations in {float(opt.elapsed_s):.2f} s"
    )
