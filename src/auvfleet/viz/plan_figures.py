"""Figures of a plan: the paths from above and in 3-D, and the optimizer's convergence.

Three figures show one :class:`~auvfleet.planning.plan.PlanResult`:

- :func:`plot_plan_top` (``plan_top.png``): a top view over the depth contours with the
  solids and their threat bands, every AUV's path, knots and time ticks, and every
  violation the validator found;
- :func:`plot_plan_3d` (``plan_3d.png``): the seabed, the solids and the paths in 3-D;
- :func:`plot_convergence` (``convergence.png``): best-so-far and mean fitness per
  iteration and the population's diversity; :func:`plot_convergence_many` overlays the
  best curves of several runs to compare algorithms.

The conventions are those of :mod:`auvfleet.viz.environment_figures`, whose drawing
helpers (depth contours, solids, AUV starts and goals, moving obstacles, label placement,
atomic saving) are reused here: a private :class:`~matplotlib.figure.Figure` with its own
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg` (never pyplot), cmocean ``deep``
for depth, PNGs written to a temporary name and moved over the target with
:func:`os.replace`. An AUV has the same colour in every figure, the environment figure
included: the colour of its index in the scenario's ``auvs`` list.

Frame and units follow docs/model.md ("Conventions"): ENU, z up, metres; z = z_min is
the deepest level and z = z_max the sea surface, so depth = z_max − z.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyBboxPatch, Patch
from mpl_toolkits.mplot3d import Axes3D

from auvfleet.environment.environment import Environment
from auvfleet.environment.obstacles import CylinderSolid
from auvfleet.planning.optimizers import OptimizeResult
from auvfleet.planning.plan import PlannedPath, PlanResult
from auvfleet.scenario.load import LoadedScenario
from auvfleet.scenario.model import Scenario
from auvfleet.viz.environment_figures import (
    _AUV_COLOURS,
    _MARKER_OFFSETS,
    DPI,
    _beside,
    _depth_colourbar,
    _draw_3d,
    _draw_top_view,
    _finish,
    _Label,
    _LabelPlacer,
    _legend_below,
    _legend_handles,
    _place_labels_2d,
    _place_labels_3d,
    cmocean,
)

__all__ = [
    "PlanFigureInfo",
    "auv_colours",
    "convergence_figure",
    "convergence_many_figure",
    "fitness_yscale",
    "plan_3d_figure",
    "plan_top_figure",
    "plot_convergence",
    "plot_convergence_many",
    "plot_plan_3d",
    "plot_plan_top",
]

#: Figure sizes [in] (the resolution is the environment figures' ``DPI``).
FIGSIZE_PLAN_TOP = (10.5, 10.6)
FIGSIZE_PLAN_3D = (12.5, 9.5)
FIGSIZE_CONVERGENCE = (9.5, 7.5)
#: Where the 3-D views put their depth colour bar (figure coordinates).
COLOURBAR_3D = (0.87, 0.22, 0.018, 0.6)

#: Interval of the time ticks along the paths [s]; every ``TIME_TICK_MAJOR``-th is larger.
TIME_TICK = 20.0
TIME_TICK_MAJOR = 5

#: A fitness curve drawn on a log axis when its values span more than this many decades.
LOG_DECADES = 2.0

#: Colour of the violation markers and of the INFEASIBLE verdict; of the FEASIBLE verdict.
VIOLATION_COLOUR = "#ff0000"
FEASIBLE_COLOUR = "#1a7f37"

# Short labels of the validator's violation kinds (auvfleet.validation.KINDS).
_KIND_LABELS = {
    "below_seabed": "below seabed",
    "inside_solid": "in solid",
    "outside_domain": "out of domain",
    "current_infeasible": "against current",
    "separation": "separation",
}

# One colour per algorithm of the registry; others take the remaining tab10 colours.
_ALGORITHM_COLOURS = {
    "imopso": "#d62728",
    "pso": "#1f77b4",
    "ga": "#2ca02c",
    "gwo": "#ff7f0e",
    "woa": "#9467bd",
    "boa": "#8c564b",
}
_SPARE_COLOURS = ("#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#000000")
_LINESTYLES = ("-", "--", ":", "-.")

# A dark outline under the paths so the light AUV colours read on light (shallow) depths.
_PATH_HALO = [patheffects.Stroke(linewidth=4.2, foreground="0.1"), patheffects.Normal()]
_TEXT_HALO = [patheffects.withStroke(linewidth=2.5, foreground="white", alpha=0.85)]


@dataclass(frozen=True)
class PlanFigureInfo:
    """What a plan or convergence figure shows, for callers and tests to check.

    Attributes
    ----------
    n_panels : int
        Data panels drawn (colour bars not counted).
    panel_titles : tuple of str
        Title of every data panel, in drawing order.
    title : str
        The figure's title (first line).
    verdict : str
        The validator's verdict line (plan figures; empty for convergence figures).
    feasible : bool or None
        The plan's verdict (None for convergence figures).
    auv_names : tuple of str
        AUVs whose paths are drawn, in drawing order.
    auv_colours : tuple of str
        Colour (hex) of each AUV's path, aligned with ``auv_names``.
    n_path_lines : int
        Path lines drawn (one per AUV).
    n_violation_markers : int
        Red violation markers drawn (one per violation).
    violation_labels : tuple of str
        The violation labels: in the top view one per distinct text, with the count of
        the markers it names when more than one; in the 3-D view the short label of every
        violation marker.
    time_tick : float
        Interval of the time ticks along the paths [s] (0 when none are drawn).
    n_time_ticks : tuple of int
        Time ticks drawn along each path, aligned with ``auv_names``.
    yscale : str
        Scale of the fitness axis, ``"log"`` or ``"linear"`` (convergence figures).
    curve_labels : tuple of str
        Legend label of every best-fitness curve (convergence figures).
    curve_colours : tuple of str
        Colour (hex) of every best-fitness curve, aligned with ``curve_labels``.
    n_points : tuple of int
        Iterations (points) of every best-fitness curve, aligned with ``curve_labels``.
    stop_iteration : int or None
        Iteration marked as where the convergence test fired; None when not marked.
    path : Path or None
        The PNG written, if any.
    """

    n_panels: int
    panel_titles: tuple[str, ...]
    title: str
    verdict: str = ""
    feasible: bool | None = None
    auv_names: tuple[str, ...] = ()
    auv_colours: tuple[str, ...] = ()
    n_path_lines: int = 0
    n_violation_markers: int = 0
    violation_labels: tuple[str, ...] = ()
    time_tick: float = 0.0
    n_time_ticks: tuple[int, ...] = ()
    yscale: str = ""
    curve_labels: tuple[str, ...] = ()
    curve_colours: tuple[str, ...] = ()
    n_points: tuple[int, ...] = ()
    stop_iteration: int | None = None
    path: Path | None = None


# --- public API -------------------------------------------------------------------------


def plot_plan_top(
    env: Environment,
    scenario: Scenario | LoadedScenario,
    result: PlanResult,
    path: str | os.PathLike,
) -> PlanFigureInfo:
    """Draw a plan from above and write it as a PNG (``plan_top.png``).

    Filled depth contours; the solids' footprints (cylinders as circles, cuboids as
    rectangles) with their threat band of width δ_min (``scenario.safety.delta_min``) as a
    dashed outline; the seamount tops and moving obstacles' waypoint cycles; every AUV's
    path in its colour with its knots, its start ○ and goal ★ and a dot every
    :data:`TIME_TICK` seconds (a larger one every ``TIME_TICK_MAJOR``-th), so positions at
    equal times can be compared; every violation as a red ✕ with a short label of its kind.
    The title gives the algorithm, the seed, the verdict (INFEASIBLE in red), the path
    length and the total fitness.

    Parameters
    ----------
    env : Environment
        The resolved scene the plan was made in.
    scenario : Scenario or LoadedScenario
        The scenario ``env`` was built from (AUVs, safety, seamounts).
    result : PlanResult
        The plan, from :func:`auvfleet.planning.plan.plan_fleet`.
    path : str or PathLike
        The PNG to write; missing folders are created.

    Returns
    -------
    PlanFigureInfo
        What was drawn, with ``path`` set to the file written.
    """
    fig, info = plan_top_figure(env, scenario, result)
    return _finish(fig, info, path)


def plot_plan_3d(
    env: Environment,
    scenario: Scenario | LoadedScenario,
    result: PlanResult,
    path: str | os.PathLike,
) -> PlanFigureInfo:
    """Draw a plan in 3-D and write it as a PNG (``plan_3d.png``).

    The decimated seabed coloured by depth, the solids as bodies from the seabed to their
    tops, every AUV's path in its colour (dotted where the seabed or a solid hides it from
    the viewer, matplotlib having no depth test between lines and surfaces) with its
    knots, start and goal, and every violation as a red ✕.

    Parameters
    ----------
    env : Environment
        The resolved scene the plan was made in.
    scenario : Scenario or LoadedScenario
        The scenario ``env`` was built from.
    result : PlanResult
        The plan.
    path : str or PathLike
        The PNG to write; missing folders are created.

    Returns
    -------
    PlanFigureInfo
        What was drawn, with ``path`` set to the file written.
    """
    fig, info = plan_3d_figure(env, scenario, result)
    return _finish(fig, info, path)


def plot_convergence(
    result: PlanResult | OptimizeResult, path: str | os.PathLike
) -> PlanFigureInfo:
    """Draw an optimizer run's convergence and write it as a PNG (``convergence.png``).

    Top panel: best-so-far and population-mean fitness per iteration 0 … nit (iterations
    whose mean is NaN — no finite fitness in the population — are left out), the final
    plan's fitness re-evaluated at the full penalty, and the iteration at which the
    convergence test fired when that is before the last. The fitness axis is logarithmic
    when the values span more than :data:`LOG_DECADES` decades (see
    :func:`fitness_yscale`). Bottom panel: the swarm's diversity.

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
    return _finish(fig, info, path)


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
    return _finish(fig, info, path)


