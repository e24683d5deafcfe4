"""Figures of the scene: the environment (the paper's Fig. 1) and the currents (Fig. 2).

This module is the only place in :mod:`auvfleet` that imports matplotlib and cmocean.
It never touches pyplot or the global backend: every figure is a plain
:class:`matplotlib.figure.Figure` drawn by its own :class:`FigureCanvasAgg`, so nothing
leaks between calls or into the caller's interactive session. PNGs are written
atomically (a temporary file in the same folder, then :func:`os.replace`), so an
interrupted run never leaves a half-written image behind.

Frame and units follow docs/model.md ("Conventions"): ENU, z up, metres; z = z_min is
the deepest level and z = z_max the sea surface, so depth = z_max − z.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backend_bases import RendererBase
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import Colormap, LightSource, Normalize, to_rgba_array
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Rectangle
from matplotlib.text import Annotation
from matplotlib.transforms import Bbox
from mpl_toolkits.mplot3d import Axes3D, proj3d
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from numpy.typing import ArrayLike

from auvfleet.environment.environment import Environment
from auvfleet.environment.obstacles import CuboidSolid, CylinderSolid
from auvfleet.scenario.load import LoadedScenario
from auvfleet.scenario.model import Scenario
from auvfleet.viz.palette import AUV_COLOURS, CUBOID_FACE, CYLINDER_FACE, DYNAMIC

with warnings.catch_warnings():
    # cmocean 3.0 builds its colormaps with an argument matplotlib 3.11 deprecates; the
    # maps are fine, and dozens of warnings on import are only noise for our users.
    warnings.filterwarnings("ignore", "Passing 'N' to ListedColormap", DeprecationWarning)
    import cmocean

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
DPI = 120

#: Elevation and azimuth [deg] of the 3-D view: from the south-south-east, above.
VIEW_3D = (30.0, -62.0)

#: Seabed cells per side of the 3-D surface, about: a 201 × 201 grid is drawn every 4th node.
SURFACE_CELLS = 50

# Colours. Depth and speed use cmocean; the overlays are chosen to read on both the light
# (shallow) and the dark (deep) end of ``deep``.
_CYLINDER_FACE = CYLINDER_FACE
_CYLINDER_EDGE = "#7f0000"
_CUBOID_FACE = CUBOID_FACE
_CUBOID_EDGE = "#7a3b00"
_DYNAMIC = DYNAMIC
_AUV_COLOURS = AUV_COLOURS
_OUTLINE = "0.85"  # light grey, with a dark halo so it reads on light and dark colours
_OUTLINE_HALO = [patheffects.withStroke(linewidth=2.8, foreground="0.25")]
_ROCK = (0.75, 0.75, 0.75, 0.7)  # the layer lies inside the seabed
_HALO = [patheffects.withStroke(linewidth=2.5, foreground="white", alpha=0.85)]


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
    return _finish(fig, info, path)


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
    return _finish(fig, info, path)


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
    if isinstance(scenario, LoadedScenario):
        scenario = scenario.scenario
    z_top = float(env.bounds[2, 1])
    depth = z_top - env.terrain.heights
    norm = Normalize(float(np.floor(depth.min())), float(np.ceil(depth.max())))
    cmap = cmocean.cm.deep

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

    labels_3d = _draw_3d(ax3, env, scenario, norm, cmap)
    mappable, labels_2d, blockers_2d = _draw_top_view(ax2, env, scenario, norm, cmap)

    _depth_colourbar(fig, mappable, _beside(ax2, 0.012, 0.012))
    _legend_below(fig, _legend_handles(env, scenario), ncol=6, fontsize=9)
    title = f"Scenario '{scenario.name}'"
    if getattr(scenario, "description", ""):
        title += f": {scenario.description}"
    fig.suptitle(title, fontsize=12)
    ax3.set_title("3-D view (seabed coloured by depth)", fontsize=10, y=1.0)
    ax2.set_title("top view", fontsize=10)

    placer = _LabelPlacer(fig)
    _place_labels_3d(placer, ax3, env, scenario, labels_3d)
    _place_labels_2d(placer, ax2, labels_2d, blockers_2d)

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


# --- figure furniture shared by the scene figures -------------------------------------


def _beside(ax: Axes, gap: float, width: float) -> tuple[float, float, float, float]:
    """A colour bar's rectangle (figure coordinates) right of ``ax`` once its aspect is set."""
    ax.apply_aspect()
    pos = ax.get_position()
    return (pos.x1 + gap, pos.y0, width, pos.height)


