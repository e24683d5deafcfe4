"""Plotly building blocks of the mission viewer (:mod:`auvfleet.viz.mission_html`).

Plain dicts of plotly's figure schema: colourscales from cmocean, the solids as meshes, a
unit icosphere for the moving obstacles, the 3-D scene's layout and the currents menu; and
the page's scripts: the time bar (play / pause and a slider, ``viewer_controls.js``) and
the WebGL setup for a browser without a GPU (``viewer_webgl.js``). Units are metres and
seconds (ENU, z up).
"""

from __future__ import annotations

import importlib.util
import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from auvfleet.viz.palette import CUBOID_FACE as _CUBOID
from auvfleet.viz.palette import CYLINDER_FACE as _CYLINDER

__all__ = [
    "colourscale",
    "current_menu",
    "frame_label",
    "icosphere",
    "rounded",
    "scene_layout",
    "solid_traces",
    "time_controls",
    "webgl_setup",
]

_SCENE_BG = "#e8eef3"
#: The id of the page's JSON element holding the slider's frames.
STEPS_ID = "auvfleet-steps"
_CONTROLS_JS = Path(__file__).with_name("viewer_controls.js")
_WEBGL_JS = Path(__file__).with_name("viewer_webgl.js")
# A box's 8 corners (bottom 0-3, top 4-7): bottom, top, then the four sides.
_BOX_FACES = [[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6], [0, 5, 1], [0, 4, 5]]
_BOX_FACES += [[1, 6, 2], [1, 5, 6], [2, 7, 3], [2, 6, 7], [3, 4, 0], [3, 7, 4]]


def frame_label(t: float) -> str:
    """A frame's name and slider label: the time [s] as the CSV files write it (4
    decimals), trailing zeros dropped — unique for every distinct time of the trace."""
    return f"{t:.4f}".rstrip("0").rstrip(".")


def rounded(a, decimals: int = 2) -> list:
    """Rounded to ``decimals`` as plain lists (1 cm for coordinates): a smaller page; NaN
    (an empty CSV field, an unknown altitude) becomes null, so the page is strict JSON."""
    a = np.round(np.asarray(a, dtype=np.float64), decimals)
    bad = ~np.isfinite(a)
    if not bad.any():
        return a.tolist()
    out = a.astype(object)
    out[bad] = None
    return out.tolist()


def colourscale(name: str, n: int = 16) -> list[list]:
    """cmocean's colormap ``name`` as a plotly colorscale of ``n`` stops.

    The colours are cmocean's own table (``cmocean/rgb/<name>-rgb.txt``, 256 rows), picked
    as its ``ListedColormap`` picks them, read without importing cmocean: its import
    builds every colormap through matplotlib, most of a second of ``auvfleet view``.
    """
    table = _cmocean_table(name)
    stops = np.linspace(0.0, 1.0, n)
    rows = np.minimum((stops * len(table)).astype(int), len(table) - 1)
    return [
        [float(s), "rgb({},{},{})".format(*(round(255 * c) for c in table[r]))]
        for s, r in zip(stops, rows, strict=True)
    ]


def _cmocean_table(name: str) -> np.ndarray:
    """cmocean's RGB table (N, 3) in [0, 1] of the colormap ``name``."""
    spec = importlib.util.find_spec("cmocean")  # finds the package without running it
    for base in (spec.submodule_search_locations or []) if spec else []:
        path = Path(base) / "rgb" / f"{name}-rgb.txt"
        if path.is_file():
            return np.loadtxt(path)
    with warnings.catch_warnings():  # another layout: ask cmocean itself
        # As in environment_figures: cmocean 3.0 builds its maps with an argument
        # matplotlib 3.11 deprecates; the maps are fine.
        warnings.filterwarnings("ignore", "Passing 'N' to ListedColormap", DeprecationWarning)
        import cmocean
    cmap = getattr(cmocean.cm, name)
    return np.asarray(cmap(np.linspace(0.0, 1.0, cmap.N)))[:, :3]