def auv_colours(scenario: Scenario | LoadedScenario) -> dict[str, str]:
    """The colour of every AUV of ``scenario`` in all auvfleet figures, by name.

    Parameters
    ----------
    scenario : Scenario or LoadedScenario

    Returns
    -------
    dict of str to str
        AUV name → hex colour, in the order of ``scenario.auvs``.
    """
    scenario = _scenario_of(scenario)
    return {a.name: _AUV_COLOURS[i % len(_AUV_COLOURS)] for i, a in enumerate(scenario.auvs)}


def fitness_yscale(*curves: Sequence[float]) -> str:
    """The scale of a fitness axis: ``"log"`` when the curves span > :data:`LOG_DECADES`.

    Non-finite values (NaN means, infinite bests) are ignored; any finite value ≤ 0 makes
    the axis linear (a log axis cannot show it).

    Parameters
    ----------
    *curves : sequence of float
        The values to be drawn on the axis.

    Returns
    -------
    str
        ``"log"`` or ``"linear"``.
    """
    values = np.concatenate([np.asarray(c, dtype=np.float64).ravel() for c in curves] or [[]])
    values = values[np.isfinite(values)]
    if values.size == 0 or values.min() <= 0.0:
        return "linear"
    return "log" if np.log10(values.max() / values.min()) > LOG_DECADES else "linear"


