"""The mission figures: valid PNGs, written atomically, showing what the mission holds.

The mission is the hand-made one of ``test_mission_export`` (two AUVs of the conftest's
small scenario, two moving obstacles, "b" arriving early, one collision).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from matplotlib import _pylab_helpers
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PathCollection
from matplotlib.colors import same_color, to_hex
from matplotlib.figure import Figure
from matplotlib.image import imread
from matplotlib.patches import Circle

from auvfleet.environment.build import build_environment
from auvfleet.scenario.load import parse_scenario
from auvfleet.viz import auv_colours
from auvfleet.viz._top_view_layout import count_labels, deviation_stretches
from auvfleet.viz.mission_figures import (
    COLLISION_COLOUR,
    DEVIATION_COLOUR,
    MissionFigureInfo,
    mission_3d_figure,
    mission_top_figure,
    plot_mission_3d,
    plot_mission_top,
)
from auvfleet.viz.mission_timeline import (
    EVENT_COLOURS,
    mission_timeline_figure,
    plot_mission_timeline,
)
from test_mission_export import B_ARRIVES, STEPS, synthetic_result

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def scene(small_scenario_text):
    """The small scenario, its environment and the synthetic mission."""
    loaded = parse_scenario(small_scenario_text)
    return build_environment(loaded.scenario), loaded, synthetic_result()


def _gid(artist) -> str:
    gid = artist.get_gid()
    return gid if isinstance(gid, str) else ""


def _by_gid(ax, prefix: str) -> dict[str, object]:
    """Artists of ``ax`` whose gid starts with ``prefix:``, by the rest of the gid."""
    return {
        _gid(a).split(":", 1)[1]: a for a in ax.get_children() if _gid(a).startswith(f"{prefix}:")
    }


def _check_png(path, min_size=(600, 400)) -> None:
    """A readable PNG of at least ``min_size`` (width, height) that is not one flat colour."""
    assert path.stat().st_size > 0
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    image = imread(path)
    height, width = image.shape[:2]
    assert width >= min_size[0] and height >= min_size[1]
    assert image[..., :3].reshape(-1, 3).std(axis=0).max() > 0.05


def _red_ball_count(ax) -> int:
    """Points of every scatter drawn in the deviation colour."""
    n = 0
    for coll in ax.collections:
        if isinstance(coll, PathCollection) and len(coll.get_facecolors()):
            if all(same_color(f, DEVIATION_COLOUR) for f in coll.get_facecolors()):
                n += len(coll.get_offsets())
    return n


def test_every_mission_figure_writes_a_png(scene, tmp_path):
    env, loaded, result = scene
    out = tmp_path / "figs"  # a missing folder is created
    infos = [
        plot_mission_top(env, loaded.scenario, result, out / "mission_top.png"),
        plot_mission_3d(env, loaded, result, str(out / "mission_3d.png")),  # str, loaded
        plot_mission_timeline(result, 5.0, out / "mission_timeline.png", delta_min=3.0),
    ]
    for info, name in zip(infos, ["mission_top", "mission_3d", "mission_timeline"], strict=True):
        assert isinstance(info, MissionFigureInfo)
        assert info.path == out / f"{name}.png"
        _check_png(info.path)
    assert sorted(p.name for p in out.iterdir()) == [
        "mission_3d.png",
        "mission_timeline.png",
        "mission_top.png",
    ]
    assert _pylab_helpers.Gcf.get_num_fig_managers() == 0


def test_top_view_draws_what_the_mission_holds(scene):
    env, loaded, result = scene
    fig, info = mission_top_figure(env, loaded, result)
    assert isinstance(fig.canvas, FigureCanvasAgg)
    ax = fig.axes[0]
    assert ax.get_aspect() == 1.0

    colours = auv_colours(loaded.scenario)
    assert info.auv_names == ("a", "b")
    assert info.auv_colours == tuple(colours[n] for n in info.auv_names)
    executed, global_ = _by_gid(ax, "executed"), _by_gid(ax, "global")
    assert info.n_executed_lines == len(executed) == 2
    assert info.n_global_lines == len(global_) == 2
    for i, name in enumerate(result.names):
        assert to_hex(executed[name].get_color()) == to_hex(colours[name])
        assert to_hex(global_[name].get_color()) == to_hex(colours[name])
        assert executed[name].get_linestyle() == "-"
        assert global_[name].get_linestyle() == "--"
        np.testing.assert_allclose(executed[name].get_xydata(), result.executed_paths[i][:, :2])
        np.testing.assert_allclose(global_[name].get_xydata(), result.global_paths[i][:, :2])
        dots = _by_gid(ax, "segments")[name]
        np.testing.assert_allclose(dots.get_xydata(), result.segmentation_points[i][:, :2])
    assert info.n_segmentation_points == (3, 2)

    # The deviations: "a"'s two neighbouring markers are one stretch, "b"'s one marker
    # another; a red ball where each begins, red with a black edge, and the stretch in red.
    n_markers = sum(len(d) for d in result.deviation_markers)
    assert info.n_deviation_markers == n_markers == 3
    assert info.n_deviation_stretches == _red_ball_count(ax) == 2
    for i, name in enumerate(result.names):
        balls = _by_gid(ax, "deviation")[name]
        np.testing.assert_allclose(balls.get_offsets(), result.deviation_markers[i][:1, :2])
        assert same_color(balls.get_edgecolors()[0], "k")
    stretch = _by_gid(ax, "deviation-stretch")["a"]
    np.testing.assert_allclose(stretch.get_xydata(), result.executed_paths[0][1:3, :2])

    # Every obstacle's true track, its start, and a disc of its radius where it ends.
    assert info.n_obstacle_tracks == 2
    tracks, ends = _by_gid(ax, "obstacle-track"), _by_gid(ax, "obstacle-end")
    for j, name in enumerate(result.obstacle_names):
        np.testing.assert_allclose(
            tracks[name].get_xydata(), result.trace.obstacle_positions[:, j, :2]
        )
        assert isinstance(ends[name], Circle)
        np.testing.assert_allclose(ends[name].center, result.trace.obstacle_positions[-1, j, :2])
        assert ends[name].radius == pytest.approx(3.0)  # the small scenario's R_obs
    assert len(_by_gid(ax, "obstacle-start")) == 2

    # The collision: a black X at its position, labelled.
    marks = [ln for ln in ax.lines if _gid(ln) == "collision"]
    assert info.n_collision_markers == len(marks) == 1
    assert marks[0].get_marker() == "X"
    assert same_color(marks[0].get_markerfacecolor(), COLLISION_COLOUR)
    np.testing.assert_allclose(marks[0].get_xydata()[0], result.collisions[0].position[:2])
    assert [t.get_text() for t in ax.texts if _gid(t) == "collision-label"] == ["a × fish-1"]

    # Starts and goals, and a legend that names the symbols.
    for auv in loaded.scenario.auvs:
        assert any(
            ln.get_marker() == "o" and np.allclose(ln.get_xydata()[0], auv.start[:2])
            for ln in ax.lines
        )
    labels = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert "global path" in labels and "collision (1)" in labels
    assert "off the global path (2 stretches)" in labels
    assert "… where it begins (3 markers)" in labels
    assert any(lab.startswith("b executed (arrived 40 s)") for lab in labels)
    assert info.success is False and info.verdict.startswith("FAILED")
    assert "not arrived: a" in info.verdict and "1 collision" in info.verdict


def test_3d_view_draws_tracks_balls_and_collisions(scene):
    env, loaded, result = scene
    fig, info = mission_3d_figure(env, loaded.scenario, result)
    ax = fig.axes[0]
    assert ax.name == "3d"
    assert info.n_executed_lines == 2 and info.n_global_lines == 2
    assert info.n_obstacle_tracks == 2
    assert info.n_deviation_markers == 3 == _red_ball_count(ax)
    assert info.n_collision_markers == 1
    collision = next(c for c in ax.collections if _gid(c) == "collision")
    assert len(collision.get_offsets()) == 1
    colours = auv_colours(loaded.scenario)
    for name, line in _by_gid(ax, "executed").items():
        assert to_hex(line.get_color()) == to_hex(colours[name])


def test_timeline_panels_only_while_under_way(scene):
    _, loaded, result = scene
    fig, info = mission_timeline_figure(result, 5.0, delta_min=3.0)
    assert info.n_panels == 3 and len(info.panel_titles) == 3
    ax_sep, ax_clr, ax_spd = fig.axes[:3]
    assert ax_sep.get_shared_x_axes().joined(ax_sep, ax_spd)

    # (a) the least separation, with d_safe as a labelled line.
    d_safe = next(ln for ln in ax_sep.lines if _gid(ln) == "d_safe")
    assert np.allclose(d_safe.get_ydata(), 5.0) and d_safe.get_label() == "d_safe = 5 m"
    sep = next(ln for ln in ax_sep.lines if _gid(ln) == "separation")
    assert np.isfinite(sep.get_ydata()).sum() == B_ARRIVES  # inf while only "a" is under way
    assert info.d_safe == 5.0

    # (b), (c): "b" is drawn up to its arrival step, "a" throughout; in the AUVs' colours.
    colours = auv_colours(loaded.scenario)
    assert info.auv_colours == tuple(colours[n] for n in result.names)
    expected = {"a": STEPS + 1, "b": B_ARRIVES + 1}
    for ax, prefix in ((ax_clr, "clearance"), (ax_clr, "d_safe_dynamic"), (ax_spd, "speed")):
        lines = _by_gid(ax, prefix)
        assert sorted(lines) == ["a", "b"]
        for name, line in lines.items():
            assert np.isfinite(line.get_ydata()).sum() == expected[name]
            assert to_hex(line.get_color()) == to_hex(colours[name])
    for name, line in _by_gid(ax_clr, "d_safe_dynamic").items():
        assert line.get_linestyle() == "--"
        i = result.names.index(name)
        ok = np.isfinite(line.get_ydata())
        np.testing.assert_allclose(line.get_ydata()[ok], result.trace.d_safe_dynamic[ok, i])
    delta = next(ln for ln in ax_clr.lines if _gid(ln) == "delta_min")
    assert np.allclose(delta.get_ydata(), 3.0) and info.delta_min == 3.0

    # One recovery and one replan, ticked on every panel.
    assert (info.n_recovery_ticks, info.n_replan_ticks) == (1, 1)
    for ax in (ax_sep, ax_clr, ax_spd):
        for kind, t in (("recovery", 30.0), ("replan", 20.0)):
            ticks = [c for c in ax.collections if _gid(c) == f"event:{kind}"]
            assert len(ticks) == 1 and isinstance(ticks[0], LineCollection)
            segs = ticks[0].get_segments()
            assert len(segs) == 1 and np.allclose(segs[0][:, 0], t)
            assert same_color(ticks[0].get_colors()[0], EVENT_COLOURS[kind])


def test_timeline_without_delta_min_or_events():
    quiet = synthetic_result()
    quiet.events = [e for e in quiet.events if e["event"] not in ("recovery", "replan")]
    fig, info = mission_timeline_figure(quiet, 5.0, colours={"a": "#000000"})
    assert info.delta_min is None
    assert (info.n_recovery_ticks, info.n_replan_ticks) == (0, 0)
    assert not any(_gid(ln) == "delta_min" for ln in fig.axes[1].lines)
    assert info.auv_colours[0] == "#000000"  # the given colour; "b" keeps its default


def test_a_successful_mission_says_so(scene):
    env, loaded, _ = scene
    result = synthetic_result()
    result.reached = {"a": True, "b": True}
    result.collisions = []
    fig, info = mission_top_figure(env, loaded, result)
    assert info.success is True and info.verdict.startswith("SUCCESS")
    assert info.n_collision_markers == 0
    assert not [ln for ln in fig.axes[0].lines if _gid(ln) == "collision"]


@pytest.mark.parametrize("which", ["top", "3d", "timeline"])
def test_failed_save_leaves_no_file(which, scene, tmp_path, monkeypatch):
    env, loaded, result = scene
    target = tmp_path / "mission.png"
    target.write_bytes(b"old")
    fresh = tmp_path / "fresh.png"

    def broken_savefig(self, fname, **kwargs):
        with open(fname, "wb") as fh:
            fh.write(PNG_SIGNATURE + b"half")
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    draw = {
        "top": lambda p: plot_mission_top(env, loaded, result, p),
        "3d": lambda p: plot_mission_3d(env, loaded, result, p),
        "timeline": lambda p: plot_mission_timeline(result, 5.0, p),
    }[which]
    for path in (target, fresh):
        with pytest.raises(OSError, match="disk full"):
            draw(path)
    assert target.read_bytes() == b"old"  # the previous file is untouched
    assert [p.name for p in tmp_path.iterdir()] == ["mission.png"]


# --- legibility of the top view (issue 14) ---------------------------------------------


def _map_box_inches(fig, ax) -> tuple[float, float]:
    ax.apply_aspect()
    pos = ax.get_position()
    w, h = fig.get_size_inches()
    return pos.width * w, pos.height * h


@pytest.mark.parametrize("width", [100.0, 300.0])
def test_top_view_follows_the_domains_aspect(scene, small_scenario_text, width):
    """The map fills its box at the domain's aspect: a 300 × 80 m domain gets a wide, low
    figure, not a square one that is mostly white."""
    _, _, result = scene
    text = small_scenario_text.replace("x = [0.0, 100.0]", f"x = [0.0, {width}]")
    loaded = parse_scenario(text)
    env = build_environment(loaded.scenario)
    fig, _ = mission_top_figure(env, loaded, result)
    ax = fig.axes[0]
    planned = ax.get_position().frozen()
    box_w, box_h = _map_box_inches(fig, ax)
    assert box_w / box_h == pytest.approx(width / 80.0, rel=0.02)
    # The equal-aspect map was given a box of its own shape: nothing was shrunk away.
    drawn = ax.get_position()
    assert drawn.width == pytest.approx(planned.width, rel=0.02)
    assert drawn.height == pytest.approx(planned.height, rel=0.02)
    fig_w, fig_h = fig.get_size_inches()
    if width == 300.0:
        assert fig_h < 0.75 * fig_w  # a low figure for a wide strait
        # the map, not white space: 0.16 in the square figure this used to be
        assert (box_w * box_h) / (fig_w * fig_h) > 0.28


def test_top_view_says_each_label_once(scene):
    """Three hits of the seabed: three marks, one label with the count; every text of the
    view is unique; every moving obstacle's end is named."""
    env, loaded, result = scene
    base = result.collisions[0]
    hits = [replace(base, with_="seabed", kind="below_seabed", t=10.0 * k) for k in range(3)]
    fig, info = mission_top_figure(env, loaded, replace(result, collisions=[base, *hits]))
    ax = fig.axes[0]
    assert info.n_collision_markers == 4
    texts = [t.get_text() for t in ax.texts if _gid(t) == "collision-label"]
    assert sorted(texts) == ["a × fish-1", "a × seabed (3)"]
    ends = [t.get_text() for t in ax.texts if _gid(t) == "obstacle-label"]
    assert ends == [f"{name} end" for name in result.obstacle_names]
    every = [t.get_text() for t in ax.texts if t.get_text()]
    for name in result.names:  # an AUV's name marks its start and its goal
        assert every.count(name) == 2
    others = [t for t in every if t not in result.names]
    assert len(others) == len(set(others)), others


