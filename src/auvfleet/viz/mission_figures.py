"""Figures of a mission: the executed tracks from above and in 3-D.

Two figures show one :class:`~auvfleet.mission.result.MissionResult`:

- :func:`plot_mission_top` (``mission_top.png``): a top view over the depth contours with
  the solids and their threat bands, every AUV's global path (thin, dashed) and executed
  track (solid) in its colour, the segmentation points (local goals), the moving
  obstacles' true tracks, the red balls where a track departs from its global path, the
  collisions and the starts and goals;
- :func:`plot_mission_3d` (``mission_3d.png``): the seabed, the solids, the executed
  tracks, the global paths and the obstacles' tracks in 3-D.

The mission's timeline is drawn by :mod:`auvfleet.viz.mission_timeline`, which reports in
the same :class:`MissionFigureInfo`. The scene is drawn by :mod:`auvfleet.viz._scene` as
in the plan's figures, its labels placed by :mod:`auvfleet.viz._labels`, and the figures
follow the conventions of :mod:`auvfleet.viz._figure`: a private
:class:`~matplotlib.figure.Figure` with its own
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg` (never pyplot), cmocean ``deep``
for depth, PNGs written to a temporary name and moved over the target. An AUV has the same
colour as in every other figure (:func:`~auvfleet.viz._figure.auv_colours`).

Frame and units follow docs/model.md ("Conventions"): ENU, z up, metres; z = z_max is the
sea surface.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch

from auvfleet.environment.environment import Environment
from auvfleet.mission.metrics import DEVIATION_MARKER_SPACING
from auvfleet.mission.result import MissionResult
from auvfleet.scenario.load import LoadedScenario
from auvfleet.scenario.model import Scenario
from auvfleet.viz._figure import (
    DPI,
    PATH_HALO,
    THIN_HALO,
    auv_colours,
    beside,
    count_gid,
    depth_colourbar,
    draw_titles,
    finish,
    fleet_colours,
    legend_below,
    mission_verdict,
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
    plot_3d_track,
    scene_legend_handles,
    widen_to_show,
)
from auvfleet.viz._top_view_layout import away_offsets, deviation_stretches, top_layout

__all__ = [
    "MissionFigureInfo",
    "mission_3d_figure",
    "mission_top_figure",
    "plot_mission_3d",
    "plot_mission_top",
]

#: Figure sizes [in] (the resolution is :data:`~auvfleet.viz._figure.DPI`); the top view's
#: follows the domain's aspect (:func:`~auvfleet.viz._top_view_layout.top_layout`), this
#: is its size for a square domain.
FIGSIZE_MISSION_TOP = (10.5, 10.8)
FIGSIZE_MISSION_3D = (12.5, 9.5)

#: The red balls where an executed track departs from its global path (the paper's).
DEVIATION_COLOUR = "#ff0000"
#: Collisions found by the independent check.
COLLISION_COLOUR = "#000000"
#: The moving obstacles' true tracks: a light shade of their waypoint cycles' magenta, with
#: a dark outline so that it reads on deep and shallow water alike.
OBSTACLE_TRACK_COLOUR = "#f7a8d3"
# The global paths: thin and dashed under the executed tracks.
_GLOBAL_STYLE = (0, (5, 3))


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
    return finish(fig, info, path)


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
    return finish(fig, info, path)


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
    scenario = scenario_of(scenario)
    norm, cmap = depth_scale(env)
    colours = fleet_colours(result.names, auv_colours(scenario))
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

    mappable, labels, blockers = draw_top_view(ax, env, scenario, norm, cmap)
    delta = float(scenario.safety.delta_min)
    draw_threat_bands(ax, env, delta)

    n_seg = []
    for i, (name, col) in enumerate(zip(result.names, colours, strict=True)):
        gp = _xyz(result.global_paths, i)
        if len(gp):
            (line,) = ax.plot(gp[:, 0], gp[:, 1], color=col, lw=1.4, ls=_GLOBAL_STYLE)
            line.set(zorder=7.5, gid=f"global:{name}")
        ex = _xyz(result.executed_paths, i)
        if len(ex):
            (line,) = ax.plot(ex[:, 0], ex[:, 1], color=col, lw=2.0, path_effects=PATH_HALO)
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
        line.set(zorder=6.5, gid=f"obstacle-track:{name}", path_effects=THIN_HALO)
        (start,) = ax.plot(
            *track[0, :2], ls="", marker="o", ms=4.5, mfc=OBSTACLE_TRACK_COLOUR, mec="k", mew=0.7
        )
        start.set(zorder=6.6, gid=f"obstacle-start:{name}")
        disc = Circle(track[-1, :2], _obstacle_radius(env, scenario, name))
        disc.set(fc=OBSTACLE_TRACK_COLOUR, ec="k", lw=0.9, alpha=0.6, zorder=6.7)
        disc.set_gid(f"obstacle-end:{name}")
        ax.add_patch(disc)
        blockers += [start, disc]
        track_labels.append(Label(f"{name} end", tuple(track[-1, :2]), "marker", None, 7))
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
    for c in result.collisions:
        x, y = float(c.position[0]), float(c.position[1])
        (mark,) = ax.plot(x, y, ls="", marker="X", ms=10, mfc=COLLISION_COLOUR, mec="white")
        mark.set(mew=1.0, zorder=11, gid="collision", clip_on=False)
        blockers.append(mark)
    coll_texts = [f"{c.auv} × {c.with_}" for c in result.collisions]
    coll_labels = labels_once(coll_texts, [c.position for c in result.collisions])

    tracks = [_xyz(result.executed_paths, i)[:, :2] for i in range(len(result.names))]
    widen_to_show(ax, env, [*tracks, [c.position[:2] for c in result.collisions]])
    depth_colourbar(fig, mappable, beside(ax, 0.015, 0.018))
    legend_below(fig, handles, ncol=4, fontsize=8.5)
    title, verdict = _title(scenario.name, result), mission_verdict(result)
    ax.set_title("top view (seabed coloured by depth)", fontsize=10)
    draw_titles(fig, title, verdict, result.success, y=layout.title_y, gap=layout.verdict_gap)

    placer = LabelPlacer(fig)
    _place_auv_labels(placer, ax, scenario, result, labels, blockers)
    for lab in coll_labels:
        ann = placer.place(ax, lab, lab.anchor, MARKER_OFFSETS)
        ann.set(fontweight="bold", gid="collision-label")
    for lab in track_labels:
        ann = placer.place(ax, lab, lab.anchor, MARKER_OFFSETS)
        ann.set(gid="obstacle-label")

    info = MissionFigureInfo(
        n_panels=1,
        panel_titles=(ax.get_title(),),
        title=title,
        verdict=verdict,
        success=bool(result.success),
        auv_names=tuple(result.names),
        auv_colours=tuple(colours),
        n_executed_lines=count_gid(ax, "executed:"),
        n_global_lines=count_gid(ax, "global:"),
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
    scenario = scenario_of(scenario)
    norm, cmap = depth_scale(env)
    fig = Figure(figsize=FIGSIZE_MISSION_3D, dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.09, 0.86, 0.85), projection="3d", computed_zorder=False)

    labels = draw_3d(ax, env, scenario, norm, cmap, zoom=1.12)
    colours = fleet_colours(result.names, auv_colours(scenario))
    eye = eye_of(ax)
    for i, (name, col) in enumerate(zip(result.names, colours, strict=True)):
        gp = _xyz(result.global_paths, i)
        if len(gp):
            (line,) = ax.plot(*gp.T, color=col, lw=1.1, ls=_GLOBAL_STYLE, zorder=8.2)
            line.set_gid(f"global:{name}")
        ex = _xyz(result.executed_paths, i)
        if len(ex):
            plot_3d_track(ax, env, ex, eye, col, f"executed:{name}", f"executed-hidden:{name}")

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

    depth_colourbar(fig, ScalarMappable(norm=norm, cmap=cmap), COLOURBAR_3D)
    handles = _mission_legend_handles(env, scenario, result, colours, top_view=False)
    legend_below(fig, handles, ncol=4, fontsize=8.5)
    title, verdict = _title(scenario.name, result), mission_verdict(result)
    draw_titles(fig, title, verdict, result.success, y=0.97)

    placer = LabelPlacer(fig)
    place_labels_3d(placer, ax, env, scenario, labels)

    info = MissionFigureInfo(
        n_panels=1,
        panel_titles=(ax.get_title(),),
        title=title,
        verdict=verdict,
        success=bool(result.success),
        auv_names=tuple(result.names),
        auv_colours=tuple(colours),
        n_executed_lines=count_gid(ax, "executed:"),
        n_global_lines=count_gid(ax, "global:"),
        n_obstacle_tracks=n_tracks,
        n_deviation_markers=n_dev,
        n_collision_markers=len(result.collisions),
    )
    return fig, info


# --- helpers ------------------------------------------------------------------------------


def _place_auv_labels(
    placer: LabelPlacer,
    ax: Axes,
    scenario: Scenario,
    result: MissionResult,
    labels: list[Label],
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
    place_labels_2d(placer, ax, others, [])


# --- helpers (data) -------------------------------------------------------------------------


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


def _title(scenario_name: str, result: MissionResult) -> str:
    """Title line of a mission figure: scenario, arrivals, deviation."""
    n = len(result.names)
    n_arrived = sum(bool(result.reached.get(name, False)) for name in result.names)
    dev = result.metrics.get("max_deviation")
    dev_text = (
        f", max deviation {float(dev):.1f} m" if dev is not None and np.isfinite(float(dev)) else ""
    )
    return f"Mission of '{scenario_name}': {n_arrived} of {n} AUVs reached their goals{dev_text}"


def _mission_legend_handles(
    env: Environment,
    scenario: Scenario,
    result: MissionResult,
    colours: Sequence[str],
    *,
    top_view: bool,
) -> list[Artist]:
    """Legend entries: the environment figure's symbols, then the mission's."""
    handles = scene_legend_handles(env, scenario, top_view=top_view, auv_patches=False)
    for name, col in zip(result.names, colours, strict=True):
        arrival = result.arrival_times.get(name)
        label = f"{name} executed"
        if arrival is not None and np.isfinite(float(arrival)):
            label += f" (arrived {float(arrival):.0f} s)"
        elif not result.reached.get(name, False):
            label += " (not arrived)"
        handles.append(Line2D([], [], color=col, lw=2.0, path_effects=PATH_HALO, label=label))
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
