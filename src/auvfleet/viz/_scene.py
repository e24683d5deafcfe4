"""The scene, drawn the same in every figure: seabed, solids, AUVs and moving obstacles.

- :func:`draw_top_view`: filled depth contours, the solids' footprints, the seamount
  tops, the AUVs' starts and goals and the moving obstacles' waypoint cycles, with
  :func:`draw_threat_bands` around the solids and :func:`widen_to_show` for what leaves
  the domain;
- :func:`draw_3d`: the hill-shaded seabed and the solids as bodies from the seabed to
  their tops, one polygon collection; :func:`plot_3d_track` draws a path or track over it,
  dotted where the seabed or a solid hides it from the viewer;
- :func:`scene_legend_handles`: the legend entries of those symbols.

Depth is coloured with cmocean ``deep`` on the scale of :func:`depth_scale`. An AUV has
the colour of its index in the scenario's ``auvs`` list (:mod:`auvfleet.viz.palette`).
Frame and units follow docs/model.md ("Conventions"): ENU, z up, metres; z = z_min is the
deepest level and z = z_max the sea surface, so depth = z_max − z.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from itertools import pairwise
from typing import Any

import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.colors import Colormap, LightSource, Normalize, to_rgba_array
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyBboxPatch, Patch, Rectangle
from mpl_toolkits.mplot3d import Axes3D
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from numpy.typing import ArrayLike

from auvfleet.environment.environment import Environment
from auvfleet.environment.obstacles import CuboidSolid, CylinderSolid
from auvfleet.scenario.model import Scenario
from auvfleet.viz._figure import PATH_HALO, cmocean
from auvfleet.viz._labels import Label
from auvfleet.viz.palette import AUV_COLOURS, CUBOID_FACE, CYLINDER_FACE, DYNAMIC

__all__ = [
    "COLOURBAR_3D",
    "depth_scale",
    "draw_3d",
    "draw_threat_bands",
    "draw_top_view",
    "eye_of",
    "hidden_from",
    "plot_3d_track",
    "scene_legend_handles",
    "solid_legend_handles",
    "widen_to_show",
]

#: Elevation and azimuth [deg] of the 3-D view: from the south-south-east, above.
VIEW_3D = (30.0, -62.0)
#: Seabed cells per side of the 3-D surface, about: a 201 × 201 grid is drawn every 4th node.
SURFACE_CELLS = 50
#: Where a 3-D view alone in its figure puts its depth colour bar (figure coordinates).
COLOURBAR_3D = (0.87, 0.22, 0.018, 0.6)

# Edges of the solids' faces (cmocean colours the depth; the faces are the palette's).
_CYLINDER_EDGE = "#7f0000"
_CUBOID_EDGE = "#7a3b00"


def depth_scale(env: Environment) -> tuple[Normalize, Colormap]:
    """The depth colour scale of every figure: whole metres, cmocean ``deep``."""
    depth = float(env.bounds[2, 1]) - env.terrain.heights
    norm = Normalize(float(np.floor(depth.min())), float(np.ceil(depth.max())))
    return norm, cmocean.cm.deep


# --- the top view ------------------------------------------------------------------------


def draw_top_view(
    ax: Axes, env: Environment, scenario: Scenario, norm: Normalize, cmap: Colormap
) -> tuple[Any, list[Label], list[Artist]]:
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
    labels: list[Label] = []
    blockers: list = []

    for solid in env.obstacles.cylinders + env.obstacles.cuboids:
        if isinstance(solid, CylinderSolid):
            patch = Circle(solid.center, solid.radius, fc=CYLINDER_FACE, ec=_CYLINDER_EDGE)
        else:
            patch = Rectangle(solid.corner, *solid.size, fc=CUBOID_FACE, ec=_CUBOID_EDGE)
        patch.set(lw=1.2, alpha=0.9, zorder=4)
        ax.add_patch(patch)
        blockers.append(patch)
        text = f"{solid.name}\ntop {z1 - solid.height:g} m deep"
        labels.append(Label(text, _footprint_centre(solid), "solid", patch))

    for mount in getattr(scenario, "seamounts", ()):
        top = float(terrain.height(np.array(mount.center)))
        (mark,) = ax.plot(
            *mount.center, marker="^", ms=8, mfc="w", mec="k", mew=1.0, ls="", zorder=5
        )
        blockers.append(mark)
        labels.append(Label(f"{z1 - top:.0f} m", tuple(mount.center), "seamount", None, 7))

    dyn = env.dynamic
    for k in range(len(dyn)):
        wps = dyn.waypoints[k, : dyn.waypoint_counts[k]]
        cycle = np.vstack([dyn.starts[k], wps, wps[:1]])
        ax.plot(cycle[:, 0], cycle[:, 1], ls="--", lw=1.3, color=DYNAMIC, zorder=6)
        (mark,) = ax.plot(
            wps[:, 0], wps[:, 1], ls="", marker="x", ms=6, mew=1.5, color=DYNAMIC, zorder=6
        )
        blockers.append(mark)
        disc = Circle(dyn.starts[k, :2], dyn.radii[k], fc=DYNAMIC, ec="k", lw=0.8, zorder=7)
        ax.add_patch(disc)
        blockers.append(disc)
        labels.append(Label(dyn.names[k], tuple(dyn.starts[k, :2]), "marker", None, 7.5))

    for i, auv in enumerate(scenario.auvs):
        col = AUV_COLOURS[i % len(AUV_COLOURS)]
        for p, marker, ms in ((auv.start, "o", 8), (auv.goal, "*", 14)):
            (mark,) = ax.plot(p[0], p[1], marker, ms=ms, mfc=col, mec="k", zorder=9)
            blockers.append(mark)
            labels.append(Label(auv.name, tuple(p[:2]), "marker"))

    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="k", lw=1.0, zorder=3))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")
    return filled, labels, blockers


def _depth_levels(lo: float, hi: float) -> np.ndarray:
    """Contour levels at a round spacing covering [lo, hi] [m]."""
    span = max(hi - lo, 1e-9)
    step = next(s for s in (1, 2, 2.5, 5, 10, 20, 25, 50, 100, 200, 500) if span / s <= 16)
    return np.arange(np.floor(lo / step) * step, hi + step, step)


def draw_threat_bands(ax: Axes, env: Environment, delta: float) -> None:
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


def widen_to_show(ax: Axes, env: Environment, points: Sequence[ArrayLike]) -> None:
    """Widen a top view's limits (set to the domain) to show the ``points`` outside it.

    Parameters
    ----------
    ax : Axes
        The top view.
    env : Environment
        Its scene.
    points : sequence of array_like, shape (n, 2)
        Positions (x, y) [m]: the paths, tracks or markers the view must show.
    """
    pts = [np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in points if np.size(p)]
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


# --- the 3-D view ------------------------------------------------------------------------


def draw_3d(
    ax: Axes3D,
    env: Environment,
    scenario: Scenario,
    norm: Normalize,
    cmap: Colormap,
    zoom: float = 1.15,
) -> list:
    """Seabed, solids, AUV starts/goals and moving obstacles' starts in 3-D.

    ``zoom`` scales the box in its axes (matplotlib's ``set_box_aspect``); the box keeps
    the domain's proportions, its height stretched 1.4 times.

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
        (env.obstacles.cylinders, CYLINDER_FACE, _CYLINDER_EDGE, _cylinder_faces),
        (env.obstacles.cuboids, CUBOID_FACE, _CUBOID_EDGE, _cuboid_faces),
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
        col = AUV_COLOURS[i % len(AUV_COLOURS)]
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
            c=DYNAMIC,
            edgecolors="k",
            linewidths=0.6,
            depthshade=False,
            zorder=9,
        )

    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_zlim(z0, z1)
    ax.set_box_aspect((x1 - x0, y1 - y0, 1.4 * (z1 - z0)), zoom=zoom)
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