def plan_top_figure(
    env: Environment, scenario: Scenario | LoadedScenario, result: PlanResult
) -> tuple[Figure, PlanFigureInfo]:
    """Build the top view of a plan without saving it; see :func:`plot_plan_top`.

    Parameters
    ----------
    env : Environment
    scenario : Scenario or LoadedScenario
    result : PlanResult

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : PlanFigureInfo
        ``path`` is None.
    """
    scenario = _scenario_of(scenario)
    norm, cmap = _depth_scale(env)
    fig = Figure(figsize=FIGSIZE_PLAN_TOP, dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.085, 0.145, 0.79, 0.75))

    mappable, labels, blockers = _draw_top_view(ax, env, scenario, norm, cmap)
    _draw_threat_bands(ax, env, float(scenario.safety.delta_min))

    colours = _path_colours(scenario, result)
    n_ticks = []
    for p, col in zip(result.paths, colours, strict=True):
        pts = np.asarray(p.points, dtype=np.float64)
        (line,) = ax.plot(
            pts[:, 0], pts[:, 1], color=col, lw=2.0, zorder=8, path_effects=_PATH_HALO
        )
        line.set_gid(f"path:{p.auv}")
        knots = np.asarray(p.knots, dtype=np.float64).reshape(-1, 3)
        (kmark,) = ax.plot(
            knots[:, 0], knots[:, 1], ls="", marker="s", ms=4.5, mfc=col, mec="k", mew=0.7
        )
        kmark.set(zorder=8.5, gid=f"knots:{p.auv}")
        ticks, major = _time_ticks(p)
        n_ticks.append(len(ticks))
        if len(ticks):
            (tick,) = ax.plot(ticks[:, 0], ticks[:, 1], ls="", marker="o", ms=3.2)
            tick.set(mfc="k", mec=col, mew=0.8, zorder=8.6, gid=f"ticks:{p.auv}")
            big = ticks[major]
            (tmark,) = ax.plot(big[:, 0], big[:, 1], ls="", marker="o", ms=6.0)
            tmark.set(mfc=col, mec="k", mew=0.9, zorder=8.7, gid=f"ticks-major:{p.auv}")
            blockers.append(tmark)
        blockers += [line, kmark]

    vio_marks, vio_labels = _draw_violations_2d(ax, result)
    blockers += vio_marks
    _show_outside(ax, env, result)

    _depth_colourbar(fig, mappable, _beside(ax, 0.015, 0.018))
    handles = _plan_legend_handles(env, scenario, result, colours, top_view=True)
    _legend_below(fig, handles, ncol=4, fontsize=8.5)
    title, verdict = _titles(result)
    ax.set_title("top view (seabed coloured by depth)", fontsize=10)
    _draw_titles(fig, title, verdict, result.feasible, y=0.975)

    placer = _LabelPlacer(fig)
    _place_labels_2d(placer, ax, labels, blockers)
    for lab in vio_labels:
        ann = placer.place(ax, lab, lab.anchor, _MARKER_OFFSETS)
        ann.set(color=VIOLATION_COLOUR, fontweight="bold", gid="violation-label")

    info = PlanFigureInfo(
        n_panels=1,
        panel_titles=(ax.get_title(),),
        title=title,
        verdict=verdict,
        feasible=bool(result.feasible),
        auv_names=tuple(p.auv for p in result.paths),
        auv_colours=tuple(colours),
        n_path_lines=_count_gid(ax, "path:"),
        n_violation_markers=len(vio_marks),
        violation_labels=tuple(lab.text for lab in vio_labels),
        time_tick=TIME_TICK,
        n_time_ticks=tuple(n_ticks),
    )
    return fig, info