def _depth_colourbar(fig: Figure, mappable, rect: tuple[float, float, float, float]):
    """The depth colour bar in ``rect``; deeper is further down, as in the water."""
    cbar = fig.colorbar(mappable, cax=fig.add_axes(rect))
    cbar.set_label("depth [m]")
    cbar.ax.invert_yaxis()
    return cbar


def _legend_below(fig: Figure, handles: Sequence[Artist], ncol: int, fontsize: float) -> None:
    """The figure's legend centred along its bottom edge, without a frame."""
    fig.legend(
        handles=handles,
        loc="lower center",
        ncol=ncol,
        frameon=False,
        fontsize=fontsize,
        bbox_to_anchor=(0.5, 0.0),
    )


# --- saving -----------------------------------------------------------------------------


def _finish(fig: Figure, info: FigureInfo, path: str | os.PathLike) -> FigureInfo:
    """Save ``fig`` atomically to ``path``, free it and return ``info`` with the path."""
    target = Path(path)
    try:
        _save_png_atomic(fig, target)
    finally:
        fig.clear()
    return replace(info, path=target)


def _save_png_atomic(fig: Figure, target: Path) -> None:
    """Write ``fig`` as PNG to a temporary sibling of ``target``, then rename it over."""
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(target.name + ".tmp")
    try:
        fig.savefig(tmp, format="png", dpi=DPI)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


# --- the environment figure ----------------------------------------------------------------


def _draw_3d(
    ax: Axes3D, env: Environment, scenario: Scenario, norm: Normalize, cmap: Colormap
) -> list:
    """Seabed, solids, AUV starts/goals and moving obstacles' starts in 3-D.

    The seabed and the solids are one polygon collection, so matplotlib's painter's sort
    orders every face by its own depth: a seamount in front of a solid hides the solid's
    foot, and the solid hides the seabed behind it. (Separate collections are sorted as a
    whole, which draws a solid either entirely in front of or entirely behind the seabed.)

    Returns the labels still to be placed, as ``(text, anchor (x, y, z), kind)``.
    """
    (x0, x1), (y0, y1), (z0, z1) = env.bounds
    verts, colours = _seabed_faces(env, norm, cmap)
    edges = colours.copy()  # edges in the face colour: no hairline seams between faces
    floor = env.terrain.height
    labels: list = []
    for solids, face, edge, make in (
        (env.obstacles.cylinders, _CYLINDER_FACE, _CYLINDER_EDGE, _cylinder_faces),
        (env.obstacles.cuboids, _CUBOID_FACE, _CUBOID_EDGE, _cuboid_faces),
    ):
        for solid in solids:
            walls, lid = make(solid, floor)
            wall_colours = _lambert(walls, face)
            verts += [*walls, lid]
            colours = np.vstack([colours, wall_colours, _lambert([lid], face)])
            edges = np.vstack([edges, wall_colours, to_rgba_array(edge)])
            labels.append((solid.name, (*_footprint_centre(solid), solid.height), "solid"))
    coll = Poly3DCollection(verts, facecolors=colours, edgecolors=edges, linewidths=0.3)
    coll.set_zorder(1)
    # No autoscaling: the limits are set below, and autoscaling faces of unequal vertex
    # counts reads the padding of the face array (matplotlib 3.11).
    ax.add_collection3d(coll, autolim=False)

    # AUVs: start o and goal *, with a dotted drop line to the seabed to show their height.
    for i, auv in enumerate(scenario.auvs):
        col = _AUV_COLOURS[i % len(_AUV_COLOURS)]
        for p, marker, size in ((auv.start, "o", 60), (auv.goal, "*", 180)):
            zb = float(floor(np.array(p[:2])))
            ax.plot([p[0], p[0]], [p[1], p[1]], [zb, p[2]], color="k", lw=0.8, ls=":", zorder=8)
            ax.scatter(
                [p[0]],
                [p[1]],
                [p[2]],
                marker=marker,
                s=size,
                c=col,
                edgecolors="k",
                linewidths=0.8,
                depthshade=False,
                zorder=9,
            )
            labels.append((auv.name, tuple(p), "marker"))

    dyn = env.dynamic
    if len(dyn):
        ax.scatter(
            dyn.starts[:, 0],
            dyn.starts[:, 1],
            dyn.starts[:, 2],
            marker="o",
            s=45,
            c=_DYNAMIC,
            edgecolors="k",
            linewidths=0.6,
            depthshade=False,
            zorder=9,
        )

    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_zlim(z0, z1)
    ax.set_box_aspect((x1 - x0, y1 - y0, 1.4 * (z1 - z0)), zoom=1.15)
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")
    ax.set_zlabel(f"z (up) [m]; surface z = {z1:g}")
    ax.view_init(elev=VIEW_3D[0], azim=VIEW_3D[1])
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.pane.set_alpha(0.15)
    return labels


