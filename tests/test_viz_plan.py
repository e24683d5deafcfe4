"""The plan figures: valid PNGs, written atomically, showing the paths and the violations."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from matplotlib import _pylab_helpers
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PathCollection
from matplotlib.colors import same_color, to_hex, to_rgba_array
from matplotlib.image import imread
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from auvfleet.environment.build import build_environment
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario import load_scenario
from auvfleet.validation import Violation
from auvfleet.viz import (
    PlanFigureInfo,
    auv_colours,
    convergence_figure,
    convergence_many_figure,
    environment_figure,
    fitness_yscale,
    plan_3d_figure,
    plan_top_figure,
    plot_convergence,
    plot_convergence_many,
    plot_plan_3d,
    plot_plan_top,
)
from auvfleet.viz._figure import VIOLATION_COLOUR
from auvfleet.viz.plan_figures import TIME_TICK, _violation_label

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def planned():
    """The default scenario, its environment and one plan at a tiny budget (infeasible)."""
    loaded = load_scenario("default")
    env = build_environment(loaded.scenario)
    result = plan_fleet(
        loaded.scenario, env, algorithm="pso", seed=0, params={"particles": 20, "iterations": 10}
    )
    if len(result.violations) < 2:
        # Tiny budgets give infeasible plans; should this one be (nearly) feasible, two
        # made-up violations on its first path keep the tests of the markers meaningful.
        p = result.paths[0]
        made_up = [
            Violation(p.auv, "below_seabed", float(p.t[50]), tuple(p.points[50]), "made up"),
            Violation(p.auv, "inside_solid", float(p.t[120]), tuple(p.points[120]), "made up"),
        ]
        report = replace(result.validation, feasible=False, violations=made_up)
        result = replace(result, feasible=False, validation=report)
    return env, loaded.scenario, result


@pytest.fixture(scope="module")
def clean(planned):
    """The same plan with its violations removed: what a feasible plan looks like."""
    _, _, result = planned
    report = replace(result.validation, feasible=True, violations=[])
    return replace(result, feasible=True, validation=report)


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


def _gid(artist) -> str:
    gid = artist.get_gid()
    return gid if isinstance(gid, str) else ""


def _path_lines(ax) -> dict[str, Line2D]:
    """The path line of every AUV, by AUV name."""
    return {_gid(ln).split(":", 1)[1]: ln for ln in ax.lines if _gid(ln).startswith("path:")}


def _red_artists(fig) -> list:
    """Every line marker or scatter drawn in the violation colour (legends included)."""
    red = []
    legend_lines = [h for leg in fig.legends for h in leg.legend_handles if isinstance(h, Line2D)]
    for k, ax in enumerate(fig.axes):
        for line in [*ax.lines, *(legend_lines if k == 0 else [])]:
            if line.get_marker() not in (None, "None", "", " ") and same_color(
                line.get_markerfacecolor(), VIOLATION_COLOUR
            ):
                red.append(line)
        for coll in ax.collections:
            if isinstance(coll, PathCollection):
                faces = to_rgba_array(coll.get_facecolors())
                if any(same_color(f, VIOLATION_COLOUR) for f in faces):
                    red.append(coll)
    return red


# --- every figure writes a PNG, atomically ---------------------------------------------------


@pytest.mark.slow
def test_every_figure_writes_a_png(planned, tmp_path):
    env, scenario, result = planned
    out = tmp_path / "figs"  # a missing folder is created
    infos = [
        plot_plan_top(env, scenario, result, out / "plan_top.png"),
        plot_plan_3d(env, scenario, result, str(out / "plan_3d.png")),  # str accepted
        plot_convergence(result, out / "convergence.png"),
        plot_convergence_many([result, result.optimization], out / "many.png"),
    ]
    for info, name in zip(infos, ["plan_top", "plan_3d", "convergence", "many"], strict=True):
        assert isinstance(info, PlanFigureInfo)
        assert info.path == out / f"{name}.png"
        _check_png(info.path)
    # No temporary left behind, nothing registered with pyplot.
    assert sorted(p.name for p in out.iterdir()) == [
        "convergence.png",
        "many.png",
        "plan_3d.png",
        "plan_top.png",
    ]
    assert _pylab_helpers.Gcf.get_num_fig_managers() == 0


# --- the top view ------------------------------------------------------------------------------


def test_plan_top_shows_paths_in_auv_colours(planned):
    env, scenario, result = planned
    fig, info = plan_top_figure(env, scenario, result)
    assert isinstance(fig.canvas, FigureCanvasAgg)
    ax = fig.axes[0]
    assert ax.get_aspect() == 1.0
    assert fig.axes[1].get_ylabel() == "depth [m]"  # the depth colour bar
    assert sum(fig.axes[1].get_ylim()) > 0 and fig.axes[1].yaxis_inverted()

    names = [a.name for a in scenario.auvs]
    lines = _path_lines(ax)
    assert sorted(lines) == sorted(names) == sorted(info.auv_names)
    assert info.n_path_lines == len(lines) == len(result.paths) == len(scenario.auvs)
    colours = auv_colours(scenario)
    assert len(set(colours.values())) == len(names)  # one colour per AUV
    for p, col in zip(result.paths, info.auv_colours, strict=True):
        assert to_hex(lines[p.auv].get_color()) == to_hex(col) == to_hex(colours[p.auv])
        np.testing.assert_allclose(lines[p.auv].get_xydata(), p.points[:, :2])
        knots = next(ln for ln in ax.lines if _gid(ln) == f"knots:{p.auv}")
        np.testing.assert_allclose(knots.get_xydata(), p.knots[:, :2])

    # The same colours as the environment figure's start markers of the same AUVs.
    fig_env, _ = environment_figure(env, scenario)
    top_env = fig_env.axes[1]
    for auv in scenario.auvs:
        start = next(
            ln
            for ln in top_env.lines
            if ln.get_marker() == "o" and np.allclose(ln.get_xydata()[0], auv.start[:2])
        )
        assert to_hex(start.get_markerfacecolor()) == to_hex(colours[auv.name])


def test_plan_top_time_ticks_are_equal_times(planned):
    env, scenario, result = planned
    fig, info = plan_top_figure(env, scenario, result)
    ax = fig.axes[0]
    assert info.time_tick == TIME_TICK
    for p, n in zip(result.paths, info.n_time_ticks, strict=True):
        expected = np.arange(TIME_TICK, p.t[-1], TIME_TICK)
        assert n == expected.size > 0
        ticks = next(ln for ln in ax.lines if _gid(ln) == f"ticks:{p.auv}")
        want = np.column_stack([np.interp(expected, p.t, p.points[:, c]) for c in (0, 1)])
        np.testing.assert_allclose(ticks.get_xydata(), want)


def test_plan_top_marks_every_violation_and_threat_band(planned):
    env, scenario, result = planned
    assert not result.feasible and result.violations  # a tiny budget: infeasible
    fig, info = plan_top_figure(env, scenario, result)
    ax = fig.axes[0]
    marks = [ln for ln in ax.lines if _gid(ln) == "violation"]
    assert info.n_violation_markers == len(marks) == len(result.violations)
    assert len(_red_artists(fig)) == len(result.violations) + 1  # + the legend's symbol
    for mark, v in zip(marks, result.violations, strict=True):
        assert same_color(mark.get_markerfacecolor(), VIOLATION_COLOUR)
        np.testing.assert_allclose(mark.get_xydata()[0], v.position[:2])
    labels = [t for t in ax.texts if _gid(t) == "violation-label"]
    assert [t.get_text() for t in labels] == list(info.violation_labels)
    # One label per distinct text, counting the markers it names: never the same text
    # twice over (issue 14: "below seabedbelow seabed").
    texts = [_violation_label(v) for v in result.violations]
    expected = []
    for text in dict.fromkeys(texts):
        n = texts.count(text)
        expected.append(text if n == 1 else f"{text} ({n})")
    assert list(info.violation_labels) == expected
    assert len(set(info.violation_labels)) == len(info.violation_labels)
    kinds = {"outside_domain": "domain", "below_seabed": "seabed", "inside_solid": "in "}
    for v in result.violations:
        assert any(kinds.get(v.kind, "") in text for text in info.violation_labels)

    # Title: algorithm, seed, verdict in red, path length and total fitness.
    title = fig.get_suptitle()
    assert "pso" in title and "seed 0" in title
    assert "path length" in title and "total fitness" in title
    assert f"{result.metrics['path_length']:.0f} m" in title
    verdict = next(t for t in fig.texts if _gid(t) == "verdict")
    assert verdict.get_text().startswith("INFEASIBLE") and info.feasible is False
    assert same_color(verdict.get_color(), VIOLATION_COLOUR)

    # A dashed threat band δ_min around every solid.
    delta = scenario.safety.delta_min
    bands = [p for p in ax.patches if _gid(p) == "threat-band"]
    assert len(bands) == len(scenario.cylinders) + len(scenario.cuboids)
    assert all(b.get_linestyle() not in ("-", "solid") for b in bands)
    radii = sorted(b.get_radius() for b in bands if isinstance(b, Circle))
    assert radii == pytest.approx(sorted(c.radius + delta for c in scenario.cylinders))
    # The view covers the domain (and any path that leaves it).
    (x0, x1), (y0, _), _ = env.bounds
    assert ax.get_xlim()[0] <= x0 and ax.get_xlim()[1] >= x1
    assert ax.get_ylim()[0] <= min(y0, min(v.position[1] for v in result.violations))


# --- the 3-D view -------------------------------------------------------------------------------


def test_plan_3d_shares_colours_and_marks_violations(planned):
    env, scenario, result = planned
    fig, info = plan_3d_figure(env, scenario, result)
    ax = fig.axes[0]
    assert ax.name == "3d"
    _, info_top = plan_top_figure(env, scenario, result)
    assert info.auv_names == info_top.auv_names
    assert info.auv_colours == info_top.auv_colours

    lines = _path_lines(ax)
    assert info.n_path_lines == len(lines) == len(scenario.auvs)
    colours = auv_colours(scenario)
    for name, line in lines.items():
        assert to_hex(line.get_color()) == to_hex(colours[name])
        hidden = [ln for ln in ax.lines if _gid(ln) == f"path-hidden:{name}"]
        for part in hidden:  # hidden parts: the same colour, another style
            assert to_hex(part.get_color()) == to_hex(colours[name])
            assert part.get_linestyle() != line.get_linestyle()
        # Every sample is drawn, in one style or the other.
        x = np.asarray(line.get_data_3d()[0], dtype=float)
        shown = np.isfinite(x)
        for part in hidden:
            shown |= np.isfinite(np.asarray(part.get_data_3d()[0], dtype=float))
        assert shown.all()

    marks = [c for c in ax.collections if _gid(c) == "violation"]
    assert len(marks) == 1
    assert info.n_violation_markers == len(marks[0].get_offsets()) == len(result.violations)
    assert same_color(marks[0].get_facecolors()[0], VIOLATION_COLOUR)
    assert len(_red_artists(fig)) == 2  # the markers and the legend's symbol
    assert "INFEASIBLE" in info.verdict and "pso" in fig.get_suptitle()


def test_feasible_plan_draws_no_red_markers(planned, clean):
    env, scenario, _ = planned
    fig_top, info_top = plan_top_figure(env, scenario, clean)
    fig_3d, info_3d = plan_3d_figure(env, scenario, clean)
    for fig, info in ((fig_top, info_top), (fig_3d, info_3d)):
        assert info.n_violation_markers == 0 and info.feasible is True
        assert _red_artists(fig) == []
        assert not [a for ax in fig.axes for a in ax.get_children() if _gid(a) == "violation"]
        verdict = next(t for t in fig.texts if _gid(t) == "verdict")
        assert verdict.get_text().startswith("FEASIBLE")
        assert not same_color(verdict.get_color(), VIOLATION_COLOUR)
        assert info.n_path_lines == len(scenario.auvs)


def test_plan_figures_accept_a_loaded_scenario(planned):
    env, _, result = planned
    _, info = plan_top_figure(env, load_scenario("default"), result)
    assert info.n_path_lines == len(result.paths)


# --- convergence --------------------------------------------------------------------------------


def _history_result(planned, best, mean=None, stop=None, algorithm=None):
    """The fixture's optimizer result with another history (and stop iteration)."""
    _, _, result = planned
    opt = result.optimization
    best = np.asarray(best, dtype=float)
    n = best.size
    history = {
        "best": best,
        "mean": np.asarray(mean if mean is not None else 2.0 * best, dtype=float),
        "diversity": np.linspace(1.0, 0.1, n),
    }
    return replace(
        opt,
        history=history,
        nit=n - 1,
        stop_iteration=n - 1 if stop is None else stop,
        algorithm=algorithm or opt.algorithm,
        fun=float(best[-1]),
    )