def plan_3d_figure(
    env: Environment, scenario: Scenario | LoadedScenario, result: PlanResult
) -> tuple[Figure, PlanFigureInfo]:
    """Build the 3-D view of a plan without saving it; see :func:`plot_plan_3d`.

    Parameters
    ----------
    env : Environment
    scenario : Scenario or LoadedScenario
    result : PlanResult

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : PlanFigureInfo
        ``path`` is None.
    """
    scenario = _scenario_of(scenario)
    norm, cmap = _depth_scale(env)
    fig = Figure(figsize=FIGSIZE_PLAN_3D, dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.08, 0.86, 0.86), projection="3d", computed_zorder=False)

    labels = _draw_3d(ax, env, scenario, norm, cmap)
    (x0, x1), (y0, y1), _ = env.bounds
    ax.set_box_aspect((x1 - x0, y1 - y0, 1.4 * float(np.ptp(env.bounds[2]))), zoom=1.12)
    colours = _path_colours(scenario, result)
    eye = _eye(ax)
    for p, col in zip(result.paths, colours, strict=True):
        pts = np.asarray(p.points, dtype=np.float64)
        _plot_3d_track(ax, env, pts, eye, col, f"path:{p.auv}", f"path-hidden:{p.auv}")
        knots = np.asarray(p.knots, dtype=np.float64).reshape(-1, 3)
        knot_hidden = _hidden(env, knots, eye)
        for mask, alpha in ((~knot_hidden, 1.0), (knot_hidden, 0.35)):
            if mask.any():
                ax.scatter(
                    *knots[mask].T,
                    marker="s",
                    s=14,
                    c=col,
                    edgecolors="k",
                    linewidths=0.6,
                    alpha=alpha,
                    depthshade=False,
                    zorder=8.7,
                ).set_gid(f"knots:{p.auv}")

    n_vio = 0
    if result.violations:
        pos = np.array([v.position for v in result.violations], dtype=np.float64)
        marks = ax.scatter(
            *pos.T,
            marker="X",
            s=110,
            c=VIOLATION_COLOUR,
            edgecolors="white",
            linewidths=0.9,
            depthshade=False,
            zorder=12,
        )
        marks.set_gid("violation")
        n_vio = len(pos)

    _depth_colourbar(fig, ScalarMappable(norm=norm, cmap=cmap), COLOURBAR_3D)
    handles = _plan_legend_handles(env, scenario, result, colours, top_view=False)
    _legend_below(fig, handles, ncol=5, fontsize=8.5)
    title, verdict = _titles(result)
    _draw_titles(fig, title, verdict, result.feasible, y=0.97)

    placer = _LabelPlacer(fig)
    _place_labels_3d(placer, ax, env, scenario, labels)

    info = PlanFigureInfo(
        n_panels=1,
        panel_titles=(ax.get_title(),),
        title=title,
        verdict=verdict,
        feasible=bool(result.feasible),
        auv_names=tuple(p.auv for p in result.paths),
        auv_colours=tuple(colours),
        n_path_lines=_count_gid(ax, "path:"),
        n_violation_markers=n_vio,
        violation_labels=tuple(_violation_label(v) for v in result.violations),
    )
    return fig, info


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
    colour = _algorithm_colours([opt.algorithm])[opt.algorithm]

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
            label=f"final plan at full penalty: {_fmt_fitness(fun)}",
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
    colours = _algorithm_colours(algorithms)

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
        label_full = f"{label}: {_fmt_fitness(float(best[-1]))}, {int(opt.nfev)} evals"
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