def test_deviation_markers_merge_into_stretches():
    """A long excursion marked every 10 m is one stretch; a second excursion further
    along is another."""
    s = np.linspace(0.0, 500.0, 501)  # a straight track, 1 m steps
    track = np.column_stack([s, np.zeros_like(s), np.zeros_like(s)])
    first = track[100:301:10]  # 21 markers over 200 m
    second = track[[400, 410]]
    stretches = deviation_stretches(track, np.vstack([first, second]), spacing=10.0)
    assert stretches == [(100, 300), (400, 410)]
    assert deviation_stretches(track, np.zeros((0, 3)), spacing=10.0) == []
    assert count_labels(["x", "y", "x", "x"]) == [("x", 3, 0), ("y", 1, 1)]


def test_start_and_goal_labels_keep_off_each_other_and_the_tracks(scene):
    """The AUVs' labels go behind their starts and beyond their goals: none overlaps
    another label, and none sits on an executed track."""
    env, loaded, result = scene
    fig, _ = mission_top_figure(env, loaded, result)
    ax = fig.axes[0]
    renderer = fig.canvas.get_renderer()
    names = set(result.names)
    auv = [t for t in ax.texts if t.get_text() in names]
    assert len(auv) == 2 * len(names)
    boxes = [t.get_window_extent(renderer) for t in ax.texts if t.get_text()]
    tracks = [ax.transData.transform(p[:, :2]) for p in result.executed_paths]
    for text in auv:
        box = text.get_window_extent(renderer)
        assert sum(box.overlaps(other) for other in boxes) == 1, text.get_text()  # itself
        for xy in tracks:
            inside = (
                (xy[:, 0] > box.x0)
                & (xy[:, 0] < box.x1)
                & (xy[:, 1] > box.y0)
                & (xy[:, 1] < box.y1)
            )
            assert not inside.any(), text.get_text()