def test_convergence_curve_has_every_iteration(planned):
    _, _, result = planned
    opt = result.optimization
    fig, info = convergence_figure(result)
    ax_fit, ax_div = fig.axes[:2]
    best = next(ln for ln in ax_fit.lines if _gid(ln) == "best")
    assert len(best.get_xdata()) == opt.nit + 1 == info.n_points[0]
    np.testing.assert_allclose(best.get_ydata(), opt.history["best"])
    div = next(ln for ln in ax_div.lines if _gid(ln) == "diversity")
    np.testing.assert_allclose(div.get_ydata(), opt.history["diversity"])
    # The log/linear choice follows the rule: log beyond two decades of finite values.
    values = np.r_[opt.history["best"], opt.history["mean"], opt.fun]
    values = values[np.isfinite(values)]
    spans = values.min() > 0 and np.log10(values.max() / values.min()) > 2
    assert info.yscale == ax_fit.get_yscale() == ("log" if spans else "linear")
    title = fig.get_suptitle()
    assert opt.algorithm in title and f"{opt.nfev} evaluations" in title
    assert info.n_panels == 2 and ax_div.get_xlabel() == "iteration"


def test_convergence_log_scale_nan_means_and_stop(planned):
    n = 31
    best = np.geomspace(1e6, 1e2, n)  # four decades
    mean = 3.0 * best
    mean[[0, 5, 6]] = np.nan
    opt = _history_result(planned, best, mean, stop=20)
    fig, info = convergence_figure(opt)
    ax = fig.axes[0]
    assert info.yscale == "log" == ax.get_yscale()
    mean_line = next(ln for ln in ax.lines if _gid(ln) == "mean")
    assert len(mean_line.get_xdata()) == n - 3  # the NaN means are skipped
    assert np.isfinite(mean_line.get_ydata()).all()
    assert 5 not in mean_line.get_xdata()
    stops = [ln for ln in ax.lines if _gid(ln) == "stop"]
    assert len(stops) == 1 and stops[0].get_xdata()[0] == 20 == info.stop_iteration
    assert "pso" in fig.get_suptitle() and "seed" not in fig.get_suptitle()

    # One decade, and a run that never stopped early: linear, no stop mark.
    flat = _history_result(planned, np.linspace(200.0, 50.0, n))
    fig, info = convergence_figure(flat)
    assert info.yscale == "linear" == fig.axes[0].get_yscale()
    assert info.stop_iteration is None
    assert not [ln for ln in fig.axes[0].lines if _gid(ln) == "stop"]