def solid_traces(doc: dict[str, Any], z_surface: float) -> list[dict[str, Any]]:
    """One mesh per cylinder and cuboid, from the domain's floor to the solid's top."""
    z0 = float(doc["domain"]["z"][0])
    out = []
    solids = [("cylinder", c) for c in doc.get("cylinders", [])]
    solids += [("cuboid", c) for c in doc.get("cuboids", [])]
    for i, (kind, s) in enumerate(solids):
        top = float(s["height"])
        if kind == "cylinder":
            n = 32
            a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
            cx, cy = s["center"]
            ring_x = cx + s["radius"] * np.cos(a)
            ring_y = cy + s["radius"] * np.sin(a)
            x = np.concatenate([ring_x, ring_x, [cx, cx]])
            y = np.concatenate([ring_y, ring_y, [cy, cy]])
            z = np.concatenate([np.full(n, z0), np.full(n, top), [z0, top]])
            j = np.arange(n)
            nxt = (j + 1) % n
            tri = np.concatenate(
                [
                    np.column_stack([j, nxt, n + j]),
                    np.column_stack([nxt, n + nxt, n + j]),
                    np.column_stack([np.full(n, 2 * n + 1), n + j, n + nxt]),
                    np.column_stack([np.full(n, 2 * n), nxt, j]),
                ]
            )
            colour = _CYLINDER
        else:
            (x0, y0), (lx, ly) = s["corner"], s["size"]
            x = np.array([x0, x0 + lx, x0 + lx, x0] * 2)
            y = np.array([y0, y0, y0 + ly, y0 + ly] * 2)
            z = np.array([z0] * 4 + [top] * 4)
            # Bottom, top, then the four sides (two triangles each).
            tri = np.array(_BOX_FACES)
            colour = _CUBOID
        out.append(
            {
                "type": "mesh3d",
                "name": "solids",
                "legendgroup": "solids",
                "showlegend": i == 0,
                "meta": {"role": "solid", "name": s["name"]},
                "x": rounded(x),
                "y": rounded(y),
                "z": rounded(z),
                "i": tri[:, 0].tolist(),
                "j": tri[:, 1].tolist(),
                "k": tri[:, 2].tolist(),
                "color": colour,
                "opacity": 1.0,
                "flatshading": True,
                "hovertemplate": f"<b>{s['name']}</b> ({kind})<br>top {z_surface - top:.1f} m "
                "deep<extra></extra>",
            }
        )
    return out


