"""The environment and currents figures: valid PNGs, written atomically, showing the scene."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib import _pylab_helpers
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.image import imread
from matplotlib.patches import Circle, Rectangle
from matplotlib.text import Text

from auvfleet.environment.build import build_environment
from auvfleet.scenario import load_scenario
from auvfleet.scenario.load import parse_scenario
from auvfleet.viz import (
    FigureInfo,
    currents_figure,
    environment_figure,
    plot_currents,
    plot_environment,
)
from auvfleet.viz._figure import DPI
from auvfleet.viz.environment_figures import FIGSIZE_ENVIRONMENT

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def scene():
    """The default scenario and its environment, built once for the module."""
    loaded = load_scenario("default")
    return build_environment(loaded.scenario), loaded.scenario


def _check_png(path, min_size=(600, 400)) -> np.ndarray:
    """A readable PNG of at least ``min_size`` (width, height) that is not one flat colour."""
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    image = imread(path)
    height, width = image.shape[:2]
    assert width >= min_size[0] and height >= min_size[1]
    rgb = image[..., :3].reshape(-1, 3)
    assert rgb.std(axis=0).max() > 0.05
    assert np.unique(np.round(rgb[::37] * 255), axis=0).shape[0] > 50
    return image


def _all_texts(fig: Figure) -> list[str]:
    return [t.get_text() for t in fig.findobj(Text)]


# --- the environment figure ----------------------------------------------------------------


def test_plot_environment_writes_png(scene, tmp_path):
    env, scenario = scene
    target = tmp_path / "figs" / "environment.png"  # a missing folder is created
    info = plot_environment(env, scenario, str(target))  # str accepted
    assert isinstance(info, FigureInfo)
    assert info.path == target
    image = _check_png(target)
    expected = (round(FIGSIZE_ENVIRONMENT[1] * DPI), round(FIGSIZE_ENVIRONMENT[0] * DPI))
    assert image.shape[:2] == expected
    assert sorted(p.name for p in target.parent.iterdir()) == ["environment.png"]


def test_environment_figure_shows_the_scene(scene):
    env, scenario = scene
    fig, info = environment_figure(env, scenario)
    assert _pylab_helpers.Gcf.get_num_fig_managers() == 0  # nothing registered with pyplot
    assert isinstance(fig.canvas, FigureCanvasAgg)

    # A 3-D panel, a top view and the depth colour bar.
    assert info.n_panels == 2
    assert len(fig.axes) == 3
    ax3, ax2, cax = fig.axes
    assert ax3.name == "3d" and ax2.name == "rectilinear"
    assert cax.get_ylabel() == "depth [m]" == info.color_label
    assert ax2.get_aspect() == 1.0
    assert ax2.get_xlabel().endswith("[m]") and ax2.get_ylabel().endswith("[m]")
    assert "[m]" in ax3.get_zlabel()
    assert scenario.name in fig.get_suptitle()

    # The depth scale covers the seabed: depth = z_max − H.
    depth = env.bounds[2, 1] - env.terrain.heights
    lo, hi = info.color_limits
    assert lo <= depth.min() and hi >= depth.max()
    assert info.data_range == pytest.approx((depth.min(), depth.max()))
    assert 0.0 < lo < hi <= env.bounds[2, 1] - env.bounds[2, 0]
    # Deeper is drawn darker (cmocean "deep").
    cmap = ax2.collections[0].get_cmap()
    assert sum(cmap(1.0)[:3]) < sum(cmap(0.0)[:3])

    # Top view: a circle per cylinder and per moving obstacle, a rectangle per cuboid.
    circles = [p for p in ax2.patches if isinstance(p, Circle)]
    rects = [p for p in ax2.patches if isinstance(p, Rectangle)]
    assert len(circles) == len(scenario.cylinders) + len(scenario.dynamic.obstacles)
    centres = {tuple(np.round(c.center, 6)) for c in circles}
    assert {tuple(c.center) for c in scenario.cylinders} <= centres
    assert len(rects) == len(scenario.cuboids) + 1  # + the domain box
    assert {tuple(c.corner) for c in scenario.cuboids} <= {r.get_xy() for r in rects}

    # Every solid, AUV and moving obstacle is named; the AUVs in both panels.
    texts2 = [t.get_text() for t in ax2.texts]
    texts3 = [t.get_text() for t in ax3.texts]
    for solid in [*scenario.cylinders, *scenario.cuboids]:
        assert any(t.startswith(solid.name + "\n") for t in texts2)
        assert solid.name in texts3
    for auv in scenario.auvs:
        assert texts2.count(auv.name) == 2 and texts3.count(auv.name) == 2  # start, goal
    for obstacle in scenario.dynamic.obstacles:
        assert obstacle.name in texts2
    assert sum(t.endswith(" m") for t in texts2) >= len(scenario.seamounts)
    assert fig.legends and "depth [m]" in _all_texts(fig)


def test_top_view_labels_do_not_overlap(scene):
    env, scenario = scene
    fig, _ = environment_figure(env, scenario)
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes[:2]:
        boxes = [t.get_window_extent(renderer) for t in ax.texts]
        for i, a in enumerate(boxes):
            for b in boxes[i + 1 :]:
                assert not a.overlaps(b.shrunk(0.9, 0.9)), "two labels overlap"


def test_environment_accepts_a_loaded_scenario(scene):
    env, _ = scene
    fig, info = environment_figure(env, load_scenario("default"))
    assert info.n_panels == 2 and len(fig.axes) == 3


# --- the currents figure -------------------------------------------------------------------


@pytest.mark.slow
def test_plot_currents_writes_png(scene, tmp_path):
    env, _ = scene
    target = tmp_path / "currents.png"
    info = plot_currents(env, target)
    assert info.path == target
    _check_png(target, min_size=(1200, 700))
    assert [p.name for p in tmp_path.iterdir()] == ["currents.png"]


def test_currents_figure_panels_and_shared_scale(scene):
    env, _ = scene
    snap = env.current_field.snapshots()
    nl = snap["layers_z"].size
    fig, info = currents_figure(env)
    assert _pylab_helpers.Gcf.get_num_fig_managers() == 0

    # Two rows (t = 0 and the last snapshot) by one column per layer, plus a colour bar.
    assert info.n_panels == 2 * nl
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(panels) == 2 * nl and len(fig.axes) == 2 * nl + 1
    assert info.times == (0.0, float(snap["t"][-1]))
    assert info.layers_z == tuple(snap["layers_z"])
    for z in snap["layers_z"]:
        assert sum(f"layer z = {z:g} m" in ax.get_title() for ax in panels) == 2
    assert [ax.get_title() for ax in panels] == list(info.panel_titles)

    # One speed scale for all panels, from 0 up to at least the largest snapshot speed.
    s_max = float(np.hypot(snap["u"], snap["v"]).max())
    assert info.color_limits[0] == 0.0
    assert s_max <= info.color_limits[1] <= 1.5 * s_max
    assert info.data_range[1] == pytest.approx(s_max)
    assert s_max <= env.current_field.max_speed + 1e-9
    for ax in panels:
        (image,) = ax.images
        assert image.get_clim() == pytest.approx(info.color_limits)
        assert image.get_array().max() <= info.color_limits[1]
        assert ax.get_aspect() == 1.0
        # Streamlines, the domain box and the solids' outlines.
        assert any(type(c).__name__ == "LineCollection" for c in ax.collections)
        n_outlines = len(env.obstacles.cylinders) + len(env.obstacles.cuboids) + 1
        assert len(ax.patches) >= n_outlines
    cbar_ax = next(ax for ax in fig.axes if ax.get_label() == "<colorbar>")
    assert "m/s" in cbar_ax.get_ylabel()
    # The t = 0 panels show the stored t = 0 field (cropped to the domain).
    first = panels[0].images[0].get_array()
    assert first.max() == pytest.approx(np.hypot(snap["u"][0, 0], snap["v"][0, 0]).max(), rel=0.2)


class _OneSnapshot:
    """A current field wrapper that exposes only the first snapshot."""

    def __init__(self, field):
        self._field = field

    def snapshots(self):
        snap = self._field.snapshots()
        return {**snap, "t": snap["t"][:1], "u": snap["u"][:1], "v": snap["v"][:1]}


def test_currents_with_one_snapshot_has_one_row(small_text):
    env = build_environment(parse_scenario(small_text).scenario)
    env.current_field = _OneSnapshot(env.current_field)
    fig, info = currents_figure(env)
    assert info.times == (0.0,)
    assert info.n_panels == len(info.layers_z) == 2
    assert len(fig.axes) == 3  # two panels and the colour bar


# --- atomic writes and a second scene ---------------------------------------------------------


def test_failed_save_leaves_no_file(small_text, tmp_path, monkeypatch):
    env = build_environment(parse_scenario(small_text).scenario)
    target = tmp_path / "currents.png"
    target.write_bytes(b"old")

    def broken_savefig(self, fname, **kwargs):
        with open(fname, "wb") as fh:
            fh.write(PNG_SIGNATURE + b"half")
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(OSError, match="disk full"):
        plot_currents(env, target)
    assert target.read_bytes() == b"old"  # the previous file is untouched
    assert [p.name for p in tmp_path.iterdir()] == ["currents.png"]


@pytest.mark.slow
def test_small_scene_renders(small_text, tmp_path):
    loaded = parse_scenario(small_text)
    env = build_environment(loaded.scenario)
    info_env = plot_environment(env, loaded.scenario, tmp_path / "e.png")
    info_cur = plot_currents(env, tmp_path / "c.png")
    _check_png(info_env.path)
    _check_png(info_cur.path)
    assert info_cur.n_panels == 2 * len(loaded.scenario.current.layers)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.png", "e.png"]
    assert _pylab_helpers.Gcf.get_num_fig_managers() == 0