# --- plan drawing helpers -------------------------------------------------------------------


def _scenario_of(scenario: Scenario | LoadedScenario) -> Scenario:
    """The :class:`Scenario` of a scenario or a loaded scenario."""
    return scenario.scenario if isinstance(scenario, LoadedScenario) else scenario


def _depth_scale(env: Environment) -> tuple[Normalize, Any]:
    """The depth colour scale of the environment figure: whole metres, cmocean ``deep``."""
    depth = float(env.bounds[2, 1]) - env.terrain.heights
    norm = Normalize(float(np.floor(depth.min())), float(np.ceil(depth.max())))
    return norm, cmocean.cm.deep


def _path_colours(scenario: Scenario, result: PlanResult) -> list[str]:
    """Each path's colour: its AUV's colour in the scenario, else by its index."""
    by_name = auv_colours(scenario)
    return [
        by_name.get(p.auv, _AUV_COLOURS[i % len(_AUV_COLOURS)]) for i, p in enumerate(result.paths)
    ]


def _draw_threat_bands(ax: Axes, env: Environment, delta: float) -> None:
    """Dashed outlines at distance ``delta`` [m] around every solid's footprint.

    Around a rectangle the outline is the rectangle grown by ``delta`` with quarter circles
    of radius ``delta`` at its corners: the exact offset curve.
    """
    style = dict(fill=False, ec="0.95", ls=(0, (4, 2.5)), lw=1.1, zorder=4.5)
    halo = [patheffects.withStroke(linewidth=2.4, foreground="0.2", alpha=0.6)]
    for solid in env.obstacles.cylinders + env.obstacles.cuboids:
        if isinstance(solid, CylinderSolid):
            band = Circle(solid.center, solid.radius + delta, **style)
        else:
            band = FancyBboxPatch(
                solid.corner,
                *solid.size,
                boxstyle=f"round,pad={delta},rounding_size={delta}",
                mutation_aspect=1.0,
                **style,
            )
        band.set(path_effects=halo, gid="threat-band")
        ax.add_patch(band)