def _seabed_faces(env: Environment, norm: Normalize, cmap: Colormap) -> tuple[list, np.ndarray]:
    """Quads of the decimated seabed and their hill-shaded depth colours (n, 4)."""
    terrain = env.terrain
    z1 = float(env.bounds[2, 1])
    s = max(1, round(max(terrain.x.size, terrain.y.size) / SURFACE_CELLS))
    # Keep the last row and column so the surface reaches the domain's edge.
    ix = np.unique(np.r_[np.arange(0, terrain.x.size, s), terrain.x.size - 1])
    iy = np.unique(np.r_[np.arange(0, terrain.y.size, s), terrain.y.size - 1])
    gx, gy = np.meshgrid(terrain.x[ix], terrain.y[iy])
    h = terrain.heights[np.ix_(iy, ix)]
    # Hill shading on top of the depth colours makes the relief readable in 3-D.
    light = LightSource(azdeg=315, altdeg=45)
    dx = float(gx[0, 1] - gx[0, 0])
    rgb = light.shade(z1 - h, cmap=cmap, norm=norm, blend_mode="soft", vert_exag=0.3, dx=dx)
    corners = np.stack([gx, gy, h], axis=-1)
    quads = np.stack(
        [corners[:-1, :-1], corners[:-1, 1:], corners[1:, 1:], corners[1:, :-1]], axis=2
    ).reshape(-1, 4, 3)
    colours = 0.25 * (rgb[:-1, :-1] + rgb[:-1, 1:] + rgb[1:, 1:] + rgb[1:, :-1])
    return list(quads), colours.reshape(-1, 4)


def _lambert(faces: Sequence[np.ndarray], colour: str) -> np.ndarray:
    """Colours (n, 4) of flat faces lit from the south-west and above (Lambert + ambient)."""
    light = np.array([-1.0, -0.6, 1.0])
    light /= np.linalg.norm(light)
    out = np.empty((len(faces), 4))
    base = to_rgba_array(colour)[0]
    for k, f in enumerate(faces):
        n = np.cross(f[1] - f[0], f[2] - f[0])
        n /= max(np.linalg.norm(n), 1e-12)
        out[k, :3] = base[:3] * (0.5 + 0.5 * max(float(n @ light), 0.0))
        out[k, 3] = 1.0
    return out


