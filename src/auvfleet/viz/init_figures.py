"""Scatter figures of initial swarms (the paper's Figs 3–5): where the particles' knots lie.

:func:`plot_init_scatter` draws one top-view panel per initialisation method — random,
Chebyshev, Chebyshev + pre-iteration, CPB (:mod:`auvfleet.planning.init_quality`) — with
every particle's knots (x, y) coloured by AUV over the depth contours, the solids, the
seamount tops and the AUVs' starts and goals; the CPB panel adds the Voronoi ridges between
obstacles and the critical channels (:mod:`auvfleet.planning.channels`) the injected
particles were routed through. Each panel's title names the method and its measures.

The scene is drawn by :mod:`auvfleet.viz._scene`, as in the environment figure, and the
conventions are those of :mod:`auvfleet.viz._figure`: a private
:class:`~matplotlib.figure.Figure` with its own
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg` (never pyplot), cmocean ``deep``
for depth, the AUV colours of the other figures, and PNGs written atomically (a temporary
sibling, then :func:`os.replace`). Frame and units: docs/model.md (ENU, metres; depth = z_max − z).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from numpy.typing import ArrayLike

from auvfleet.environment.environment import Environment
from auvfleet.planning.channels import (
    CriticalChannels,
    critical_channels,
    default_nav_height,
    default_w_safe,
)
from auvfleet.planning.init_quality import quality_measures
from auvfleet.planning.problem import fleet_settings
from auvfleet.planning.resolution import path_resolution
from auvfleet.scenario.load import LoadedScenario
from auvfleet.scenario.model import Scenario
from auvfleet.viz._figure import DPI, TEXT_HALO, finish, scenario_of
from auvfleet.viz._scene import depth_scale, draw_top_view, solid_legend_handles
from auvfleet.viz.palette import AUV_COLOURS

__all__ = ["InitFigureInfo", "init_scatter_figure", "plot_init_scatter"]

#: Size [in] of one panel; the figure is two panels wide.
PANEL_SIZE = (6.4, 6.6)

#: Methods whose panel shows the critical channels.
CHANNEL_PANELS = ("cpb",)

_CHANNEL = "#39ff14"  # critical channel: bright green, haloed, reads on every depth colour
_RIDGE = "white"  # other Voronoi ridges between obstacles
_CHANNEL_HALO = [patheffects.Stroke(linewidth=4.6, foreground="0.1"), patheffects.Normal()]


@dataclass(frozen=True)
class InitFigureInfo:
    """What an initialisation scatter figure shows, for callers and tests to check.

    Attributes
    ----------
    n_panels : int
        Data panels drawn (one per method; the colour bar not counted).
    panel_titles : tuple of str
        Title of every panel, in drawing order.
    methods : tuple of str
        The method of every panel.
    n_knots : tuple of int
        Knots drawn in every panel (P·M·D).
    n_injected : tuple of int
        Particles drawn as injected in every panel.
    n_critical : int
        Critical channels drawn (in the channel panels).
    measures : dict
        The measures of every method (:func:`~auvfleet.planning.init_quality.quality_measures`).
    color_label : str
        Label of the colour bar.
    color_limits : tuple of float
        (vmin, vmax) of the depth scale [m].
    path : Path or None
        The PNG written, if any.
    """

    n_panels: int
    panel_titles: tuple[str, ...]
    methods: tuple[str, ...]
    n_knots: tuple[int, ...]
    n_injected: tuple[int, ...]
    n_critical: int
    measures: dict
    color_label: str
    color_limits: tuple[float, float]
    path: Path | None = None


def plot_init_scatter(
    env: Environment,
    scenario: Scenario | LoadedScenario,
    populations: Mapping[str, ArrayLike],
    path: str | os.PathLike,
    *,
    channels: CriticalChannels | None = None,
    injected: Mapping[str, Iterable[int]] | None = None,
    measures: Mapping[str, Mapping[str, float]] | None = None,
) -> InitFigureInfo:
    """Draw the initial swarms, one top-view panel per method, and write a PNG.

    Parameters
    ----------
    env : Environment
        The scene the populations were drawn in.
    scenario : Scenario or LoadedScenario
        The scenario ``env`` was built from (AUVs, seamounts, safety distances).
    populations : mapping of str to array_like, shape (P, M·D·3)
        Decision vectors per method, (AUV, knot, coordinate) layout, e.g. from
        :func:`~auvfleet.planning.init_quality.initial_populations`.
    path : str or PathLike
        The PNG to write; missing folders are created.
    channels : CriticalChannels, optional
        The channels to draw in the ``cpb`` panel; by default those of the scenario with the
        planner's defaults (:func:`~auvfleet.planning.channels.problem_channels`' choices).
    injected : mapping of str to row indices, optional
        Particles to draw emphasised per method (the injected ones; for ``cpb`` the last
        :func:`~auvfleet.planning.optimizers.seeding.injected_count` rows).
    measures : mapping, optional
        Measures per method for the titles; computed with
        :func:`~auvfleet.planning.init_quality.quality_measures` if omitted.

    Returns
    -------
    InitFigureInfo
        What was drawn, with ``path`` set to the file written.
    """
    fig, info = init_scatter_figure(
        env, scenario, populations, channels=channels, injected=injected, measures=measures
    )
    return finish(fig, info, path)


def init_scatter_figure(
    env: Environment,
    scenario: Scenario | LoadedScenario,
    populations: Mapping[str, ArrayLike],
    *,
    channels: CriticalChannels | None = None,
    injected: Mapping[str, Iterable[int]] | None = None,
    measures: Mapping[str, Mapping[str, float]] | None = None,
) -> tuple[Figure, InitFigureInfo]:
    """Build the scatter figure without saving it; see :func:`plot_init_scatter`.

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : InitFigureInfo
        ``path`` is None.
    """
    scenario = scenario_of(scenario)
    if not populations:
        raise ValueError("populations must name at least one method")
    n_auvs = len(scenario.auvs)
    lower, upper = env.bounds[:, 0], env.bounds[:, 1]  # per coordinate (x, y, z)
    pops = {k: np.asarray(v, dtype=np.float64) for k, v in populations.items()}
    for name, X in pops.items():
        if X.ndim != 2 or X.shape[1] % (3 * n_auvs) != 0:
            raise ValueError(
                f"populations[{name!r}]: shape {X.shape} is not (P, {n_auvs}·D·3) for {n_auvs} AUVs"
            )
    if measures is None:
        measures = {
            k: quality_measures(
                X, np.tile(lower, X.shape[1] // 3), np.tile(upper, X.shape[1] // 3), n_auvs=n_auvs
            )
            for k, X in pops.items()
        }
    methods = tuple(pops)
    if channels is None and any(m in CHANNEL_PANELS for m in methods):
        settings = fleet_settings(scenario, path_resolution(scenario, env))
        channels = critical_channels(
            env,
            scenario.seamounts,
            default_w_safe(settings),
            nav_height=default_nav_height(settings),
            altitude_min=float(np.max(settings.altitude_min)),
        )

    norm, cmap = depth_scale(env)
    ncols = min(2, len(methods))
    nrows = int(np.ceil(len(methods) / ncols))
    fig = Figure(
        figsize=(PANEL_SIZE[0] * ncols + 1.2, PANEL_SIZE[1] * nrows + 1.0),
        dpi=DPI,
        layout="constrained",
    )
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)
    titles, n_knots, n_inj = [], [], []
    n_critical = 0
    mappable = None
    for k, method in enumerate(methods):
        ax = axes[k // ncols, k % ncols]
        mappable, _, _ = draw_top_view(ax, env, scenario, norm, cmap)
        X = pops[method]
        knots = X.reshape(X.shape[0], n_auvs, -1, 3)
        rows = np.zeros(X.shape[0], dtype=bool)
        if injected is not None and method in injected:
            rows[np.asarray(list(injected[method]), dtype=np.int64)] = True
        for m in range(n_auvs):
            col = AUV_COLOURS[m % len(AUV_COLOURS)]
            plain = knots[~rows, m]
            ax.scatter(
                plain[..., 0].ravel(),
                plain[..., 1].ravel(),
                s=5,
                c=col,
                edgecolors="k",
                linewidths=0.2,
                alpha=0.8,
                zorder=8,
            )
            if rows.any():
                inj = knots[rows, m]
                ax.scatter(
                    inj[..., 0].ravel(),
                    inj[..., 1].ravel(),
                    s=26,
                    marker="D",
                    c=col,
                    edgecolors="k",
                    linewidths=0.8,
                    zorder=10,
                )
        if method in CHANNEL_PANELS and channels is not None:
            n_critical = max(n_critical, _draw_channels(ax, channels))
        title = _panel_title(method, measures.get(method, {}))
        ax.set_title(title, fontsize=9.5)
        ax.label_outer()
        titles.append(title)
        n_knots.append(int(knots[..., 0].size))
        n_inj.append(int(rows.sum()))
    for k in range(len(methods), nrows * ncols):
        axes[k // ncols, k % ncols].set_visible(False)
    cbar = fig.colorbar(mappable, ax=axes, shrink=0.8, pad=0.01, aspect=35)
    cbar.set_label("depth [m]")
    cbar.ax.invert_yaxis()
    fig.legend(
        handles=_legend_handles(scenario, injected is not None, channels is not None),
        loc="outside lower center",
        ncol=5,
        frameon=False,
        fontsize=9,
    )
    fig.suptitle(
        f"Initial swarms on scenario '{scenario.name}': every particle's knots (x, y) — "
        f"{next(iter(pops.values())).shape[0]} particles",
        fontsize=12,
    )
    info = InitFigureInfo(
        n_panels=len(methods),
        panel_titles=tuple(titles),
        methods=methods,
        n_knots=tuple(n_knots),
        n_injected=tuple(n_inj),
        n_critical=n_critical,
        measures={k: dict(v) for k, v in measures.items()},
        color_label="depth [m]",
        color_limits=(float(norm.vmin), float(norm.vmax)),
    )
    return fig, info


def _panel_title(method: str, m: Mapping[str, float]) -> str:
    """Method and measures: CD of the (x, y) knots, near-bound shares, NN spread."""
    if not m:
        return method
    return (
        f"{method}\nCD(x, y) = {m['cd_xy']:.4f}; near a bound: "
        f"{100 * m['near_bound_coords']:.0f} % of coords, "
        f"{100 * m['near_bound_particles']:.0f} % of particles\n"
        f"nearest-neighbour distance {m['nn_mean']:.2f} ± {m['nn_std']:.2f} "
        f"(CV {m['nn_cv']:.2f}, unit box)"
    )


def _draw_channels(ax, channels: CriticalChannels) -> int:
    """Voronoi ridges between obstacles (thin) and the critical channels (bold, with W)."""
    for r in range(channels.n_ridges):
        (x0, y0), (x1, y1) = channels.segments[r]
        if channels.critical[r]:
            ax.plot(
                [x0, x1], [y0, y1], color=_CHANNEL, lw=3.0, zorder=9, path_effects=_CHANNEL_HALO
            )
            throat = channels.points[r, int(np.argmin(channels.point_widths[r]))]
            ax.annotate(
                f"W = {channels.widths[r]:.1f} m",
                tuple(throat),
                xytext=(6, 6),
                textcoords="offset points",
                fontsize=8,
                zorder=12,
                path_effects=TEXT_HALO,
            )
        else:
            ax.plot([x0, x1], [y0, y1], color=_RIDGE, lw=0.9, ls="--", alpha=0.8, zorder=7)
    return channels.n_critical


def _legend_handles(scenario: Scenario, injected: bool, channels: bool) -> list[Artist]:
    """Legend entries: knots per AUV, injected particles, ridges and channels, solids."""
    handles: list[Artist] = []
    for i, auv in enumerate(scenario.auvs):
        col = AUV_COLOURS[i % len(AUV_COLOURS)]
        handles.append(
            Line2D([], [], ls="", marker="o", ms=5, mfc=col, mec="k", label=f"{auv.name} knots")
        )
    if injected:
        handles.append(
            Line2D([], [], ls="", marker="D", ms=6, mfc="0.8", mec="k", label="injected particle")
        )
    if channels:
        handles += [
            Line2D(
                [],
                [],
                color=_CHANNEL,
                lw=3.0,
                path_effects=_CHANNEL_HALO,
                label="critical channel (W_safe ≤ W ≤ 2·W_safe)",
            ),
            Line2D([], [], color="0.5", lw=0.9, ls="--", label="other Voronoi ridge"),
        ]
    handles += [
        *solid_legend_handles(),
        Line2D([], [], ls="", marker="^", ms=8, mfc="w", mec="k", label="seamount top"),
    ]
    return handles