def plot_3d_track(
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
    hidden = hidden_from(env, pts, eye)
    shown = pts.copy()
    shown[~_grow(~hidden)] = np.nan  # the two styles share the samples where they meet
    (line,) = ax.plot(*shown.T, color=col, lw=2.0, zorder=8.5, path_effects=PATH_HALO)
    line.set_gid(gid)
    if hidden.any():
        behind = pts.copy()
        behind[~_grow(hidden)] = np.nan
        (dots,) = ax.plot(*behind.T, color=col, lw=1.5, ls=(0, (1, 1.6)), zorder=8.4)
        dots.set_gid(gid_hidden)


def eye_of(ax: Axes3D) -> np.ndarray:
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


def hidden_from(
    env: Environment, points: np.ndarray, eye: np.ndarray, step: float = 0.5
) -> np.ndarray:
    """Which ``points`` (n, 3) the seabed or a static solid hides from ``eye`` (see :func:`eye_of`).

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


# --- the legend ---------------------------------------------------------------------------


def solid_legend_handles() -> list[Artist]:
    """Legend entries for the two kinds of solid."""
    return [
        Patch(fc=CYLINDER_FACE, ec=_CYLINDER_EDGE, label="cylinder (sonar zone)"),
        Patch(fc=CUBOID_FACE, ec=_CUBOID_EDGE, label="cuboid (reef)"),
    ]


def scene_legend_handles(
    env: Environment, scenario: Scenario, *, top_view: bool = True, auv_patches: bool = True
) -> list[Artist]:
    """Legend entries for the symbols of the scene.

    Parameters
    ----------
    env : Environment
        The scene drawn (its moving obstacles, if any, get entries).
    scenario : Scenario
        Its AUVs.
    top_view : bool
        False leaves out what only the top view draws: the seamount tops and the moving
        obstacles' waypoint cycles.
    auv_patches : bool
        False leaves out the colour patch of every AUV (for figures whose paths or tracks
        name the AUVs instead).

    Returns
    -------
    list of Artist
        Solids, seamount tops, AUV start and goal, moving obstacles, AUV colours.
    """
    handles = solid_legend_handles()
    if top_view:
        handles.append(
            Line2D([], [], ls="", marker="^", ms=8, mfc="w", mec="k", label="seamount top (depth)")
        )
    handles += [
        Line2D([], [], ls="", marker="o", ms=8, mfc="0.8", mec="k", label="AUV start"),
        Line2D([], [], ls="", marker="*", ms=13, mfc="0.8", mec="k", label="AUV goal"),
    ]
    if len(env.dynamic):
        handles.append(
            Line2D(
                [],
                [],
                ls="",
                marker="o",
                ms=8,
                mfc=DYNAMIC,
                mec="k",
                label="moving obstacle start",
            )
        )
        if top_view:
            handles.append(
                Line2D(
                    [],
                    [],
                    ls="--",
                    marker="x",
                    color=DYNAMIC,
                    label="moving obstacle waypoint cycle",
                )
            )
    if auv_patches:
        for i, auv in enumerate(scenario.auvs):
            handles.append(Patch(fc=AUV_COLOURS[i % len(AUV_COLOURS)], ec="k", label=auv.name))
    return handles
