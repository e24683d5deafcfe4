"""Figures of a mission: the executed tracks from above and in 3-D, and its timeline.

Three figures show one :class:`~auvfleet.mission.result.MissionResult`:

- :func:`plot_mission_top` (``mission_top.png``): a top view over the depth contours with
  the solids and their threat bands, every AUV's global path (thin, dashed) and executed
  track (solid) in its colour, the segmentation points (local goals), the moving
  obstacles' true tracks, the red balls where a track departs from its global path, the
  collisions and the starts and goals;
- :func:`plot_mission_3d` (``mission_3d.png``): the seabed, the solids, the executed
  tracks, the global paths and the obstacles' tracks in 3-D;
- :func:`plot_mission_timeline` (``mission_timeline.png``): over time, the least
  separation between AUVs, each AUV's clearance against its dynamic safety distance, and
  each AUV's speed, with the recoveries and replans marked.

The conventions are those of :mod:`auvfleet.viz.plan_figures` and
:mod:`auvfleet.viz.environment_figures`, whose helpers are reused: a private
:class:`~matplotlib.figure.Figure` with its own
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg` (never pyplot), cmocean ``deep``
for depth, PNGs written to a temporary name and moved over the target. An AUV has the same
colour as in every other figure (:func:`~auvfleet.viz.plan_figures.auv_colours`).

Frame and units follow docs/model.md ("Conventions"): ENU, z up, metres; z = z_max is the
sea surface.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch

from auvfleet.environment.environment import Environment
from auvfleet.io.mission_export import active_rows
from auvfleet.mission.metrics import DEVIATION_MARKER_SPACING
from auvfleet.mission.result import MissionResult
from auvfleet.scenario.load import LoadedScenario
from auvfleet.scenario.model import Scenario
from auvfleet.viz._top_view_layout import (
    away_offsets,
    count_labels,
    deviation_stretches,
    top_layout,
)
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
)
from auvfleet.viz.plan_figures import (
    _PATH_HALO,
    COLOURBAR_3D,
    _count_gid,
    _depth_scale,
    _draw_threat_bands,
    _draw_titles,
    _eye,
    _plot_3d_track,
    _scenario_of,
    auv_colours,
)

__all__ = [
    "MissionFigureInfo",
    "mission_3d_figure",
    "mission_timeline_figure",
    "mission_top_figure",
    "plot_mission_3d",
    "plot_mission_timeline",
    "plot_mission_top",
]

#: Figure sizes [in] (the resolution is the environment figures' ``DPI``); the top view's
#: follows the domain's aspect (:func:`~auvfleet.viz._top_view_layout.top_layout`), this
#: is its size for a square domain.
FIGSIZE_MISSION_TOP = (10.5, 10.8)
FIGSIZE_MISSION_3D = (12.5, 9.5)
FIGSIZE_MISSION_TIMELINE = (10.5, 10.0)

#: The red balls where an executed track departs from its global path (the paper's).
DEVIATION_COLOUR = "#ff0000"
#: Collisions found by the independent check.
COLLISION_COLOUR = "#000000"
#: The moving obstacles' true tracks: a light shade of their waypoint cycles' magenta, with
#: a dark outline so that it reads on deep and shallow water alike.
OBSTACLE_TRACK_COLOUR = "#f7a8d3"
#: Colours of the event ticks of the timeline, by event.
EVENT_COLOURS = {"recovery": "#d62728", "replan": "#6a3d9a"}

# A thin dark outline under thin solid lines so the light AUV colours (yellow, white) read
# on light backgrounds. Dashed lines go without: an outline would fill their gaps.
_THIN_HALO = [patheffects.Stroke(linewidth=2.6, foreground="0.1"), patheffects.Normal()]
#: Background of the timeline's panels: light grey, so that every AUV colour reads.
TIMELINE_FACE = "0.88"
_GLOBAL_STYLE = (0, (5, 3))
_MARKED_EVENTS = ("recovery", "replan")


@dataclass(frozen=True)
class MissionFigureInfo:
    """What a mission figure shows, for callers and tests to check.

    Attributes
    ----------
    n_panels : int
        Data panels drawn (colour bars not counted).
    panel_titles : tuple of str
        Title of every data panel, in drawing order.
    title : str
        The figure's title (first line).
    verdict : str
        The mission's verdict line (SUCCESS or FAILED with the reasons).
    success : bool
        ``result.success``.
    auv_names : tuple of str
        AUVs drawn, in fleet order.
    auv_colours : tuple of str
        Colour (hex) of each AUV, aligned with ``auv_names``.
    n_executed_lines : int
        Executed tracks drawn (one per AUV with a track; top and 3-D views).
    n_global_lines : int
        Global paths drawn (one per AUV with a path; top and 3-D views).
    n_segmentation_points : tuple of int
        Segmentation points drawn per AUV, aligned with ``auv_names`` (top view).
    n_obstacle_tracks : int
        Moving obstacles' tracks drawn (top and 3-D views).
    n_deviation_markers : int
        The mission's deviation markers, over all AUVs. The 3-D view draws a red ball at
        each; the top view merges them into stretches.
    n_deviation_stretches : int
        Stretches of the tracks that depart from the global paths, drawn in red in the top
        view with a red ball where each begins (0 for the other figures).
    n_collision_markers : int
        Collision markers drawn (one per collision).
    n_recovery_ticks : int
        Recoveries marked on the timeline (each once, whatever the number of panels).
    n_replan_ticks : int
        Replans marked on the timeline.
    d_safe : float or None
        The least separation drawn on the timeline [m] (None for the other figures).
    delta_min : float or None
        The threat band δ_min drawn on the timeline or around the solids [m], if any.
    path : Path or None
        The PNG written, if any.
    """

    n_panels: int
    panel_titles: tuple[str, ...]
    title: str
    verdict: str
    success: bool
    auv_names: tuple[str, ...] = ()
    auv_colours: tuple[str, ...] = ()
    n_executed_lines: int = 0
    n_global_lines: int = 0
    n_segmentation_points: tuple[int, ...] = ()
    n_obstacle_tracks: int = 0
    n_deviation_markers: int = 0
    n_deviation_stretches: int = 0
    n_collision_markers: int = 0
    n_recovery_ticks: int = 0
    n_replan_ticks: int = 0
    d_safe: float | None = None
    delta_min: float | None = None
    path: Path | None = None


# --- public API -------------------------------------------------------------------------


def plot_mission_top(
    env: Environment,
    scenario: Scenario | LoadedScenario,
    result: MissionResult,
    path: str | os.PathLike,
) -> MissionFigureInfo:
    """Draw a mission from above and write it as a PNG (``mission_top.png``).

    Filled depth contours, the solids with their threat bands (δ_min), the seamount tops
    and the moving obstacles' waypoint cycles as in the plan's top view; every AUV's
    global path thin and dashed and its executed track solid, in its colour, with the
    segmentation points as small dots; each moving obstacle's true track as a grey line
    from a grey dot at its start to a grey disc of its radius at its last position; a red
    ball at every deviation marker; a black ✕ at every collision, labelled with what was
    hit; the starts ○ and goals ★.

    Parameters
    ----------
    env : Environment
        The resolved scene the mission was flown in.
    scenario : Scenario or LoadedScenario
        The scenario ``env`` was built from (AUVs, safety, seamounts).
    result : MissionResult
        The finished mission.
    path : str or PathLike
        The PNG to write; missing folders are created.

    Returns
    -------
    MissionFigureInfo
        What was drawn, with ``path`` set to the file written.
    """
    fig, info = mission_top_figure(env, scenario, result)
    return _finish(fig, info, path)


def plot_mission_3d(
    env: Environment,
    scenario: Scenario | LoadedScenario,
    result: MissionResult,
    path: str | os.PathLike,
) -> MissionFigureInfo:
    """Draw a mission in 3-D and write it as a PNG (``mission_3d.png``).

    The decimated seabed coloured by depth and the solids as in the plan's 3-D view; every
    AUV's executed track solid in its colour (dotted where the seabed or a solid hides it)
    and its global path thin and dashed; the moving obstacles' tracks in grey; the red
    balls and the collisions.

    Parameters
    ----------
    env : Environment
    scenario : Scenario or LoadedScenario
    result : MissionResult
    path : str or PathLike
        The PNG to write; missing folders are created.

    Returns
    -------
    MissionFigureInfo
        What was drawn, with ``path`` set to the file written.
    """
    fig, info = mission_3d_figure(env, scenario, result)
    return _finish(fig, info, path)


def plot_mission_timeline(
    result: MissionResult,
    d_safe: float,
    path: str | os.PathLike,
    *,
    delta_min: float | None = None,
    colours: Mapping[str, str] | None = None,
) -> MissionFigureInfo:
    """Draw a mission's timeline and write it as a PNG (``mission_timeline.png``).

    Three panels sharing the time axis: (a) the least separation between two AUVs under
    way, with ``d_safe`` as a labelled red line; (b) each AUV's clearance to solids,
    seabed and moving obstacles (solid) and the dynamic safety distance v·t_resp + δ_min
    in force (dashed), in the AUV's colour, and δ_min when given; (c) each AUV's speed
    through the water. An AUV's values are drawn while it is under way and at its arrival
    step (:func:`auvfleet.io.mission_export.active_rows`). Recoveries are ticked along the
    bottom edge and replans along the top edge of every panel.

    Parameters
    ----------
    result : MissionResult
        The finished mission.
    d_safe : float
        The least AUV–AUV separation (``scenario.safety.d_safe``) [m].
    path : str or PathLike
        The PNG to write; missing folders are created.
    delta_min : float, optional
        The threat band (``scenario.safety.delta_min``) [m], drawn in panel (b).
    colours : mapping of str to str, optional
        AUV name → colour; by default the colour of the AUV's index in ``result.names``,
        which is :func:`~auvfleet.viz.plan_figures.auv_colours` of the scenario flown.

    Returns
    -------
    MissionFigureInfo
        What was drawn, with ``path`` set to the file written.
    """
    fig, info = mission_timeline_figure(result, d_safe, delta_min=delta_min, colours=colours)
    return _finish(fig, info, path)


def mission_top_figure(
    env: Environment, scenario: Scenario | LoadedScenario, result: MissionResult
) -> tuple[Figure, MissionFigureInfo]:
    """Build the top view of a mission without saving it; see :func:`plot_mission_top`.

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : MissionFigureInfo
        ``path`` is None.
    """
    scenario = _scenario_of(scenario)
    norm, cmap = _depth_scale(env)
    colours = _colours(result, auv_colours(scenario))
    spacing = DEVIATION_MARKER_SPACING
    stretches = [
        deviation_stretches(
            _xyz(result.executed_paths, i), _xyz(result.deviation_markers, i), spacing
        )
        for i in range(len(result.names))
    ]
    handles = _mission_legend_handles(env, scenario, result, colours, top_view=True)
    # The figure follows the domain's aspect: a wide strait gets a wide, low figure.
    (x0, x1), (y0, y1), _ = env.bounds
    layout = top_layout(x1 - x0, y1 - y0, len(handles))
    fig = Figure(figsize=layout.figsize, dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes(layout.rect)

    mappable, labels, blockers = _draw_top_view(ax, env, scenario, norm, cmap)
    delta = float(scenario.safety.delta_min)
    _draw_threat_bands(ax, env, delta)

    n_seg = []
    for i, (name, col) in enumerate(zip(result.names, colours, strict=True)):
        gp = _xyz(result.global_paths, i)
        if len(gp):
            (line,) = ax.plot(gp[:, 0], gp[:, 1], color=col, lw=1.4, ls=_GLOBAL_STYLE)
            line.set(zorder=7.5, gid=f"global:{name}")
        ex = _xyz(result.executed_paths, i)
        if len(ex):
            (line,) = ax.plot(ex[:, 0], ex[:, 1], color=col, lw=2.0, path_effects=_PATH_HALO)
            line.set(zorder=8, gid=f"executed:{name}")
            blockers.append(line)
        seg = _xyz(result.segmentation_points, i)
        n_seg.append(len(seg))
        if len(seg):
            (dots,) = ax.plot(seg[:, 0], seg[:, 1], ls="", marker="o", ms=3.5, mfc=col)
            dots.set(mec="k", mew=0.6, zorder=8.6, gid=f"segments:{name}")
            blockers.append(dots)

    # The true tracks, in a light shade of the waypoint cycles' magenta: the model steers an
    # obstacle along its cycle, and its random acceleration (§2.2.2) moves it off it.
    n_tracks = 0
    track_labels = []
    for name, track in _obstacle_tracks(result):
        (line,) = ax.plot(track[:, 0], track[:, 1], color=OBSTACLE_TRACK_COLOUR, lw=1.3)
        line.set(zorder=6.5, gid=f"obstacle-track:{name}", path_effects=_THIN_HALO)
        (start,) = ax.plot(
            *track[0, :2], ls="", marker="o", ms=4.5, mfc=OBSTACLE_TRACK_COLOUR, mec="k", mew=0.7
        )
        start.set(zorder=6.6, gid=f"obstacle-start:{name}")
        disc = Circle(track[-1, :2], _obstacle_radius(env, scenario, name))
        disc.set(fc=OBSTACLE_TRACK_COLOUR, ec="k", lw=0.9, alpha=0.6, zorder=6.7)
        disc.set_gid(f"obstacle-end:{name}")
        ax.add_patch(disc)
        blockers += [start, disc]
        track_labels.append(_Label(f"{name} end", tuple(track[-1, :2]), "marker", None, 7))
        n_tracks += 1

    # Deviations: the stretches of a track that depart from its global path, drawn over
    # it in red, and one red ball where each stretch begins.
    n_dev = 0
    for i, name in enumerate(result.names):
        ex = _xyz(result.executed_paths, i)
        n_dev += len(_xyz(result.deviation_markers, i))
        if not stretches[i]:
            continue
        for a, b in stretches[i]:
            (glow,) = ax.plot(ex[a : b + 1, 0], ex[a : b + 1, 1], color=DEVIATION_COLOUR, lw=8.0)
            glow.set(alpha=0.7, solid_capstyle="round", zorder=7.9, gid=f"deviation-stretch:{name}")
        first = ex[[a for a, _ in stretches[i]]]
        balls = ax.scatter(first[:, 0], first[:, 1], s=30, c=DEVIATION_COLOUR)
        balls.set(edgecolors="k", linewidths=0.7, zorder=10, gid=f"deviation:{name}")
        blockers.append(balls)

    # Collisions: a mark at each, one label per distinct text (with a count), so that
    # five hits of the seabed read "a × seabed (5)" once rather than five times over.
    coll_labels = []
    coll_texts = [f"{c.auv} × {c.with_}" for c in result.collisions]
    for c in result.collisions:
        x, y = float(c.position[0]), float(c.position[1])
        (mark,) = ax.plot(x, y, ls="", marker="X", ms=10, mfc=COLLISION_COLOUR, mec="white")
        mark.set(mew=1.0, zorder=11, gid="collision", clip_on=False)
        blockers.append(mark)
    for text, count, k in count_labels(coll_texts):
        x, y = (float(v) for v in result.collisions[k].position[:2])
        shown = text if count == 1 else f"{text} ({count})"
        coll_labels.append(_Label(shown, (x, y), "marker", None, 7.5))

    _show_all(ax, env, result)
    _depth_colourbar(fig, mappable, _beside(ax, 0.015, 0.018))
    _legend_below(fig, handles, ncol=4, fontsize=8.5)
    title, verdict = _titles(scenario.name, result)
    ax.set_title("top view (seabed coloured by depth)", fontsize=10)
    _draw_titles(fig, title, verdict, result.success, y=layout.title_y, gap=layout.verdict_gap)

    placer = _LabelPlacer(fig)
    _place_auv_labels(placer, ax, scenario, result, labels, blockers)
    for lab in coll_labels:
        ann = placer.place(ax, lab, lab.anchor, _MARKER_OFFSETS)
        ann.set(fontweight="bold", gid="collision-label")
    for lab in track_labels:
        ann = placer.place(ax, lab, lab.anchor, _MARKER_OFFSETS)
        ann.set(gid="obstacle-label")

    info = MissionFigureInfo(
        n_panels=1,
        panel_titles=(ax.get_title(),),
        title=title,
        verdict=verdict,
        success=bool(result.success),
        auv_names=tuple(result.names),
        auv_colours=tuple(colours),
        n_executed_lines=_count_gid(ax, "executed:"),
        n_global_lines=_count_gid(ax, "global:"),
        n_segmentation_points=tuple(n_seg),
        n_obstacle_tracks=n_tracks,
        n_deviation_markers=n_dev,
        n_deviation_stretches=sum(len(st) for st in stretches),
        n_collision_markers=len(result.collisions),
        delta_min=delta,
    )
    return fig, info


def mission_3d_figure(
    env: Environment, scenario: Scenario | LoadedScenario, result: MissionResult
) -> tuple[Figure, MissionFigureInfo]:
    """Build the 3-D view of a mission without saving it; see :func:`plot_mission_3d`.

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : MissionFigureInfo
        ``path`` is None.
    """
    scenario = _scenario_of(scenario)
    norm, cmap = _depth_scale(env)
    fig = Figure(figsize=FIGSIZE_MISSION_3D, dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.09, 0.86, 0.85), projection="3d", computed_zorder=False)

    labels = _draw_3d(ax, env, scenario, norm, cmap)
    (x0, x1), (y0, y1), _ = env.bounds
    ax.set_box_aspect((x1 - x0, y1 - y0, 1.4 * float(np.ptp(env.bounds[2]))), zoom=1.12)
    colours = _colours(result, auv_colours(scenario))
    eye = _eye(ax)
    for i, (name, col) in enumerate(zip(result.names, colours, strict=True)):
        gp = _xyz(result.global_paths, i)
        if len(gp):
            (line,) = ax.plot(*gp.T, color=col, lw=1.1, ls=_GLOBAL_STYLE, zorder=8.2)
            line.set_gid(f"global:{name}")
        ex = _xyz(result.executed_paths, i)
        if len(ex):
            _plot_3d_track(ax, env, ex, eye, col, f"executed:{name}", f"executed-hidden:{name}")

    n_tracks = 0
    for name, track in _obstacle_tracks(result):
        (line,) = ax.plot(*track.T, color=OBSTACLE_TRACK_COLOUR, lw=1.3, zorder=8.0)
        line.set_gid(f"obstacle-track:{name}")
        end = ax.scatter(
            *track[-1:].T, s=40, c="0.55", edgecolors="k", linewidths=0.6, depthshade=False
        )
        end.set(zorder=8.1, gid=f"obstacle-end:{name}")
        n_tracks += 1

    n_dev = 0
    dev = [_xyz(result.deviation_markers, i) for i in range(len(result.names))]
    dev = np.vstack([d for d in dev if len(d)]) if any(len(d) for d in dev) else np.empty((0, 3))
    if len(dev):
        balls = ax.scatter(
            *dev.T, s=30, c=DEVIATION_COLOUR, edgecolors="k", linewidths=0.7, depthshade=False
        )
        balls.set(zorder=11, gid="deviation")
        n_dev = len(dev)
    if result.collisions:
        pos = np.array([c.position for c in result.collisions], dtype=np.float64)
        marks = ax.scatter(
            *pos.T, marker="X", s=110, c=COLLISION_COLOUR, edgecolors="white", depthshade=False
        )
        marks.set(linewidths=0.9, zorder=12, gid="collision")

    _depth_colourbar(fig, ScalarMappable(norm=norm, cmap=cmap), COLOURBAR_3D)
    handles = _mission_legend_handles(env, scenario, result, colours, top_view=False)
    _legend_below(fig, handles, ncol=4, fontsize=8.5)
    title, verdict = _titles(scenario.name, result)
    _draw_titles(fig, title, verdict, result.success, y=0.97)

    placer = _LabelPlacer(fig)
    _place_labels_3d(placer, ax, env, scenario, labels)

    info = MissionFigureInfo(
        n_panels=1,
        panel_titles=(ax.get_title(),),
        title=title,
        verdict=verdict,
        success=bool(result.success),
        auv_names=tuple(result.names),
        auv_colours=tuple(colours),
        n_executed_lines=_count_gid(ax, "executed:"),
        n_global_lines=_count_gid(ax, "global:"),
        n_obstacle_tracks=n_tracks,
        n_deviation_markers=n_dev,
        n_collision_markers=len(result.collisions),
    )
    return fig, info


def mission_timeline_figure(
    result: MissionResult,
    d_safe: float,
    *,
    delta_min: float | None = None,
    colours: Mapping[str, str] | None = None,
) -> tuple[Figure, MissionFigureInfo]:
    """Build the timeline of a mission without saving it; see :func:`plot_mission_timeline`.

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : MissionFigureInfo
        ``path`` is None.
    """
    trace = result.trace
    t = np.asarray(trace.t, dtype=np.float64)
    shown = active_rows(trace.active)
    cols = _colours(result, colours or {})

    fig = Figure(figsize=FIGSIZE_MISSION_TIMELINE, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    ax_sep, ax_clr, ax_spd = fig.subplots(3, 1, sharex=True)

    sep = np.asarray(trace.separation, dtype=np.float64)
    sep = np.where(np.isfinite(sep), sep, np.nan)
    ax_sep.plot(t, sep, color="k", lw=1.6, label="least separation", gid="separation")
    ax_sep.axhline(
        d_safe, color="#d62728", ls="--", lw=1.3, label=f"d_safe = {d_safe:g} m", gid="d_safe"
    )
    if not np.isfinite(sep).any():
        ax_sep.text(
            0.5,
            0.5,
            "fewer than two AUVs under way",
            transform=ax_sep.transAxes,
            ha="center",
            va="center",
            color="0.4",
        )
    ax_sep.set_ylabel("separation [m]")
    ax_sep.set_title("(a) least separation between two AUVs under way", fontsize=10)

    clearance = np.asarray(trace.clearance, dtype=np.float64)
    d_dyn = np.asarray(trace.d_safe_dynamic, dtype=np.float64)
    speed = np.asarray(trace.speeds, dtype=np.float64)
    for i, (name, col) in enumerate(zip(result.names, cols, strict=True)):
        mask = shown[:, i]
        clr_i = np.where(mask, clearance[:, i], np.nan)
        dyn_i = np.where(mask, d_dyn[:, i], np.nan)
        spd_i = np.where(mask, speed[:, i], np.nan)
        halo = {"path_effects": _THIN_HALO}
        ax_clr.plot(t, clr_i, color=col, lw=1.6, label=name, gid=f"clearance:{name}", **halo)
        ax_clr.plot(t, dyn_i, color=col, lw=1.5, ls="--", gid=f"d_safe_dynamic:{name}")
        ax_spd.plot(t, spd_i, color=col, lw=1.6, label=name, gid=f"speed:{name}", **halo)
    ax_clr.plot(
        [], [], color="0.4", lw=1.2, ls="--", label="dynamic safety distance v·t_resp + δ_min"
    )
    if delta_min is not None:
        ax_clr.axhline(
            delta_min,
            color="0.2",
            ls=":",
            lw=1.3,
            label=f"δ_min = {delta_min:g} m",
            gid="delta_min",
        )
    ax_clr.set_ylabel("clearance [m]")
    ax_clr.set_title(
        "(b) clearance to solids, seabed and moving obstacles, and the safety distance",
        fontsize=10,
    )
    ax_spd.set_ylabel("speed [m/s]")
    ax_spd.set_xlabel("t [s]")
    ax_spd.set_title("(c) speed through the water", fontsize=10)

    counts = _event_ticks((ax_sep, ax_clr, ax_spd), result.events)
    for kind, n in counts.items():
        edge = "bottom" if kind == "recovery" else "top"
        if n:
            ax_sep.plot(
                [],
                [],
                color=EVENT_COLOURS[kind],
                lw=1.4,
                label=f"{kind} ({n}), ticked at the {edge}",
            )
    for ax in (ax_sep, ax_clr, ax_spd):
        ax.set_facecolor(TIMELINE_FACE)
        ax.grid(True, color="white", alpha=0.8)
        ax.legend(fontsize=8, loc="upper right")
    if t.size:
        ax_spd.set_xlim(float(t[0]), float(max(t[-1], t[0] + 1e-9)))

    n_arrived = sum(bool(v) for v in result.reached.values())
    title = (
        f"Mission timeline: {n_arrived} of {len(result.names)} AUVs reached their goals, "
        f"{len(result.collisions)} collision{'s' * (len(result.collisions) != 1)}"
    )
    _, verdict = _titles("", result)
    fig.suptitle(title, fontsize=11.5)
    info = MissionFigureInfo(
        n_panels=3,
        panel_titles=(ax_sep.get_title(), ax_clr.get_title(), ax_spd.get_title()),
        title=title,
        verdict=verdict,
        success=bool(result.success),
        auv_names=tuple(result.names),
        auv_colours=tuple(cols),
        n_recovery_ticks=counts["recovery"],
        n_replan_ticks=counts["replan"],
        d_safe=float(d_safe),
        delta_min=None if delta_min is None else float(delta_min),
    )
    return fig, info


# --- helpers ------------------------------------------------------------------------------


def _place_auv_labels(
    placer: _LabelPlacer,
    ax: Axes,
    scenario: Scenario,
    result: MissionResult,
    labels: list[_Label],
    blockers: list[Artist],
) -> None:
    """Place the top view's labels: the AUVs' start and goal labels first, behind the start
    and beyond the goal (:func:`~auvfleet.viz._top_view_layout.away_offsets`), then the
    others as every top view does."""
    ends: dict[tuple[str, tuple[float, ...]], np.ndarray] = {}
    for auv in scenario.auvs:
        names = list(result.names)
        gp = (
            _xyz(result.global_paths, names.index(auv.name))
            if auv.name in names
            else np.empty((0, 3))
        )
        start, goal = np.asarray(auv.start[:2]), np.asarray(auv.goal[:2])
        ahead = gp[min(5, len(gp) - 1), :2] if len(gp) > 1 else goal
        behind = gp[max(-6, -len(gp)), :2] if len(gp) > 1 else start
        ends[(auv.name, tuple(auv.start[:2]))] = start - ahead
        ends[(auv.name, tuple(auv.goal[:2]))] = goal - behind
    auv_labels = [lab for lab in labels if (lab.text, tuple(lab.anchor)) in ends]
    others = [lab for lab in labels if (lab.text, tuple(lab.anchor)) not in ends]
    ax.apply_aspect()
    own = {id(lab.patch) for lab in others if lab.patch is not None}
    for artist in blockers:
        if id(artist) not in own:
            placer.block_artist(artist)
    for lab in auv_labels:
        placer.place(ax, lab, lab.anchor, away_offsets(ends[(lab.text, tuple(lab.anchor))]))
    _place_labels_2d(placer, ax, others, [])


# --- helpers (data) -------------------------------------------------------------------------


def _colours(result: MissionResult, by_name: Mapping[str, str]) -> list[str]:
    """Each AUV's colour: its colour by name, else the colour of its fleet index."""
    return [
        by_name.get(name, _AUV_COLOURS[i % len(_AUV_COLOURS)])
        for i, name in enumerate(result.names)
    ]