def icosphere() -> tuple[np.ndarray, np.ndarray]:
    """A unit sphere of 42 vertices and 80 triangles (an icosahedron subdivided once)."""
    p = (1.0 + 5.0**0.5) / 2.0
    v = [[-1, p, 0], [1, p, 0], [-1, -p, 0], [1, -p, 0], [0, -1, p], [0, 1, p]]
    v += [[0, -1, -p], [0, 1, -p], [p, 0, -1], [p, 0, 1], [-p, 0, -1], [-p, 0, 1]]
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4]]
    f += [[11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8]]
    f += [[3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    verts = [np.asarray(x, dtype=np.float64) for x in v]
    mid: dict[tuple[int, int], int] = {}

    def middle(a: int, b: int) -> int:
        key = (min(a, b), max(a, b))
        if key not in mid:
            mid[key] = len(verts)
            verts.append((verts[a] + verts[b]) / 2.0)
        return mid[key]

    faces = []
    for a, b, c in f:
        ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
        faces += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
    out = np.array(verts)
    return out / np.linalg.norm(out, axis=1, keepdims=True), np.array(faces)


def scene_layout(domain: dict[str, list[float]], title: str) -> dict[str, Any]:
    (x0, x1), (y0, y1), (z0, z1) = domain["x"], domain["y"], domain["z"]
    span = max(x1 - x0, y1 - y0, 1e-9)
    # A flat sea area (30 km by 300 m) is drawn with its depth exaggerated, said on the axis.
    zr = max((z1 - z0) / span, 0.35)
    exaggeration = zr * span / max(z1 - z0, 1e-9)
    z_title = "z up [m]" + (f" (× {exaggeration:.0f} vertical)" if exaggeration > 1.5 else "")
    return {
        "title": {"text": title, "x": 0.01, "font": {"size": 15}},
        "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
        "paper_bgcolor": "white",
        "legend": {
            "x": 0.01,
            "y": 0.92,
            # Dark, so that every AUV colour reads (the palette, made for the seabed's
            # colours, has white and yellow).
            "bgcolor": "rgba(32,42,56,0.85)",
            "font": {"color": "#f2f2f2"},
            "groupclick": "togglegroup",
        },
        "uirevision": "auvfleet",
        "scene": {
            "xaxis": {
                "title": {"text": "x east [m]"},
                "range": [x0, x1],
                "backgroundcolor": _SCENE_BG,
            },
            "yaxis": {
                "title": {"text": "y north [m]"},
                "range": [y0, y1],
                "backgroundcolor": _SCENE_BG,
            },
            "zaxis": {"title": {"text": z_title}, "range": [z0, z1], "backgroundcolor": _SCENE_BG},
            "aspectmode": "manual",
            "aspectratio": {"x": (x1 - x0) / span, "y": (y1 - y0) / span, "z": zr},
            "camera": {"eye": {"x": 0.9, "y": -1.5, "z": 0.9}},
        },
    }


def time_controls(frames: list[dict[str, Any]], every: float) -> tuple[str, str]:
    """The page's time bar (play / pause, a slider, the time) for a mission's frames.

    Returns the JSON element holding the frames and the label's suffix (``<script
    type="application/json" id="auvfleet-steps">``, to stand before the plot's script) and
    the script that draws the bar and moves the traces (``viewer_controls.js``, to run
    after ``Plotly.newPlot``; ``{plot_id}`` is the plot's div id).

    Parameters
    ----------
    frames : list of dict
        ``{"name": time label, "traces": trace indices, "data": their x, y, z (and
        customdata)}``, one per slider step.
    every : float
        The time between frames [s], said beside the time.
    """
    payload = json.dumps(
        {"frames": frames, "label": f" s  (a frame every {every:g} s)"},
        separators=(",", ":"),
        allow_nan=False,
    )
    # "</" would end the element early (there is none in numbers and labels, but a
    # scenario's names are the user's).
    payload = payload.replace("</", "<\\/")
    element = f'<script type="application/json" id="{STEPS_ID}">{payload}</script>'
    script = _CONTROLS_JS.read_text(encoding="utf-8").replace("{steps_id}", STEPS_ID)
    return element, script


def current_menu(currents: list[dict[str, Any]], first: int) -> dict[str, Any]:
    """A menu showing one layer's current arrows at a time (or none)."""
    indices = list(range(first, first + len(currents)))

    def show(which: int | None) -> list:
        vis = [True if k == which else "legendonly" for k in range(len(currents))]
        return [{"visible": vis}, indices]

    return {
        "type": "dropdown",
        "direction": "down",
        "x": 0.99,
        "y": 0.99,
        "xanchor": "right",
        "yanchor": "top",
        "active": 0,
        "buttons": [{"label": "currents: hidden", "method": "restyle", "args": show(None)}]
        + [
            {"label": c["name"], "method": "restyle", "args": show(k)}
            for k, c in enumerate(currents)
        ],
    }


def webgl_setup() -> str:
    """The ``<script>`` to stand before the plot's: where WebGL is drawn in software (no
    GPU, e.g. headless Chromium), it asks for contexts without multisampled antialiasing,
    which doubles the cost of drawing the scene there (``viewer_webgl.js``)."""
    return f"<script>\n{_WEBGL_JS.read_text(encoding='utf-8')}</script>"
