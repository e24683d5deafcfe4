"""Figures of a plan: the paths from above and in 3-D.

Two figures show one :class:`~auvfleet.planning.plan.PlanResult`:

- :func:`plot_plan_top` (``plan_top.png``): a top view over the depth contours with the
  solids and their threat bands, every AUV's path, knots and time ticks, and every
  violation the validator found;
- :func:`plot_plan_3d` (``plan_3d.png``): the seabed, the solids and the paths in 3-D.

The optimizer's convergence is drawn by :mod:`auvfleet.viz.convergence_figures`, which
reports in the same :class:`PlanFigureInfo`. The scene is drawn by
:mod:`auvfleet.viz._scene` (depth contours, solids, AUV starts and goals, moving
obstacles), its labels placed by :mod:`auvfleet.viz._labels`, and the figures follow the
conventions of :mod:`auvfleet.viz._figure`: a private :class:`~matplotlib.figure.Figure`
with its own :class:`~matplotlib.backends.backend_agg.FigureCanvasAgg` (never pyplot),
cmocean ``deep`` for depth, PNGs written to a temporary name and moved over the target
with :func:`os.replace`. An AUV has the same colour in every figure, the environment
figure included: the colour of its index in the scenario's ``auvs`` list.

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
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from auvfleet.environment.environment import Environment
from auvfleet.planning.plan import PlannedPath, PlanResult
from auvfleet.scenario.load import LoadedScenario
from auvfleet.scenario.model import Scenario
from auvfleet.viz._figure import (
    DPI,
    PATH_HALO,
    VIOLATION_COLOUR,
    auv_colours,
    beside,
    count_gid,
    depth_colourbar,
    draw_titles,
    finish,
    fleet_colours,
    format_fitness,
    legend_below,
    scenario_of,
)
from auvfleet.viz._labels import (
    MARKER_OFFSETS,
    Label,
    LabelPlacer,
    labels_once,
    place_labels_2d,
    place_labels_3d,
)
from auvfleet.viz._scene import (
    COLOURBAR_3D,
    depth_scale,
    draw_3d,
    draw_threat_bands,
    draw_top_view,
    eye_of,
    hidden_from,
    plot_3d_track,
    scene_legend_handles,
    widen_to_show,
)

__all__ = [
    "PlanFigureInfo",
    "plan_3d_figure",
    "plan_top_figure",
    "plot_plan_3d",
    "plot_plan_top",
]

#: Figure sizes [in] (the resolution is :data:`~auvfleet.viz._figure.DPI`).
FIGSIZE_PLAN_TOP = (10.5, 10.6)
FIGSIZE_PLAN_3D = (12.5, 9.5)

#: Interval of the time ticks along the paths [s]; every ``TIME_TICK_MAJOR``-th is larger.
TIME_TICK = 20.0
TIME_TICK_MAJOR = 5

# Short labels of the validator's violation kinds (auvfleet.validation.KINDS).
_KIND_LABELS = {
    "below_seabed": "below seabed",
    "inside_solid": "in solid",
    "outside_domain": "out of domain",
    "current_infeasible": "against current",
    "separation": "separation",
}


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
    return finish(fig, info, path)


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
    return finish(fig, info, path)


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
    scenario = scenario_of(scenario)
    norm, cmap = depth_scale(env)
    fig = Figure(figsize=FIGSIZE_PLAN_TOP, dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.085, 0.145, 0.79, 0.75))

    mappable, labels, blockers = draw_top_view(ax, env, scenario, norm, cmap)
    draw_threat_bands(ax, env, float(scenario.safety.delta_min))

    colours = fleet_colours([p.auv for p in result.paths], auv_colours(scenario))
    n_ticks = []
    for p, col in zip(result.paths, colours, strict=True):
        pts = np.asarray(p.points, dtype=np.float64)
        (line,) = ax.plot(pts[:, 0], pts[:, 1], color=col, lw=2.0, zorder=8, path_effects=PATH_HALO)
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
    tracks = [np.asarray(p.points, dtype=np.float64)[:, :2] for p in result.paths]
    widen_to_show(ax, env, [*tracks, [v.position[:2] for v in result.violations]])

    depth_colourbar(fig, mappable, beside(ax, 0.015, 0.018))
    handles = _plan_legend_handles(env, scenario, result, colours, top_view=True)
    legend_below(fig, handles, ncol=4, fontsize=8.5)
    title, verdict = _titles(result)
    ax.set_title("top view (seabed coloured by depth)", fontsize=10)
    draw_titles(fig, title, verdict, result.feasible, y=0.975)

    placer = LabelPlacer(fig)
    place_labels_2d(placer, ax, labels, blockers)
    for lab in vio_labels:
        ann = placer.place(ax, lab, lab.anchor, MARKER_OFFSETS)
        ann.set(color=VIOLATION_COLOUR, fontweight="bold", gid="violation-label")

    info = PlanFigureInfo(
        n_panels=1,
        panel_titles=(ax.get_title(),),
        title=title,
        verdict=verdict,
        feasible=bool(result.feasible),
        auv_names=tuple(p.auv for p in result.paths),
        auv_colours=tuple(colours),
        n_path_lines=count_gid(ax, "path:"),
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
    scenario = scenario_of(scenario)
    norm, cmap = depth_scale(env)
    fig = Figure(figsize=FIGSIZE_PLAN_3D, dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.08, 0.86, 0.86), projection="3d", computed_zorder=False)

    labels = draw_3d(ax, env, scenario, norm, cmap, zoom=1.12)
    colours = fleet_colours([p.auv for p in result.paths], auv_colours(scenario))
    eye = eye_of(ax)
    for p, col in zip(result.paths, colours, strict=True):
        pts = np.asarray(p.points, dtype=np.float64)
        plot_3d_track(ax, env, pts, eye, col, f"path:{p.auv}", f"path-hidden:{p.auv}")
        knots = np.asarray(p.knots, dtype=np.float64).reshape(-1, 3)
        knot_hidden = hidden_from(env, knots, eye)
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

    depth_colourbar(fig, ScalarMappable(norm=norm, cmap=cmap), COLOURBAR_3D)
    handles = _plan_legend_handles(env, scenario, result, colours, top_view=False)
    legend_below(fig, handles, ncol=5, fontsize=8.5)
    title, verdict = _titles(result)
    draw_titles(fig, title, verdict, result.feasible, y=0.97)

    placer = LabelPlacer(fig)
    place_labels_3d(placer, ax, env, scenario, labels)

    info = PlanFigureInfo(
        n_panels=1,
        panel_titles=(ax.get_title(),),
        title=title,
        verdict=verdict,
        feasible=bool(result.feasible),
        auv_names=tuple(p.auv for p in result.paths),
        auv_colours=tuple(colours),
        n_path_lines=count_gid(ax, "path:"),
        n_violation_markers=n_vio,
        violation_labels=tuple(_violation_label(v) for v in result.violations),
    )
    return fig, info


# --- helpers ------------------------------------------------------------------------------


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


def _draw_violations_2d(ax: Axes, result: PlanResult) -> tuple[list[Line2D], list[Label]]:
    """A red ✕ at every violation's worst sample, and the labels still to be placed: one per
    distinct text, at its first violation, with the count when it names several ("below
    seabed (3)" once, not three labels printed over each other)."""
    marks = []
    for v in result.violations:
        x, y = float(v.position[0]), float(v.position[1])
        (mark,) = ax.plot(
            x, y, ls="", marker="X", ms=10, mfc=VIOLATION_COLOUR, mec="white", mew=1.0
        )
        mark.set(zorder=11, gid="violation", clip_on=False)
        marks.append(mark)
    texts = [_violation_label(v) for v in result.violations]
    return marks, labels_once(texts, [v.position for v in result.violations])


def _plan_legend_handles(
    env: Environment,
    scenario: Scenario,
    result: PlanResult,
    colours: Sequence[str],
    *,
    top_view: bool,
) -> list[Artist]:
    """Legend entries: the environment figure's symbols, then the plan's."""
    handles = scene_legend_handles(env, scenario, top_view=top_view, auv_patches=False)
    arrivals = result.metrics.get("arrival_times", [])
    for i, (p, col) in enumerate(zip(result.paths, colours, strict=True)):
        label = f"{p.auv} path"
        if i < len(arrivals) and np.isfinite(arrivals[i]):
            label += f" (arrives {arrivals[i]:.0f} s)"
        handles.append(Line2D([], [], color=col, lw=2.0, path_effects=PATH_HALO, label=label))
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
        f"total fitness {format_fitness(float(m.get('total_fitness', np.nan)))}"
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