def _xyz(arrays: Sequence[np.ndarray], i: int) -> np.ndarray:
    """``arrays[i]`` as a float array (n, 3) of finite rows; empty when there is none."""
    if i >= len(arrays) or arrays[i] is None:
        return np.empty((0, 3))
    a = np.asarray(arrays[i], dtype=np.float64).reshape(-1, 3)
    return a[np.all(np.isfinite(a), axis=1)]


def _obstacle_tracks(result: MissionResult) -> Iterator[tuple[str, np.ndarray]]:
    """Each moving obstacle's name and its true track (T, 3), the unknown steps left out;
    obstacles with no known position are skipped."""
    positions = np.asarray(result.trace.obstacle_positions, dtype=np.float64)
    for j, name in enumerate(result.obstacle_names):
        track = positions[:, j]
        track = track[np.all(np.isfinite(track), axis=1)]
        if len(track):
            yield name, track


def _obstacle_radius(env: Environment, scenario: Scenario, name: str) -> float:
    """Radius of moving obstacle ``name`` [m]: the environment's, else the scenario's."""
    dyn = env.dynamic
    names = tuple(dyn.names)
    if name in names:
        return float(dyn.radii[names.index(name)])
    return float(scenario.dynamic.radius)


def _show_all(ax: Axes, env: Environment, result: MissionResult) -> None:
    """Widen the top view's limits (set to the domain) to show tracks that leave it."""
    pts = [_xyz(result.executed_paths, i)[:, :2] for i in range(len(result.names))]
    pts += [np.array([c.position[:2] for c in result.collisions], dtype=np.float64)]
    pts = [p.reshape(-1, 2) for p in pts if np.size(p)]
    if not pts:
        return
    xy = np.vstack(pts)
    (x0, x1), (y0, y1), _ = env.bounds
    lo = np.minimum(xy.min(axis=0), (x0, y0))
    hi = np.maximum(xy.max(axis=0), (x1, y1))
    if np.all(lo >= (x0, y0)) and np.all(hi <= (x1, y1)):
        return
    pad = 0.01 * max(x1 - x0, y1 - y0)
    ax.set_xlim(lo[0] - pad * (lo[0] < x0), hi[0] + pad * (hi[0] > x1))
    ax.set_ylim(lo[1] - pad * (lo[1] < y0), hi[1] + pad * (hi[1] > y1))


