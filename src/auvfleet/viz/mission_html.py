"""The mission viewer: ``mission.html`` (and ``plan.html``), one self-contained plotly page.

:func:`view_folder` reads a result folder back (:mod:`auvfleet.io.result_folder`: the
files alone, no scenario) and writes one HTML file that opens offline — plotly's
JavaScript is embedded — in any browser:

- the seabed as a surface (a triangle mesh) coloured by depth (cmocean ``deep``, as in
  the PNGs), the solids (cylinders and cuboids from below the seabed to their tops);
- per AUV, in its colour of every auvfleet figure, the global path (dashed) and the
  executed track; hovering a track shows AUV, t, depth, speed and altitude (and latitude,
  longitude in a geo scenario); one legend entry per AUV toggles all of its traces;
- the moving obstacles as spheres of their true radius, with their tracks (and a marker
  where a sphere would be too small to see, e.g. a 20 m boat in a 30 km sea);
- a time bar (play / pause and a slider, :func:`~auvfleet.viz.viewer_parts.time_controls`)
  that moves every AUV and obstacle together; a step redraws the moving traces only, not
  plotly's whole figure (``viewer_controls.js`` says how);
- the current of each layer as arrows (cones at the layer's height, at t = 0), hidden
  until chosen in the "currents" menu or the legend.

A folder with ``plan.json`` only gives ``plan.html``: the planned paths (over the seabed
and solids when ``environment.json`` and ``environment.npz`` are there), no time bar.

Size and drawing time. plotly's JavaScript is about 4.8 MB; the rest stays small by
decimation, and every slider step draws the whole 3-D scene again (WebGL has no layer
that keeps the still parts), in software in a browser without a GPU:

- the seabed (a triangle mesh) has at most :data:`MAX_SURFACE` × :data:`MAX_SURFACE`
  nodes: every k-th node of the terrain grid along each axis, k = ceil((n − 1) /
  (MAX_SURFACE − 1)), the last row and column kept (the default 201 × 201 grid: every
  4th node, 51 × 51 nodes, 5,000 triangles);
- the slider has at most :data:`MAX_FRAMES` frames: one every s-th sample of the
  mission's trace, s = ceil((samples − 1) / (MAX_FRAMES − 1)), and the last one (the
  default mission: a frame every 1 s, every other step of 0.5 s); a frame holds the AUVs' and
  obstacles' positions at that step exactly as ``trajectories.csv`` / ``obstacles.csv``
  give them (an AUV that has arrived stays at its last row);
- a track shows at most :data:`MAX_TRACK_POINTS` points per AUV (every s-th row and the
  last); a sphere is an opaque icosphere of 42 vertices (a transparent one would make
  plotly draw the scene's other objects once more at every step); at most
  :data:`MAX_ARROWS` × :data:`MAX_ARROWS` arrows per current layer; coordinates are
  rounded to 1 cm.

The default mission's ``mission.html`` is about 5.6 MB (``benchmarks/bench_viewer.py``).
Frame and units follow docs/model.md: ENU, z up, metres, seconds; depth = z_surface − z.
"""

from __future__ import annotations

import math
from html import escape as html_escape
from pathlib import Path
from typing import Any

import numpy as np
import plotly.io as pio

from auvfleet.io.atomic import write_text_atomic
from auvfleet.io.result_folder import (
    EnvironmentData,
    FolderError,
    MissionFolder,
    PlanFolder,
    read_mission_folder,
    read_plan_folder,
)
from auvfleet.scenario.geo import document_frame
from auvfleet.viz.palette import AUV_COLOURS as _AUV_COLOURS
from auvfleet.viz.palette import DYNAMIC as _DYNAMIC
from auvfleet.viz.viewer_parts import (
    colourscale,
    current_menu,
    frame_label,
    icosphere,
    rounded,
    scene_layout,
    solid_traces,
    time_controls,
    webgl_setup,
)

__all__ = [
    "DIV_ID",
    "MAX_ARROWS",
    "MAX_FRAMES",
    "MAX_SURFACE",
    "MAX_TRACK_POINTS",
    "FolderError",
    "frame_steps",
    "mission_figure",
    "plan_figure",
    "view_folder",
    "write_html",
]