def test_fitness_yscale_rule():
    assert fitness_yscale([1.0, 100.0]) == "linear"  # exactly two decades
    assert fitness_yscale([1.0, 100.1]) == "log"
    assert fitness_yscale([1.0, np.nan], [1e4]) == "log"
    assert fitness_yscale([-1.0, 1e4]) == "linear"  # a log axis cannot show ≤ 0
    assert fitness_yscale([np.inf, np.nan]) == "linear"


def test_convergence_many_one_colour_per_algorithm(planned, tmp_path):
    _, _, result = planned
    n = 11
    runs = [
        result,
        _history_result(planned, np.linspace(9e4, 5e4, n)),
        _history_result(planned, np.linspace(8e4, 4e4, n), algorithm="ga"),
    ]
    fig, info = convergence_many_figure(runs, labels=["a", "b", "c"])
    ax = fig.axes[0]
    curves = [ln for ln in ax.lines if _gid(ln).startswith("best:")]
    assert len(curves) == 3 and info.curve_labels == ("a", "b", "c")
    assert info.n_points == (result.optimization.nit + 1, n, n)
    c_pso1, c_pso2, c_ga = (to_hex(ln.get_color()) for ln in curves)
    assert c_pso1 == c_pso2 != c_ga
    assert info.curve_colours == (c_pso1, c_pso2, c_ga)
    assert curves[0].get_linestyle() != curves[1].get_linestyle()  # runs stay apart
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert [t.split(":")[0] for t in legend] == ["a", "b", "c"]
    # Default labels name the algorithm, and the seed of a plan.
    _, info = convergence_many_figure(runs)
    assert info.curve_labels[0] == "pso (seed 0)" and info.curve_labels[2] == "ga"
    with pytest.raises(ValueError, match="labels"):
        convergence_many_figure(runs, labels=["a"])
    with pytest.raises(ValueError, match="no results"):
        plot_convergence_many([], tmp_path / "x.png")
    assert list(tmp_path.iterdir()) == []