def _footprint_centre(solid: CylinderSolid | CuboidSolid) -> tuple[float, float]:
    """Centre (x, y) of a solid's footprint [m]."""
    if isinstance(solid, CylinderSolid):
        return float(solid.center[0]), float(solid.center[1])
    return solid.corner[0] + solid.size[0] / 2, solid.corner[1] + solid.size[1] / 2


def _wall_levels(bottom: np.ndarray, top: float, band: float = 8.0) -> np.ndarray:
    """Heights (n_bands + 1, n) splitting walls from ``bottom`` (n,) to ``top`` in bands.

    Short bands keep the painter's sort right where a wall meets the seabed.
    """
    n_bands = max(1, int(np.ceil((top - float(bottom.min())) / band)))
    t = np.linspace(0.0, 1.0, n_bands + 1)[:, None]
    return bottom[None, :] + t * (top - bottom[None, :])


def _walls(px: np.ndarray, py: np.ndarray, bottom: np.ndarray, top: float) -> list[np.ndarray]:
    """Wall quads along the closed-or-open polyline (px, py) from ``bottom`` up to ``top``."""
    z = _wall_levels(bottom, top)
    faces = []
    for b in range(z.shape[0] - 1):
        for k in range(px.size - 1):
            faces.append(
                np.array(
                    [
                        (px[k], py[k], z[b, k]),
                        (px[k + 1], py[k + 1], z[b, k + 1]),
                        (px[k + 1], py[k + 1], z[b + 1, k + 1]),
                        (px[k], py[k], z[b + 1, k]),
                    ]
                )
            )
    return faces


def _cylinder_faces(
    cyl: CylinderSolid, floor: Callable, n: int = 36
) -> tuple[list[np.ndarray], np.ndarray]:
    """Walls (bottom on the seabed) and lid of a vertical cylinder."""
    a = np.linspace(0.0, 2.0 * np.pi, n + 1)
    px = cyl.center[0] + cyl.radius * np.cos(a)
    py = cyl.center[1] + cyl.radius * np.sin(a)
    bottom = np.minimum(floor(np.stack([px, py], axis=-1)), cyl.height)
    lid = np.stack([px[:-1], py[:-1], np.full(n, float(cyl.height))], axis=-1)
    return _walls(px, py, bottom, cyl.height), lid


def _cuboid_faces(
    cub: CuboidSolid, floor: Callable, n_edge: int = 5
) -> tuple[list[np.ndarray], np.ndarray]:
    """Walls (bottom on the seabed) and lid of an axis-aligned box."""
    x0, y0 = cub.corner
    x1, y1 = x0 + cub.size[0], y0 + cub.size[1]
    corners = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)])
    t = np.linspace(0.0, 1.0, n_edge + 1)[:-1]
    ring = np.vstack([*(a + t[:, None] * (b - a) for a, b in pairwise(corners)), corners[-1:]])
    bottom = np.minimum(floor(ring), cub.height)
    lid = np.column_stack([corners[:-1], np.full(4, float(cub.height))])
    return _walls(ring[:, 0], ring[:, 1], bottom, cub.height), lid


