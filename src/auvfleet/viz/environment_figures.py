"""Figures of the scene: the environment (the paper's Fig. 1) and the currents (Fig. 2).

Both follow the conventions of :mod:`auvfleet.viz._figure` (a private Agg figure, never
pyplot; PNGs written atomically); the environment figure draws the scene with
:mod:`auvfleet.viz._scene`, as the plan and mission figures do.

Frame and units follow docs/model.md ("Conventions"): ENU, z up, metres; z = z_min is
the deepest level and z = z_max the sea surface, so depth = z_max − z.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Rectangle

from auvfleet.environment.environment import Environment
from auvfleet.scenario.load import LoadedScenario
from auvfleet.scenario.model import Scenario
from auvfleet.viz._figure import (
    DPI,
    beside,
    cmocean,
    depth_colourbar,
    finish,
    legend_below,
    scenario_of,
)
from auvfleet.viz._labels import LabelPlacer, place_labels_2d, place_labels_3d
from auvfleet.viz._scene import depth_scale, draw_3d, draw_top_view, scene_legend_handles

__all__ = [
    "FigureInfo",
    "currents_figure",
    "environment_figure",
    "plot_currents",
    "plot_environment",
]

#: Figure size [in] and resolution [dpi] of both figures.
FIGSIZE_ENVIRONMENT = (15.0, 6.8)
FIGSIZE_CURRENTS = (14.0, 8.0)  # for three layers; the width follows the number of layers

# Overlays of the currents figure, chosen to read on both ends of cmocean's ``speed``.
_OUTLINE = "0.85"  # light grey, with a dark halo so it reads on light and dark colours
_OUTLINE_HALO = [patheffects.withStroke(linewidth=2.8, foreground="0.25")]
_ROCK = (0.75, 0.75, 0.75, 0.7)  # the layer lies inside the seabed


@dataclass(frozen=True)
class FigureInfo:
    """What a figure shows, for callers and tests to check without reading pixels.

    Attributes
    ----------
    n_panels : int
        Data panels drawn (colour bars not counted).
    panel_titles : tuple of str
        Title of every data panel, in drawing order.
    color_label : str
        Label of the colour bar.
    color_limits : tuple of float
        (vmin, vmax) of the colour scale shared by the panels [m or m/s].
    data_range : tuple of float
        (min, max) of the coloured quantity over everything the figure is drawn from
        (seabed depth [m], or current speed over all snapshots [m/s]).
    times : tuple of float
        Snapshot times drawn [s] (currents figure; empty for the environment figure).
    layers_z : tuple of float
        Current layer heights drawn [m] (currents figure; empty otherwise).
    path : Path or None
        The PNG written, if any.
    """

    n_panels: int
    panel_titles: tuple[str, ...]
    color_label: str
    color_limits: tuple[float, float]
    data_range: tuple[float, float]
    times: tuple[float, ...] = ()
    layers_z: tuple[float, ...] = ()
    path: Path | None = None


# --- public API -------------------------------------------------------------------------


def plot_environment(
    env: Environment, scenario: Scenario | LoadedScenario, path: str | os.PathLike
) -> FigureInfo:
    """Draw the scene (the paper's Fig. 1) and write it as a PNG.

    Left: a 3-D view of the seabed coloured by depth, the solids as 3-D bodies from the
    seabed to their tops, the AUVs' starts and goals and the moving obstacles' starts.
    Right: a top view with filled depth contours, the solids' footprints, the seamount
    tops, the AUVs' starts and goals and the moving obstacles' waypoint cycles.

    Parameters
    ----------
    env : Environment
        The resolved scene (terrain, solids, moving obstacles).
    scenario : Scenario or LoadedScenario
        The scenario ``env`` was built from (AUVs, seamounts, name).
    path : str or PathLike
        The PNG to write, e.g. ``environment.png``; missing folders are created.

    Returns
    -------
    FigureInfo
        What was drawn, with ``path`` set to the file written.
    """
    fig, info = environment_figure(env, scenario)
    return finish(fig, info, path)


def plot_currents(env: Environment, path: str | os.PathLike) -> FigureInfo:
    """Draw the layered current (the paper's Fig. 2) and write it as a PNG.

    One column per current layer, one row per time (t = 0 and the last snapshot): current
    speed on one colour scale shared by every panel, streamlines of (u, v), the domain box
    and the solids' outlines.

    Parameters
    ----------
    env : Environment
        The resolved scene; its ``current_field.snapshots()`` is drawn.
    path : str or PathLike
        The PNG to write, e.g. ``currents.png``; missing folders are created.

    Returns
    -------
    FigureInfo
        What was drawn, with ``path`` set to the file written; ``color_limits`` covers
        the largest speed of all snapshots.
    """
    fig, info = currents_figure(env)
    return finish(fig, info, path)


def environment_figure(
    env: Environment, scenario: Scenario | LoadedScenario
) -> tuple[Figure, FigureInfo]:
    """Build the environment figure without saving it; see :func:`plot_environment`.

    Parameters
    ----------
    env : Environment
        The resolved scene.
    scenario : Scenario or LoadedScenario
        The scenario ``env`` was built from.

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : FigureInfo
        ``path`` is None.
    """
    scenario = scenario_of(scenario)
    depth = float(env.bounds[2, 1]) - env.terrain.heights
    norm, cmap = depth_scale(env)

    fig = Figure(figsize=FIGSIZE_ENVIRONMENT, dpi=DPI)
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(
        1,
        2,
        width_ratios=(1.3, 1.0),
        left=0.01,
        right=0.915,
        bottom=0.15,
        top=0.91,
        wspace=0.06,
    )
    ax3 = fig.add_subplot(grid[0, 0], projection="3d", computed_zorder=False)
    ax2 = fig.add_subplot(grid[0, 1])

    labels_3d = draw_3d(ax3, env, scenario, norm, cmap)
    mappable, labels_2d, blockers_2d = draw_top_view(ax2, env, scenario, norm, cmap)

    depth_colourbar(fig, mappable, beside(ax2, 0.012, 0.012))
    legend_below(fig, scene_legend_handles(env, scenario), ncol=6, fontsize=9)
    title = f"Scenario '{scenario.name}'"
    if getattr(scenario, "description", ""):
        title += f": {scenario.description}"
    fig.suptitle(title, fontsize=12)
    ax3.set_title("3-D view (seabed coloured by depth)", fontsize=10, y=1.0)
    ax2.set_title("top view", fontsize=10)

    placer = LabelPlacer(fig)
    place_labels_3d(placer, ax3, env, scenario, labels_3d)
    place_labels_2d(placer, ax2, labels_2d, blockers_2d)

    info = FigureInfo(
        n_panels=2,
        panel_titles=(ax3.get_title(), ax2.get_title()),
        color_label="depth [m]",
        color_limits=(float(norm.vmin), float(norm.vmax)),
        data_range=(float(depth.min()), float(depth.max())),
    )
    return fig, info


def currents_figure(env: Environment) -> tuple[Figure, FigureInfo]:
    """Build the currents figure without saving it; see :func:`plot_currents`.

    Parameters
    ----------
    env : Environment
        The resolved scene; ``env.current_field.snapshots()`` is drawn.

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : FigureInfo
        ``path`` is None.
    """
    snap = env.current_field.snapshots()
    x = np.asarray(snap["x"], dtype=np.float64)
    y = np.asarray(snap["y"], dtype=np.float64)
    layers_z = np.asarray(snap["layers_z"], dtype=np.float64).reshape(-1)
    times = np.asarray(snap["t"], dtype=np.float64).reshape(-1)
    u = np.asarray(snap["u"], dtype=np.float64)
    v = np.asarray(snap["v"], dtype=np.float64)
    nt, nl = u.shape[:2]
    if u.shape != (nt, nl, y.size, x.size) or v.shape != u.shape:
        raise ValueError(
            f"snapshots: u, v must have shape (nt, nl, ny, nx) = "
            f"{(nt, nl, y.size, x.size)}, got {u.shape} and {v.shape}"
        )
    if times.size != nt or layers_z.size != nl:
        raise ValueError("snapshots: t and layers_z do not match u and v")

    # Speed over every snapshot and the whole stored grid, so one scale fits all panels.
    speed_all = np.hypot(u, v)
    s_max = float(np.nanmax(speed_all))
    vmax = _nice_ceiling(s_max)
    norm = Normalize(0.0, vmax)
    cmap = cmocean.cm.speed

    # Only the domain (plus one cell) is shown; a solver margin outside it is cut off.
    (x0, x1), (y0, y1), (_, z_top) = env.bounds
    ix = _crop_index(x, x0, x1)
    iy = _crop_index(y, y0, y1)
    xc, yc = x[ix], y[iy]

    rows = [0] if nt == 1 else [0, nt - 1]
    width = max(7.0, FIGSIZE_CURRENTS[0] * (nl + 0.3) / 3.3)
    fig = Figure(figsize=(width, FIGSIZE_CURRENTS[1]), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(rows), nl, squeeze=False, sharex=True, sharey=True)
    titles = []
    image = None
    for r, it in enumerate(rows):
        for c in range(nl):
            ax = axes[r, c]
            uu = u[it, c][np.ix_(iy, ix)]
            vv = v[it, c][np.ix_(iy, ix)]
            image = ax.imshow(
                np.hypot(uu, vv),
                origin="lower",
                extent=_cell_extent(xc, yc),
                cmap=cmap,
                norm=norm,
                interpolation="bilinear",
                zorder=1,
            )
            _streamlines(ax, xc, yc, uu, vv)
            _draw_outlines(ax, env, float(layers_z[c]))
            ax.add_patch(
                Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="k", lw=1.2, zorder=6)
            )
            pad = 0.02 * max(x1 - x0, y1 - y0)
            ax.set_xlim(x0 - pad, x1 + pad)
            ax.set_ylim(y0 - pad, y1 + pad)
            ax.set_aspect("equal")
            title = (
                f"layer z = {layers_z[c]:g} m (depth {z_top - layers_z[c]:g} m), "
                f"t = {times[it]:g} s"
            )
            ax.set_title(title, fontsize=10)
            titles.append(title)
            if r == len(rows) - 1:
                ax.set_xlabel("x (east) [m]")
            if c == 0:
                ax.set_ylabel("y (north) [m]")
    cbar = fig.colorbar(image, ax=axes, shrink=0.85, pad=0.015, aspect=30)
    cbar.set_label("current speed [m/s]")
    fig.legend(
        handles=_currents_legend_handles(),
        loc="outside lower center",
        ncol=5,
        frameon=False,
        fontsize=9,
    )
    fig.suptitle(
        f"Layered ocean current{f' — {env.name}' if env.name else ''}: speed and streamlines "
        f"at t = {', '.join(f'{times[i]:g}' for i in rows)} s",
        fontsize=12,
    )
    info = FigureInfo(
        n_panels=len(rows) * nl,
        panel_titles=tuple(titles),
        color_label="current speed [m/s]",
        color_limits=(float(norm.vmin), float(norm.vmax)),
        data_range=(float(np.nanmin(speed_all)), s_max),
        times=tuple(float(times[i]) for i in rows),
        layers_z=tuple(float(z) for z in layers_z),
    )
    return fig, info


# --- the currents figure -----------------------------------------------------------------


def _streamlines(ax: Axes, x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray) -> None:
    """Streamlines of (u, v) on the grid (x, y); a uniform grid is required."""
    if x.size < 2 or y.size < 2 or not np.any(np.hypot(u, v) > 0):
        return
    ax.streamplot(
        x,
        y,
        u,
        v,
        density=1.1,
        color="k",
        linewidth=0.7,
        arrowsize=0.9,
        zorder=3,
        broken_streamlines=True,
    )


def _draw_outlines(ax: Axes, env: Environment, z_layer: float) -> None:
    """Solids' outlines in light grey: solid where the solid reaches the layer, dotted below.

    Where the seabed rises above the layer, the layer lies inside the rock: that area is
    greyed out and edged with a dashed line.
    """
    style = dict(fill=False, ec=_OUTLINE, lw=1.3, zorder=5, path_effects=_OUTLINE_HALO)
    for cyl in env.obstacles.cylinders:
        ls = "-" if cyl.height >= z_layer else ":"
        ax.add_patch(Circle(cyl.center, cyl.radius, ls=ls, **style))
    for cub in env.obstacles.cuboids:
        ls = "-" if cub.height >= z_layer else ":"
        ax.add_patch(Rectangle(cub.corner, cub.size[0], cub.size[1], ls=ls, **style))
    t = env.terrain
    if t.heights.max() > z_layer:
        top = float(t.heights.max()) + 1.0
        ax.contourf(t.x, t.y, t.heights, levels=[z_layer, top], colors=[_ROCK], zorder=4)
        ax.contour(
            t.x,
            t.y,
            t.heights,
            levels=[z_layer],
            colors=_OUTLINE,
            linewidths=1.0,
            linestyles="--",
            zorder=4,
        )


def _currents_legend_handles() -> list[Artist]:
    """Legend entries for the overlays of the currents figure."""
    halo = {"path_effects": _OUTLINE_HALO}
    return [
        Line2D([], [], color=_OUTLINE, lw=1.3, label="solid reaching the layer", **halo),
        Line2D([], [], color=_OUTLINE, lw=1.3, ls=":", label="solid below the layer", **halo),
        Patch(fc=_ROCK, ec=_OUTLINE, ls="--", label="seabed above the layer"),
        Patch(fill=False, ec="k", lw=1.2, label="domain"),
        Line2D([], [], color="k", lw=0.8, marker=">", ms=4, label="streamlines of (u, v)"),
    ]


def _cell_extent(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float]:
    """Image extent (left, right, bottom, top) [m] with pixels centred on the nodes."""
    hx = 0.5 * (x[-1] - x[0]) / max(x.size - 1, 1)
    hy = 0.5 * (y[-1] - y[0]) / max(y.size - 1, 1)
    return (float(x[0] - hx), float(x[-1] + hx), float(y[0] - hy), float(y[-1] + hy))


def _crop_index(axis: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Indices of ``axis`` covering [lo, hi] plus one node on each side where there is one."""
    inside = np.flatnonzero((axis >= lo) & (axis <= hi))
    if inside.size == 0:
        return np.arange(axis.size)
    first = max(int(inside[0]) - 1, 0)
    last = min(int(inside[-1]) + 1, axis.size - 1)
    return np.arange(first, last + 1)


def _nice_ceiling(value: float) -> float:
    """A round number ≥ ``value`` for the top of a colour scale (1, 1.2, 1.5, 2, 2.5, … ×10ⁿ)."""
    if not np.isfinite(value) or value <= 0.0:
        return 1.0
    exp = np.floor(np.log10(value))
    for m in (1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0):
        top = float(f"{m * 10.0**exp:.12g}")  # 0.6, not 0.6000000000000001
        if top >= value * (1.0 - 1e-12):
            return float(max(top, value))
    return float(value)