def _time_ticks(p: PlannedPath) -> tuple[np.ndarray, np.ndarray]:
    """Positions (n, 3) on a path every :data:`TIME_TICK` s, and which of them are major.

    Only the finite, non-decreasing part of the path's timing is used (a segment the
    current makes infeasible has no time).
    """
    t = np.asarray(p.t, dtype=np.float64)
    pts = np.asarray(p.points, dtype=np.float64)
    ok = np.isfinite(t)
    if not ok.all():
        ok[np.argmin(ok) :] = False
    t, pts = t[ok], pts[ok]
    if t.size < 2 or t[-1] <= TIME_TICK:
        return np.empty((0, 3)), np.zeros(0, dtype=bool)
    t = np.maximum.accumulate(t)
    times = np.arange(TIME_TICK, t[-1], TIME_TICK)
    ticks = np.column_stack([np.interp(times, t, pts[:, c]) for c in range(3)])
    index = np.rint(times / TIME_TICK).astype(int)
    return ticks, index % TIME_TICK_MAJOR == 0


def _violation_label(v: Any) -> str:
    """Short label of a violation: its kind, with the solid or the other AUV named."""
    text = _KIND_LABELS.get(v.kind, v.kind.replace("_", " "))
    if v.kind == "inside_solid":
        match = re.search(r"'([^']+)'", str(v.detail))
        if match:
            text = f"in {match.group(1)}"
    elif v.kind == "separation" and v.other:
        text = f"separation {v.auv}/{v.other}"
    return text


def _draw_violations_2d(ax: Axes, result: PlanResult) -> tuple[list[Line2D], list[_Label]]:
    """A red ✕ at every violation's worst sample, and the labels still to be placed: one per
    distinct text, at its first violation, with the count when it names several ("below
    seabed (3)" once, not three labels printed over each other)."""
    from auvfleet.viz._top_view_layout import count_labels

    marks = []
    for v in result.violations:
        x, y = float(v.position[0]), float(v.position[1])
        (mark,) = ax.plot(
            x, y, ls="", marker="X", ms=10, mfc=VIOLATION_COLOUR, mec="white", mew=1.0
        )
        mark.set(zorder=11, gid="violation", clip_on=False)
        marks.append(mark)
    labels = []
    texts = [_violation_label(v) for v in result.violations]
    for text, count, k in count_labels(texts):
        x, y = (float(c) for c in result.violations[k].position[:2])
        shown = text if count == 1 else f"{text} ({count})"
        labels.append(_Label(shown, (x, y), "marker", None, 7.5))
    return marks, labels


def _show_outside(ax: Axes, env: Environment, result: PlanResult) -> None:
    """Widen the top view's limits (set to the domain) to show paths that leave the domain."""
    pts = [np.asarray(p.points, dtype=np.float64)[:, :2] for p in result.paths]
    pts += [np.array([v.position[:2] for v in result.violations], dtype=np.float64)]
    xy = np.vstack([p for p in pts if p.size]) if any(p.size for p in pts) else np.empty((0, 2))
    (x0, x1), (y0, y1), _ = env.bounds
    if xy.size == 0:
        return
    lo = np.minimum(xy.min(axis=0), (x0, y0))
    hi = np.maximum(xy.max(axis=0), (x1, y1))
    if np.all(lo >= (x0, y0)) and np.all(hi <= (x1, y1)):
        return
    pad = 0.01 * max(x1 - x0, y1 - y0)
    ax.set_xlim(lo[0] - pad * (lo[0] < x0), hi[0] + pad * (hi[0] > x1))
    ax.set_ylim(lo[1] - pad * (lo[1] < y0), hi[1] + pad * (hi[1] > y1))


def _plot_3d_track(
    ax: Axes3D,
    env: Environment,
    pts: np.ndarray,
    eye: np.ndarray,
    col: str,
    gid: str,
    gid_hidden: str,
) -> None:
    """A path or track in 3-D, solid where it is seen and dotted where it is hidden.

    matplotlib draws a line over or under a whole surface, never partly behind it: the
    samples the seabed or a solid hides from the eye are drawn dotted instead.
    """
    hidden = _hidden(env, pts, eye)
    shown = pts.copy()
    shown[~_grow(~hidden)] = np.nan  # the two styles share the samples where they meet
    (line,) = ax.plot(*shown.T, color=col, lw=2.0, zorder=8.5, path_effects=_PATH_HALO)
    line.set_gid(gid)
    if hidden.any():
        behind = pts.copy()
        behind[~_grow(hidden)] = np.nan
        (dots,) = ax.plot(*behind.T, color=col, lw=1.5, ls=(0, (1, 1.6)), zorder=8.4)
        dots.set_gid(gid_hidden)