def _draw_top_view(
    ax: Axes, env: Environment, scenario: Scenario, norm: Normalize, cmap: Colormap
) -> tuple[Any, list[_Label], list[Artist]]:
    """Depth contours, solids' footprints, seamount tops, AUVs and moving obstacles.

    Returns the filled contours (for the colour bar), the labels still to be placed and the
    artists those labels must keep clear of.
    """
    terrain = env.terrain
    (x0, x1), (y0, y1), (_, z1) = env.bounds
    depth = z1 - terrain.heights
    levels = _depth_levels(norm.vmin, norm.vmax)
    filled = ax.contourf(terrain.x, terrain.y, depth, levels=levels, cmap=cmap, norm=norm)
    ax.contour(terrain.x, terrain.y, depth, levels=levels, colors="k", linewidths=0.35, alpha=0.45)
    labels: list[_Label] = []
    blockers: list = []

    for solid in env.obstacles.cylinders + env.obstacles.cuboids:
        if isinstance(solid, CylinderSolid):
            patch = Circle(solid.center, solid.radius, fc=_CYLINDER_FACE, ec=_CYLINDER_EDGE)
        else:
            patch = Rectangle(solid.corner, *solid.size, fc=_CUBOID_FACE, ec=_CUBOID_EDGE)
        patch.set(lw=1.2, alpha=0.9, zorder=4)
        ax.add_patch(patch)
        blockers.append(patch)
        text = f"{solid.name}\ntop {z1 - solid.height:g} m deep"
        labels.append(_Label(text, _footprint_centre(solid), "solid", patch))

    for mount in getattr(scenario, "seamounts", ()):
        top = float(terrain.height(np.array(mount.center)))
        (mark,) = ax.plot(
            *mount.center, marker="^", ms=8, mfc="w", mec="k", mew=1.0, ls="", zorder=5
        )
        blockers.append(mark)
        labels.append(_Label(f"{z1 - top:.0f} m", tuple(mount.center), "seamount", None, 7))

    dyn = env.dynamic
    for k in range(len(dyn)):
        wps = dyn.waypoints[k, : dyn.waypoint_counts[k]]
        cycle = np.vstack([dyn.starts[k], wps, wps[:1]])
        ax.plot(cycle[:, 0], cycle[:, 1], ls="--", lw=1.3, color=_DYNAMIC, zorder=6)
        (mark,) = ax.plot(
            wps[:, 0], wps[:, 1], ls="", marker="x", ms=6, mew=1.5, color=_DYNAMIC, zorder=6
        )
        blockers.append(mark)
        disc = Circle(dyn.starts[k, :2], dyn.radii[k], fc=_DYNAMIC, ec="k", lw=0.8, zorder=7)
        ax.add_patch(disc)
        blockers.append(disc)
        labels.append(_Label(dyn.names[k], tuple(dyn.starts[k, :2]), "marker", None, 7.5))

    for i, auv in enumerate(scenario.auvs):
        col = _AUV_COLOURS[i % len(_AUV_COLOURS)]
        for p, marker, ms in ((auv.start, "o", 8), (auv.goal, "*", 14)):
            (mark,) = ax.plot(p[0], p[1], marker, ms=ms, mfc=col, mec="k", zorder=9)
            blockers.append(mark)
            labels.append(_Label(auv.name, tuple(p[:2]), "marker"))

    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="k", lw=1.0, zorder=3))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")
    return filled, labels, blockers


# --- labels that keep clear of each other -------------------------------------------------


@dataclass
class _Label:
    """A label to place: its text, anchor (data coordinates), kind and font size.

    ``kind`` is "marker" (beside a point), "solid" (inside ``patch`` if it fits, else
    beside it) or "seamount" (below a marker first).
    """

    text: str
    anchor: tuple[float, ...]
    kind: str
    patch: Any = None
    size: float = 8.0


# Offsets [points] tried around a marker, in order of preference.
_MARKER_OFFSETS = ((7, 4), (7, -4), (-7, 4), (-7, -4), (0, 9), (0, -9), (10, 0), (-10, 0))
_BELOW_OFFSETS = ((0, -8), (0, 9), (9, 0), (-9, 0), (8, -6), (-8, -6))