def _event_ticks(axes: Sequence[Axes], events: Sequence[dict]) -> dict[str, int]:
    """Tick recoveries (bottom edge) and replans (top edge) on every panel; count them."""
    counts = dict.fromkeys(_MARKED_EVENTS, 0)
    for kind, (lo, hi) in zip(_MARKED_EVENTS, ((0.0, 0.09), (0.91, 1.0)), strict=True):
        times = [
            float(e["t"])
            for e in events
            if e.get("event") == kind and np.isfinite(float(e.get("t", np.nan)))
        ]
        counts[kind] = len(times)
        if not times:
            continue
        for ax in axes:
            ticks = ax.vlines(
                times, lo, hi, transform=ax.get_xaxis_transform(), colors=EVENT_COLOURS[kind]
            )
            ticks.set(linewidths=1.4, zorder=5, gid=f"event:{kind}")
    return counts


def _titles(scenario_name: str, result: MissionResult) -> tuple[str, str]:
    """Title line (scenario, arrivals, deviation) and verdict line of a mission figure."""
    m = result.metrics
    n = len(result.names)
    n_arrived = sum(bool(result.reached.get(name, False)) for name in result.names)
    dev = m.get("max_deviation")
    dev_text = (
        f", max deviation {float(dev):.1f} m" if dev is not None and np.isfinite(float(dev)) else ""
    )
    title = f"Mission of '{scenario_name}': {n_arrived} of {n} AUVs reached their goals{dev_text}"
    if result.success:
        verdict = "SUCCESS — every AUV reached its goal, no collisions"
    else:
        reasons = []
        missed = [name for name in result.names if not result.reached.get(name, False)]
        if missed:
            reasons.append(f"not arrived: {', '.join(missed)}")
        k = len(result.collisions)
        if k:
            reasons.append(f"{k} collision{'s' * (k != 1)}")
        verdict = ("FAILED — " + "; ".join(reasons)) if reasons else "FAILED"
    return title, verdict