#: Seabed surface nodes per side, at most (drawn again at every slider step: the
#: default 201 × 201 grid every 4th node, which departs from the full grid little more
#: than every 2nd node does, see docs/decisions.md).
MAX_SURFACE = 60
#: Slider frames, at most.
MAX_FRAMES = 150
#: Points drawn per executed track, at most.
MAX_TRACK_POINTS = 1500
#: A moving obstacle whose radius is below the domain's span / TINY_SPHERE also gets a
#: marker (its sphere would be a pixel or less).
TINY_SPHERE = 300.0
#: Current arrows per side of a layer, at most.
MAX_ARROWS = 12
#: The page's bottom margin [px], where the time bar stands.
_TIME_BAR_PX = 48
_GL_RATIO = {"plotGlPixelRatio": 1}
_GL_RATIO_JSON = '"plotGlPixelRatio": 1'
#: The id of the plot's ``<div>`` (what a script or test finds the figure by).
DIV_ID = "auvfleet-mission"


def view_folder(folder: str | Path, out: str | Path | None = None) -> Path:
    """Write the viewer page of a result folder; returns the file written.

    Parameters
    ----------
    folder : path
        A folder ``auvfleet run`` wrote (``result.json`` and the files beside it): gives
        ``mission.html``; or one holding ``plan.json`` (``auvfleet plan``): ``plan.html``.
    out : path, optional
        The file to write (default ``folder/mission.html`` or ``folder/plan.html``).

    Raises
    ------
    FolderError
        A needed file missing or unreadable (one line, naming it).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FolderError(f"{folder}: not a directory")
    if (folder / "result.json").is_file():
        fig = mission_figure(read_mission_folder(folder))
        default = "mission.html"
    else:
        fig = plan_figure(read_plan_folder(folder))
        default = "plan.html"
    target = folder / default if out is None else Path(out)
    write_html(target, fig)
    return target


def write_html(path: str | Path, fig: dict[str, Any]) -> None:
    """Write ``fig`` (a plotly figure as a dict) as a self-contained HTML page, atomically.

    A figure with ``frames`` (:func:`mission_figure`) gets the time bar of
    :func:`~auvfleet.viz.viewer_parts.time_controls` for them, not plotly's animation;
    every page gets :func:`~auvfleet.viz.viewer_parts.webgl_setup` (no multisampling
    where WebGL is drawn in software).

    Raises
    ------
    FolderError
        When the target cannot be written.
    """
    frames = fig.get("frames") or []
    steps, controls = time_controls(frames, fig["frame_every"]) if frames else ("", None)
    html = pio.to_html(
        {"data": fig["data"], "layout": fig["layout"]},
        post_script=controls,
        include_plotlyjs=True,
        full_html=True,
        div_id=DIV_ID,
        auto_play=False,
        validate=False,
        default_width="100%",
        default_height="100vh",
        config={"responsive": True, "displaylogo": False, "scrollZoom": True, **_GL_RATIO},
    )
    # The WebGL canvas at the screen's own pixel ratio, not plotly's fixed 2: four times
    # fewer pixels to draw on an ordinary screen, a faster slider step (a JS expression,
    # so it is written over the JSON literal).
    html = html.replace(
        _GL_RATIO_JSON, '"plotGlPixelRatio": Math.min(window.devicePixelRatio || 1, 2)', 1
    )
    title = html_escape(str(fig.get("layout", {}).get("title", {}).get("text", "auvfleet")))
    html = html.replace("<head>", f"<head>\n    <title>{title}</title>", 1)
    # Before the plot's script: the WebGL setup for its context, the steps it reads.
    div = f'<div id="{DIV_ID}"'
    html = html.replace(div, f"{webgl_setup()}\n{steps}\n{div}", 1)
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, html)
    except OSError as exc:
        raise FolderError(f"{path}: cannot write ({exc.strerror or exc})") from None


# --- the figures ---------------------------------------------------------------------


def mission_figure(data: MissionFolder, *, max_frames: int = MAX_FRAMES) -> dict[str, Any]:
    """The plotly figure (a dict) of a mission folder: traces, layout, menus, and the
    time bar's ``frames`` (plotly's frame schema: ``name`` the time label, ``traces`` the
    moving traces' indices, ``data`` their values) with ``frame_every``, the time between
    frames [s].

    At most ``max_frames`` + 1 frames (see the module docstring).

    Every trace carries ``meta`` = ``{"role": ..., "name": ...}``: roles ``seabed``,
    ``solid``, ``global`` / ``track`` / ``auv`` (an AUV's global path, executed track and
    moving marker), ``obstacle-track`` / ``obstacle`` / ``obstacle-marker`` (a moving
    obstacle's track, sphere, and the marker of one too small to see), ``current`` (one
    layer's arrows).
    """
    plan, env = data.plan, data.environment
    z_surface = float(plan["z_surface"])
    frame = document_frame(plan.get("geo"))
    names = list(data.tracks)
    colours = _colours(plan)
    traces: list[dict[str, Any]] = [_seabed_trace(env, z_surface, frame)]
    traces += solid_traces(env.doc, z_surface)
    times = _frame_times(data)
    steps = frame_steps(times.size, max_frames)
    frame_t = times[steps]
    animated: list[int] = []
    frame_data: list[list[dict[str, Any]]] = [[] for _ in steps]
    geo = frame is not None
    for name in names:
        track = data.tracks[name]
        altitude = track["z"] - env.seabed_at(track["x"], track["y"])
        depth = track["depth"] if "depth" in track else z_surface - track["z"]
        custom = np.column_stack(
            [track["t"], depth, track["speed"], altitude]
            + ([track["lat"], track["lon"]] if geo and "lat" in track else [])
        )
        path = _path_of(plan, name)
        traces.append(_global_trace(name, path, colours[name], z_surface, env, frame))
        rows = _stride(track["t"].size, MAX_TRACK_POINTS)
        traces.append(
            {
                "type": "scatter3d",
                "mode": "lines",
                "name": name,
                "legendgroup": name,
                "meta": {"role": "track", "name": name},
                "x": rounded(track["x"][rows]),
                "y": rounded(track["y"][rows]),
                "z": rounded(track["z"][rows]),
                "customdata": rounded(custom[rows], 5),
                "line": {"color": colours[name], "width": 5},
                "hovertemplate": _hover(name, geo and custom.shape[1] > 4),
            }
        )
        # The drawn position at each frame: the row at that time, or the last before it
        # (an AUV that arrived stays where it stopped).
        at = np.clip(np.searchsorted(track["t"], frame_t, side="right") - 1, 0, None)
        animated.append(len(traces))
        for f, k in enumerate(at):
            frame_data[f].append(
                {
                    "x": [float(track["x"][k])],
                    "y": [float(track["y"][k])],
                    "z": [float(track["z"][k])],
                    "customdata": [rounded(custom[k], 5)],
                }
            )
        traces.append(
            {
                "type": "scatter3d",
                "mode": "markers",
                "name": name,
                "legendgroup": name,
                "showlegend": False,
                "meta": {"role": "auv", "name": name},
                **frame_data[0][-1],
                "marker": {
                    "size": 7,
                    "color": colours[name],
                    "line": {"color": "#1b1b1b", "width": 2},
                },
                "hovertemplate": _hover(name, geo and custom.shape[1] > 4),
            }
        )
    radii = {d["name"]: float(d["radius"]) for d in env.doc.get("dynamic_obstacles", [])}
    domain = env.doc["domain"]
    span = max(domain["x"][1] - domain["x"][0], domain["y"][1] - domain["y"][0])
    unit, faces = icosphere()
    for name, obs in data.obstacles.items():
        traces.append(
            {
                "type": "scatter3d",
                "mode": "lines",
                "name": name,
                "legendgroup": name,
                "showlegend": False,
                "meta": {"role": "obstacle-track", "name": name},
                "x": rounded(obs["x"][steps]),
                "y": rounded(obs["y"][steps]),
                "z": rounded(obs["z"][steps]),
                "line": {"color": _DYNAMIC, "width": 2, "dash": "dot"},
                "hoverinfo": "skip",
            }
        )
        at = np.clip(np.searchsorted(obs["t"], frame_t, side="right") - 1, 0, None)
        animated.append(len(traces))
        for f, k in enumerate(at):
            centre = np.array([obs["x"][k], obs["y"][k], obs["z"][k]])
            vertices = centre + radii[name] * unit
            frame_data[f].append(
                {
                    "x": rounded(vertices[:, 0]),
                    "y": rounded(vertices[:, 1]),
                    "z": rounded(vertices[:, 2]),
                }
            )
        traces.append(
            {
                "type": "mesh3d",
                "name": name,
                "legendgroup": name,
                "showlegend": True,
                "meta": {"role": "obstacle", "name": name, "radius": radii[name]},
                **frame_data[0][-1],
                "i": faces[:, 0].tolist(),
                "j": faces[:, 1].tolist(),
                "k": faces[:, 2].tolist(),
                "color": _DYNAMIC,
                "opacity": 1.0,
                "flatshading": False,
                "lighting": {"ambient": 0.5, "diffuse": 0.8, "specular": 0.3},
                "hovertemplate": f"<b>{name}</b> (moving, r {radii[name]:g} m)<extra></extra>",
            }
        )
        if radii[name] < span / TINY_SPHERE:
            # Drawn to scale, the sphere would be under a pixel (a 20 m boat in a 30 km
            # sea): a marker shows where it is, the sphere stays true to size.
            animated.append(len(traces))
            for f, k in enumerate(at):
                frame_data[f].append(
                    {
                        "x": [float(obs["x"][k])],
                        "y": [float(obs["y"][k])],
                        "z": [float(obs["z"][k])],
                    }
                )
            traces.append(
                {
                    "type": "scatter3d",
                    "mode": "markers",
                    "name": name,
                    "legendgroup": name,
                    "showlegend": False,
                    "meta": {"role": "obstacle-marker", "name": name},
                    **frame_data[0][-1],
                    "marker": {"size": 5, "color": _DYNAMIC, "symbol": "diamond"},
                    "hovertemplate": f"<b>{name}</b> (moving, r {radii[name]:g} m: a point at "
                    "this scale)<extra></extra>",
                }
            )
    currents = _current_traces(env, z_surface)
    first_current = len(traces)
    traces += currents
    frames = [
        {"name": frame_label(t), "data": frame_data[f], "traces": animated}
        for f, t in enumerate(frame_t)
    ]
    mission = data.mission
    reached = sum(bool(v) for v in (mission.get("reached") or {}).values())
    verdict = "SUCCESS" if mission.get("success") else "FAILED"
    title = (
        f"Mission of '{plan.get('scenario', '?')}' ({plan.get('algorithm', '?')}, seed "
        f"{plan.get('seed', '?')}): {verdict}, {reached} of {len(names)} AUVs reached their "
        f"goals, {len(mission.get('collisions') or [])} collisions"
    )
    dt = float(np.median(np.diff(times))) if times.size > 1 else 0.0
    layout = scene_layout(env.doc["domain"], title)
    layout["margin"]["b"] = _TIME_BAR_PX
    if currents:
        layout["updatemenus"] = [current_menu(currents, first_current)]
    return {
        "data": traces,
        "layout": layout,
        "frames": frames,
        "frame_every": dt * _step(times.size, max_frames),
    }


def plan_figure(data: PlanFolder) -> dict[str, Any]:
    """The plotly figure (a dict) of a plan folder: the planned paths with hover (AUV, t,
    depth, speed, altitude when the seabed is known), over the seabed and solids when the
    folder holds the environment files."""
    plan, env = data.plan, data.environment
    z_surface = float(plan["z_surface"])
    frame = document_frame(plan.get("geo"))
    colours = _colours(plan)
    traces: list[dict[str, Any]] = []
    if env is not None:
        traces.append(_seabed_trace(env, z_surface, frame))
        traces += solid_traces(env.doc, z_surface)
    for p in plan["paths"]:
        name = str(p["auv"])
        trace = _global_trace(name, p, colours[name], z_surface, env, frame)
        trace.update(showlegend=True, line={"color": colours[name], "width": 5})
        traces.append(trace)
    verdict = "feasible" if plan.get("feasible") else "INFEASIBLE"
    title = (
        f"Plan of '{plan.get('scenario', '?')}' ({plan.get('algorithm', '?')}, seed "
        f"{plan.get('seed', '?')}): {verdict}"
        + ("" if env is not None else " — no environment files in the folder: paths only")
    )
    if env is not None:
        domain = env.doc["domain"]
    else:
        pts = np.concatenate([np.asarray(p["points"], float).reshape(-1, 3) for p in plan["paths"]])
        domain = {a: [float(pts[:, i].min()), float(pts[:, i].max())] for i, a in enumerate("xyz")}
        domain["z"][1] = z_surface
    layout = scene_layout(domain, title)
    if env is not None:
        currents = _current_traces(env, z_surface)
        if currents:
            layout["updatemenus"] = [current_menu(currents, len(traces))]
            traces += currents
    return {"data": traces, "layout": layout}


# --- pieces ------------------------------------------------------------------------------


def frame_steps(n: int, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Which of ``n`` samples to show: every s-th, s = ceil((n − 1) / (max_frames − 1)),
    and the last one; at most ``max_frames`` of them (all when ``n`` ≤ ``max_frames``)."""
    if n <= 0:
        return np.zeros(0, dtype=np.int64)
    steps = np.arange(0, n, _step(n, max_frames))
    return steps if steps[-1] == n - 1 else np.append(steps, n - 1)


def _step(n: int, max_frames: int = MAX_FRAMES) -> int:
    if n <= max_frames:
        return 1
    return max(1, math.ceil((n - 1) / max(max_frames - 1, 1)))


def _stride(n: int, max_points: int) -> np.ndarray:
    return frame_steps(n, max_points)


def _frame_times(data: MissionFolder) -> np.ndarray:
    """Every trace time: ``obstacles.csv`` has one row per obstacle per step; without
    obstacles, the times at which any AUV has a row."""
    for obs in data.obstacles.values():
        return obs["t"]
    return np.unique(np.concatenate([t["t"] for t in data.tracks.values()]))


def _colours(plan: dict[str, Any]) -> dict[str, str]:
    """AUV name → colour: the fleet order of the plan, as every auvfleet figure."""
    return {str(p["auv"]): _AUV_COLOURS[i % len(_AUV_COLOURS)] for i, p in enumerate(plan["paths"])}


def _path_of(plan: dict[str, Any], name: str) -> dict[str, Any]:
    return next(p for p in plan["paths"] if str(p["auv"]) == name)


def _hover(name: str, geo: bool, altitude: bool = True) -> str:
    lines = [
        f"<b>{name}</b>",
        "t %{customdata[0]:.1f} s",
        "depth %{customdata[1]:.1f} m",
        "speed %{customdata[2]:.2f} m/s",
    ]
    if altitude:
        lines.append("altitude %{customdata[3]:.1f} m")
    if geo:
        lines.append("lat %{customdata[4]:.5f}°, lon %{customdata[5]:.5f}°")
    return "<br>".join(lines) + "<extra></extra>"


def _seabed_trace(env: EnvironmentData, z_surface: float, frame) -> dict[str, Any]:
    """The seabed as a triangle mesh coloured by depth.

    A mesh, not a plotly ``surface``: plotly draws a surface from its grid interpolated
    finer, three times slower a redraw in headless Chromium than the mesh of the same
    nodes, and every slider step draws the seabed again."""
    ny, nx = env.seabed.shape
    iy = frame_steps(ny, MAX_SURFACE)
    ix = frame_steps(nx, MAX_SURFACE)
    z = env.seabed[np.ix_(iy, ix)]
    gx, gy = np.meshgrid(env.terrain_x[ix], env.terrain_y[iy])
    depth = z_surface - z
    node = np.arange(z.size).reshape(z.shape)
    a, b = node[:-1, :-1].ravel(), node[:-1, 1:].ravel()
    c, d = node[1:, 1:].ravel(), node[1:, :-1].ravel()
    columns = [depth.ravel()]
    hover = "seabed<br>x %{x:.0f} m, y %{y:.0f} m<br>depth %{customdata[0]:.1f} m"
    if frame is not None:
        columns += [c.ravel() for c in frame.to_geodetic(gx, gy)]
        hover = (
            "seabed<br>lat %{customdata[1]:.5f}°, lon %{customdata[2]:.5f}°"
            "<br>depth %{customdata[0]:.1f} m"
        )
    return {
        "type": "mesh3d",
        "name": "seabed",
        "meta": {"role": "seabed", "shape": [int(iy.size), int(ix.size)]},
        "x": rounded(gx.ravel()),
        "y": rounded(gy.ravel()),
        "z": rounded(z.ravel()),
        "i": np.concatenate([a, a]).tolist(),
        "j": np.concatenate([b, c]).tolist(),
        "k": np.concatenate([c, d]).tolist(),
        "intensity": rounded(depth.ravel(), 1),
        "customdata": np.column_stack(
            [np.round(columns[0], 1)] + [np.round(v, 5) for v in columns[1:]]
        ).tolist(),
        "colorscale": colourscale("deep"),
        "cmin": float(np.floor(depth.min())),
        "cmax": float(np.ceil(depth.max())),
        "colorbar": {"title": {"text": "depth [m]"}, "len": 0.6, "x": 1.0, "y": 0.5},
        "flatshading": False,
        "lighting": {"ambient": 0.6, "diffuse": 0.7, "roughness": 0.9, "specular": 0.05},
        "hovertemplate": hover + "<extra></extra>",
    }


def _global_trace(
    name: str,
    path: dict[str, Any],
    colour: str,
    z_surface: float,
    env: EnvironmentData | None,
    frame,
) -> dict[str, Any]:
    pts = np.asarray(path["points"], dtype=np.float64).reshape(-1, 3)
    t = np.asarray(path.get("t") or np.full(len(pts), np.nan), dtype=np.float64)
    speed = np.full(len(pts), float(path.get("speed", np.nan)))
    alt = pts[:, 2] - env.seabed_at(pts[:, 0], pts[:, 1]) if env is not None else speed * np.nan
    columns = [t, z_surface - pts[:, 2], speed, alt]
    if frame is not None:
        columns += list(frame.to_geodetic(pts[:, 0], pts[:, 1]))
    return {
        "type": "scatter3d",
        "mode": "lines",
        "name": f"{name} (global path)",
        "legendgroup": name,
        "showlegend": False,
        "meta": {"role": "global", "name": name},
        "x": rounded(pts[:, 0]),
        "y": rounded(pts[:, 1]),
        "z": rounded(pts[:, 2]),
        "customdata": rounded(np.column_stack(columns), 5),
        "line": {"color": colour, "width": 3, "dash": "dash"},
        "hovertemplate": _hover(f"{name} (global path)", frame is not None, env is not None),
    }


def _current_traces(env: EnvironmentData, z_surface: float) -> list[dict[str, Any]]:
    """Per current layer, cones at the layer's height at the first snapshot, over water
    only; hidden (legend only) until chosen."""
    if env.current_u.size == 0:
        return []
    iy = frame_steps(env.current_y.size, MAX_ARROWS)
    ix = frame_steps(env.current_x.size, MAX_ARROWS)
    gx, gy = np.meshgrid(env.current_x[ix], env.current_y[iy])
    seabed = env.seabed_at(gx, gy)
    domain = env.doc["domain"]
    inside = (
        (gx >= domain["x"][0])
        & (gx <= domain["x"][1])
        & (gy >= domain["y"][0])
        & (gy <= domain["y"][1])
    )
    t0 = float(env.current_t[0]) if env.current_t.size else 0.0
    speed_max = 0.0
    layers = []
    for li, zl in enumerate(env.current_layers_z):
        u = env.current_u[0, li][np.ix_(iy, ix)]
        v = env.current_v[0, li][np.ix_(iy, ix)]
        keep = inside & (seabed < zl)
        speed_max = max(speed_max, float(np.hypot(u[keep], v[keep]).max(initial=0.0)))
        layers.append((float(zl), gx[keep], gy[keep], u[keep], v[keep]))
    out = []
    for zl, x, y, u, v in layers:
        if x.size == 0:
            continue
        out.append(
            {
                "type": "cone",
                "name": f"current, {z_surface - zl:g} m deep",
                "visible": "legendonly",
                "meta": {"role": "current", "z": zl},
                "x": rounded(x),
                "y": rounded(y),
                "z": [round(zl, 2)] * int(x.size),
                "u": rounded(u, 4),
                "v": rounded(v, 4),
                "w": [0.0] * int(x.size),
                "anchor": "tail",
                "sizemode": "scaled",
                "sizeref": 0.8,
                "colorscale": colourscale("speed"),
                "cmin": 0.0,
                "cmax": max(speed_max, 1e-6),
                "showscale": False,
                "hovertemplate": f"current {z_surface - zl:g} m deep (t = {t0:g} s)<br>"
                "u %{u:.3f}, v %{v:.3f} m/s<br>speed %{norm:.3f} m/s<extra></extra>",
            }
        )
    return out