class _LabelPlacer:
    """Greedy label placement: each label goes where it overlaps least with what is drawn.

    Overlap is measured between display-space bounding boxes of the labels already placed,
    the artists registered as blockers, and the candidate positions of the new label; a
    label is also kept inside its axes.
    """

    def __init__(self, fig: Figure):
        self.renderer = fig.canvas.get_renderer()
        self.taken: list[Bbox] = []
        self.points: list[tuple[float, float]] = []  # marker centres [px]

    def block(self, bbox: Bbox) -> None:
        """Keep later labels off ``bbox`` (display coordinates)."""
        self.taken.append(bbox)

    def block_artist(self, artist: Artist) -> None:
        """Keep later labels off an artist's extent (markers by their size)."""
        if isinstance(artist, Line2D):
            pts = artist.get_transform().transform(artist.get_xydata())
            r = 0.5 * artist.get_markersize() * self.renderer.points_to_pixels(1.0) + 1.0
            for px, py in pts:
                self.block_point(px, py, r)
        else:
            self.block(artist.get_window_extent(self.renderer))

    def block_point(self, px: float, py: float, radius: float) -> None:
        """Keep later labels off a marker of ``radius`` [px] at (px, py) [px]."""
        self.block(Bbox.from_extents(px - radius, py - radius, px + radius, py + radius))
        self.points.append((px, py))

    def place(
        self,
        ax: Axes,
        label: _Label,
        xy: tuple[float, float],
        candidates: Sequence[tuple[float, float]],
        own: Bbox | None = None,
    ) -> Annotation:
        """Annotate ``ax`` at ``xy`` (its data coordinates) at the best candidate offset.

        ``candidates`` are offsets (dx, dy) [points]; (0, 0) centres the label on ``xy``
        and is accepted only inside the bounding box ``own`` (a solid's footprint), which
        the other offsets must keep clear of.
        """
        ann = ax.annotate(
            label.text,
            xy,
            xytext=(0, 0),
            textcoords="offset points",
            fontsize=label.size,
            zorder=12,
            path_effects=_HALO,
            annotation_clip=False,
            ha="center",
            va="center",
            linespacing=1.0,
        )
        bounds = ax.get_window_extent(self.renderer)
        anchor = ax.transData.transform(xy)
        others = np.array([p for p in self.points if np.hypot(*(np.subtract(p, anchor))) > 0.5])
        best, best_cost = None, np.inf
        for dx, dy in candidates:
            ann.set_position((dx, dy))
            ann.set_ha("left" if dx > 0 else "right" if dx < 0 else "center")
            ann.set_va("bottom" if dy > 0 else "top" if dy < 0 else "center")
            box = ann.get_window_extent(self.renderer).padded(1.5)
            cost = sum(_overlap(box, t) for t in self.taken) + 4.0 * _outside(box, bounds)
            if own is not None:
                cost += 4.0 * _outside(box, own) if (dx, dy) == (0, 0) else _overlap(box, own)
            elif (dx, dy) == (0, 0):
                cost = np.inf
            # A label nearer to another marker than to its own would name the wrong one.
            centre = np.array([0.5 * (box.x0 + box.x1), 0.5 * (box.y0 + box.y1)])
            if others.size and np.min(np.hypot(*(others - centre).T)) < np.hypot(
                *(anchor - centre)
            ):
                cost += 100.0
            if cost < best_cost:
                best, best_cost = (dx, dy, box), cost
            if cost == 0.0:
                break
        dx, dy, box = best
        ann.set_position((dx, dy))
        ann.set_ha("left" if dx > 0 else "right" if dx < 0 else "center")
        ann.set_va("bottom" if dy > 0 else "top" if dy < 0 else "center")
        self.block(box)
        return ann


def _overlap(a: Bbox, b: Bbox) -> float:
    """Area [px²] shared by two boxes."""
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return max(w, 0.0) * max(h, 0.0)


def _outside(a: Bbox, bounds: Bbox) -> float:
    """Area [px²] of ``a`` outside ``bounds``."""
    return a.width * a.height - _overlap(a, bounds)


def _edge_offsets(own: Bbox, renderer: RendererBase, gap: float = 3.0) -> list[tuple[float, float]]:
    """Offsets [points] from a footprint's centre to just outside its four sides."""
    half_w = 0.5 * own.width / renderer.points_to_pixels(1.0) + gap
    half_h = 0.5 * own.height / renderer.points_to_pixels(1.0) + gap
    return [(0, half_h), (0, -half_h), (half_w, 0), (-half_w, 0)]