def _mission_legend_handles(
    env: Environment,
    scenario: Scenario,
    result: MissionResult,
    colours: Sequence[str],
    *,
    top_view: bool,
) -> list[Artist]:
    """Legend entries: the environment figure's symbols, then the mission's."""
    names = set(result.names) | {a.name for a in scenario.auvs}
    handles = [h for h in _legend_handles(env, scenario) if h.get_label() not in names]
    if not top_view:
        handles = [
            h for h in handles if "seamount" not in h.get_label() and "cycle" not in h.get_label()
        ]
    for name, col in zip(result.names, colours, strict=True):
        arrival = result.arrival_times.get(name)
        label = f"{name} executed"
        if arrival is not None and np.isfinite(float(arrival)):
            label += f" (arrived {float(arrival):.0f} s)"
        elif not result.reached.get(name, False):
            label += " (not arrived)"
        handles.append(Line2D([], [], color=col, lw=2.0, path_effects=_PATH_HALO, label=label))
    handles.append(
        Line2D(
            [],
            [],
            color="0.6",
            lw=1.2,
            ls=_GLOBAL_STYLE,
            label="global path",
        )
    )
    if top_view:
        handles.append(
            Line2D([], [], ls="", marker="o", ms=3.5, mfc="0.8", mec="k", label="segment point")
        )
    if result.obstacle_names:
        handles.append(
            Line2D(
                [],
                [],
                color=OBSTACLE_TRACK_COLOUR,
                lw=1.3,
                marker="o",
                ms=4.5,
                mfc=OBSTACLE_TRACK_COLOUR,
                mec="k",
                markevery=[0] if top_view else [-1],
                label="moving obstacle true track" + ("" if top_view else " (dot at its end)"),
            )
        )
        if top_view:
            handles.append(
                Patch(
                    fc=OBSTACLE_TRACK_COLOUR,
                    ec="k",
                    alpha=0.6,
                    label="moving obstacle at the end (radius)",
                )
            )
    if top_view:
        handles.append(
            Patch(
                fill=False,
                ec="0.3",
                ls="--",
                label=f"threat band δ_min = {scenario.safety.delta_min:g} m",
            )
        )
    n_dev = sum(len(_xyz(result.deviation_markers, i)) for i in range(len(result.names)))
    if n_dev and top_view:
        n_stretch = sum(
            len(
                deviation_stretches(
                    _xyz(result.executed_paths, i),
                    _xyz(result.deviation_markers, i),
                    DEVIATION_MARKER_SPACING,
                )
            )
            for i in range(len(result.names))
        )
        handles.append(
            Line2D(
                [],
                [],
                color=DEVIATION_COLOUR,
                lw=8.0,
                alpha=0.7,
                label=f"off the global path ({n_stretch} stretch{'es' * (n_stretch != 1)})",
            )
        )
        handles.append(
            Line2D(
                [],
                [],
                ls="",
                marker="o",
                ms=6,
                mfc=DEVIATION_COLOUR,
                mec="k",
                label=f"… where it begins ({n_dev} markers)",
            )
        )
    elif n_dev:
        handles.append(
            Line2D(
                [],
                [],
                ls="",
                marker="o",
                ms=6,
                mfc=DEVIATION_COLOUR,
                mec="k",
                label=f"departs from the global path ({n_dev})",
            )
        )
    if result.collisions:
        handles.append(
            Line2D(
                [],
                [],
                ls="",
                marker="X",
                ms=10,
                mfc=COLLISION_COLOUR,
                mec="white",
                label=f"collision ({len(result.collisions)})",
            )
        )
    return handles