def _eye(ax: Axes3D) -> np.ndarray:
    """The 3-D view's eye in data coordinates: (x, y, z, 1), or (dx, dy, dz, 0) for an
    orthographic view (the direction towards the viewer).

    The eye is the centre of the projection: the point the projection matrix maps to
    x = y = w = 0, i.e. the null vector of its x, y and w rows.
    """
    m = ax.get_proj()[[0, 1, 3]]
    h = np.linalg.svd(m)[2][-1]
    if abs(h[3]) > 1e-12 * np.abs(h[:3]).max():
        return np.r_[h[:3] / h[3], 1.0]
    direction = h[:3] * np.sign(h[2] * np.sin(np.deg2rad(ax.elev)) or 1.0)
    return np.r_[direction, 0.0]


def _hidden(env: Environment, points: np.ndarray, eye: np.ndarray, step: float = 0.5) -> np.ndarray:
    """Which ``points`` (n, 3) the seabed or a static solid hides from ``eye`` (see :func:`_eye`).

    The ray from each point towards the eye is marched in steps of ``step`` [m] until it
    rises above everything that can hide it (the highest seabed or solid top) or leaves
    the domain; a point below the seabed or inside a solid is hidden at its first step.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    hidden = np.zeros(pts.shape[0], dtype=bool)
    if pts.shape[0] == 0:
        return hidden
    (x0, x1), (y0, y1), _ = env.bounds
    tops = [float(env.terrain.heights.max())]
    tops += [float(s.height) for s in env.obstacles.cylinders + env.obstacles.cuboids]
    z_cover = max(tops)
    d = eye[:3] - pts if eye[3] else np.broadcast_to(eye[:3], pts.shape)
    d = d / np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-12)
    # Distance along each ray to the top of the cover (rays that do not rise: the domain).
    reach = np.where(d[:, 2] > 1e-9, (z_cover - pts[:, 2]) / np.maximum(d[:, 2], 1e-9), np.inf)
    reach = np.minimum(reach, 2.0 * np.hypot(x1 - x0, y1 - y0))
    n_steps = int(np.ceil(max(float(reach.max()), 0.0) / step)) + 1
    s = step * np.arange(1, n_steps + 1)
    for lo in range(0, s.size, 256):
        ss = s[lo : lo + 256]
        q = pts[:, None, :] + ss[None, :, None] * d[:, None, :]
        active = (ss[None, :] <= reach[:, None] + step) & (
            (q[..., 0] >= x0) & (q[..., 0] <= x1) & (q[..., 1] >= y0) & (q[..., 1] <= y1)
        )
        under = q[..., 2] < env.terrain.height(q)
        if len(env.obstacles):
            under |= env.obstacles.clearance(q) < 0.0
        hidden |= np.any(under & active, axis=1)
    # Below the seabed or inside a solid is hidden whatever the ray does.
    hidden |= pts[:, 2] < env.terrain.height(pts)
    if len(env.obstacles):
        hidden |= env.obstacles.clearance(pts) < 0.0
    return hidden


def _grow(mask: np.ndarray) -> np.ndarray:
    """``mask`` widened by one sample on each side (so split line pieces still meet)."""
    out = mask.copy()
    out[1:] |= mask[:-1]
    out[:-1] |= mask[1:]
    return out


def _count_gid(ax: Axes, prefix: str) -> int:
    """Artists of ``ax`` whose gid starts with ``prefix``."""
    return sum(
        1
        for a in ax.get_children()
        if isinstance(a.get_gid(), str) and a.get_gid().startswith(prefix)
    )


def _plan_legend_handles(
    env: Environment,
    scenario: Scenario,
    result: PlanResult,
    colours: Sequence[str],
    *,
    top_view: bool,
) -> list[Artist]:
    """Legend entries: the environment figure's symbols, then the plan's."""
    names = {p.auv for p in result.paths} | {a.name for a in scenario.auvs}
    handles = [h for h in _legend_handles(env, scenario) if h.get_label() not in names]
    if not top_view:
        # The 3-D view shows no seamount markers and no waypoint cycles.
        handles = [
            h for h in handles if "seamount" not in h.get_label() and "cycle" not in h.get_label()
        ]
    arrivals = result.metrics.get("arrival_times", [])
    for i, (p, col) in enumerate(zip(result.paths, colours, strict=True)):
        label = f"{p.auv} path"
        if i < len(arrivals) and np.isfinite(arrivals[i]):
            label += f" (arrives {arrivals[i]:.0f} s)"
        handles.append(Line2D([], [], color=col, lw=2.0, path_effects=_PATH_HALO, label=label))
    handles.append(
        Line2D([], [], ls="", marker="s", ms=4.5, mfc="0.8", mec="k", mew=0.7, label="knot")
    )
    if top_view:
        handles += [
            Line2D(
                [],
                [],
                ls="",
                marker="o",
                ms=3.2,
                mfc="k",
                mec="0.6",
                label=f"every {TIME_TICK:g} s",
            ),
            Line2D(
                [],
                [],
                ls="",
                marker="o",
                ms=6.0,
                mfc="0.8",
                mec="k",
                label=f"every {TIME_TICK * TIME_TICK_MAJOR:g} s",
            ),
            Patch(
                fill=False,
                ec="0.3",
                ls="--",
                label=f"threat band δ_min = {scenario.safety.delta_min:g} m",
            ),
        ]
    else:
        handles.append(
            Line2D(
                [],
                [],
                color="0.3",
                lw=1.5,
                ls=(0, (1, 1.6)),
                label="path hidden by the seabed or a solid",
            )
        )
    if result.violations:  # no red symbol at all for a plan without violations
        handles.append(
            Line2D(
                [],
                [],
                ls="",
                marker="X",
                ms=10,
                mfc=VIOLATION_COLOUR,
                mec="white",
                label=f"violation ({len(result.violations)})",
            )
        )
    return handles


def _titles(result: PlanResult) -> tuple[str, str]:
    """Title line (run, length, fitness) and verdict line of a plan figure."""
    m = result.metrics
    title = (
        f"Plan of '{result.scenario}': {result.algorithm}, seed {result.seed} — "
        f"path length {float(m.get('path_length', np.nan)):.0f} m, "
        f"total fitness {_fmt_fitness(float(m.get('total_fitness', np.nan)))}"
    )
    if result.feasible:
        verdict = "FEASIBLE — no violations"
    else:
        n = len(result.violations)
        counts: dict[str, int] = {}
        for v in result.violations:
            counts[v.kind] = counts.get(v.kind, 0) + 1
        kinds = ", ".join(f"{c} {k.replace('_', ' ')}" for k, c in counts.items())
        verdict = f"INFEASIBLE — {n} violation{'s' * (n != 1)}" + (f": {kinds}" if kinds else "")
    return title, verdict


def _draw_titles(
    fig: Figure, title: str, verdict: str, feasible: bool, y: float, gap: float = 0.03
) -> None:
    """The figure's title and, ``gap`` (figure fraction) below it, the verdict in red
    (infeasible) or green."""
    fig.suptitle(title, fontsize=11.5, y=y)
    fig.text(
        0.5,
        y - gap,
        verdict,
        ha="center",
        va="top",
        fontsize=11.5,
        fontweight="bold",
        color=FEASIBLE_COLOUR if feasible else VIOLATION_COLOUR,
        gid="verdict",
    )


# --- convergence helpers -------------------------------------------------------------------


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


def _algorithm_colours(algorithms: Sequence[str]) -> dict[str, str]:
    """One colour per algorithm: fixed for the registry's, spare ones for the rest."""
    out: dict[str, str] = {}
    spare = iter(_SPARE_COLOURS * (1 + len(algorithms) // len(_SPARE_COLOURS)))
    for name in algorithms:
        if name not in out:
            out[name] = _ALGORITHM_COLOURS.get(name) or next(spare)
    return out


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


def _fmt_fitness(value: float) -> str:
    """A fitness value in 4 significant digits (scientific beyond 10⁵)."""
    if not np.isfinite(value):
        return str(value)
    return f"{value:.4g}" if abs(value) < 1e5 else f"{value:.3e}"