def _place_labels_2d(
    placer: _LabelPlacer, ax: Axes, labels: list[_Label], blockers: list[Artist]
) -> None:
    """Place the top view's labels clear of its markers, footprints and each other."""
    ax.apply_aspect()
    own = {
        id(lab.patch): lab.patch.get_window_extent(placer.renderer)
        for lab in labels
        if lab.patch is not None
    }
    for artist in blockers:
        if id(artist) not in own:
            placer.block_artist(artist)
    # Footprint labels first (inside their footprint where they fit), then the rest.
    for lab in sorted(labels, key=lambda lab: lab.kind != "solid"):
        if lab.kind == "solid":
            box = own[id(lab.patch)]
            placer.place(ax, lab, lab.anchor, [(0, 0), *_edge_offsets(box, placer.renderer)], box)
            placer.block(box)
        else:
            offsets = _BELOW_OFFSETS if lab.kind == "seamount" else _MARKER_OFFSETS
            placer.place(ax, lab, lab.anchor, offsets)


def _place_labels_3d(
    placer: _LabelPlacer, ax: Axes3D, env: Environment, scenario: Scenario, labels: list
) -> None:
    """Place the 3-D view's labels at the projected anchors, clear of markers and each other.

    The labels are 2-D annotations at the projection of their 3-D anchor, as matplotlib's
    own 3-D text is; the view is fixed by then, so they stay on their anchors.
    """
    ax.apply_aspect()
    proj = ax.get_proj()

    def to_2d(points: ArrayLike) -> np.ndarray:
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        x, y, _ = proj3d.proj_transform(p[:, 0], p[:, 1], p[:, 2], proj)
        return np.column_stack([x, y])

    pix = placer.renderer.points_to_pixels(1.0)
    points = [p for lab in labels if lab[2] == "marker" for p in [lab[1]]]
    points += [tuple(s) for s in env.dynamic.starts]
    for px, py in ax.transData.transform(to_2d(points)) if points else ():
        placer.block_point(px, py, 6.0 * pix)
    for text, anchor, kind in labels:
        lab = _Label(text, anchor, kind, size=8.0)
        xy = tuple(to_2d(anchor)[0])
        if kind == "solid":
            placer.place(ax, lab, xy, ((0, 6), (8, 4), (-8, 4), (0, -8)))
        else:
            placer.place(ax, lab, xy, _MARKER_OFFSETS)


def _legend_handles(env: Environment, scenario: Scenario) -> list[Artist]:
    """Legend entries for the symbols of the environment figure."""
    handles = [
        Patch(fc=_CYLINDER_FACE, ec=_CYLINDER_EDGE, label="cylinder (sonar zone)"),
        Patch(fc=_CUBOID_FACE, ec=_CUBOID_EDGE, label="cuboid (reef)"),
        Line2D([], [], ls="", marker="^", ms=8, mfc="w", mec="k", label="seamount top (depth)"),
        Line2D([], [], ls="", marker="o", ms=8, mfc="0.8", mec="k", label="AUV start"),
        Line2D([], [], ls="", marker="*", ms=13, mfc="0.8", mec="k", label="AUV goal"),
    ]
    if len(env.dynamic):
        handles += [
            Line2D(
                [],
                [],
                ls="",
                marker="o",
                ms=8,
                mfc=_DYNAMIC,
                mec="k",
                label="moving obstacle start",
            ),
            Line2D(
                [], [], ls="--", marker="x", color=_DYNAMIC, label="moving obstacle waypoint cycle"
            ),
        ]
    for i, auv in enumerate(scenario.auvs):
        col = _AUV_COLOURS[i % len(_AUV_COLOURS)]
        handles.append(Patch(fc=col, ec="k", label=auv.name))
    return handles


def _depth_levels(lo: float, hi: float) -> np.ndarray:
    """Contour levels at a round spacing covering [lo, hi] [m]."""
    span = max(hi - lo, 1e-9)
    step = next(s for s in (1, 2, 2.5, 5, 10, 20, 25, 50, 100, 200, 500) if span / s <= 16)
    return np.arange(np.floor(lo / step) * step, hi + step, step)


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
