"""What every auvfleet figure shares besides the scene: saving, colours, scales and titles.

Every figure is a plain :class:`matplotlib.figure.Figure` drawn by its own
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`, never pyplot or the global
backend, so nothing leaks between calls or into the caller's interactive session. PNGs are
written atomically (a temporary file in the same folder, then :func:`os.replace`), so an
interrupted run never leaves a half-written image behind.

The scene itself (seabed, solids, AUVs, moving obstacles) is drawn by
:mod:`auvfleet.viz._scene`, its labels placed by :mod:`auvfleet.viz._labels`.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from auvfleet.scenario.load import LoadedScenario
from auvfleet.scenario.model import Scenario
from auvfleet.viz.palette import AUV_COLOURS

with warnings.catch_warnings():
    # cmocean 3.0 builds its colormaps with an argument matplotlib 3.11 deprecates; the
    # maps are fine, and dozens of warnings on import are only noise for our users.
    warnings.filterwarnings("ignore", "Passing 'N' to ListedColormap", DeprecationWarning)
    import cmocean

__all__ = [
    "DPI",
    "FEASIBLE_COLOUR",
    "LOG_DECADES",
    "PATH_HALO",
    "TEXT_HALO",
    "THIN_HALO",
    "VIOLATION_COLOUR",
    "algorithm_colours",
    "auv_colours",
    "beside",
    "cmocean",
    "count_gid",
    "depth_colourbar",
    "draw_titles",
    "finish",
    "fitness_yscale",
    "fleet_colours",
    "format_fitness",
    "legend_below",
    "mission_verdict",
    "scenario_of",
]

#: Resolution of every PNG [dpi].
DPI = 120

#: A white halo behind text, so that a label reads on any depth colour.
TEXT_HALO = [patheffects.withStroke(linewidth=2.5, foreground="white", alpha=0.85)]
#: A dark outline under the paths so the light AUV colours read on light (shallow) depths.
PATH_HALO = [patheffects.Stroke(linewidth=4.2, foreground="0.1"), patheffects.Normal()]
#: A thin dark outline under thin solid lines so the light AUV colours (yellow, white) read
#: on light backgrounds. Dashed lines go without: an outline would fill their gaps.
THIN_HALO = [patheffects.Stroke(linewidth=2.6, foreground="0.1"), patheffects.Normal()]

#: Colour of the violation markers and of a failed verdict; of a passed verdict.
VIOLATION_COLOUR = "#ff0000"
FEASIBLE_COLOUR = "#1a7f37"

#: A fitness curve drawn on a log axis when its values span more than this many decades.
LOG_DECADES = 2.0

# One colour per algorithm of the registry; others take the remaining tab10 colours.
_ALGORITHM_COLOURS = {
    "imopso": "#d62728",
    "pso": "#1f77b4",
    "ga": "#2ca02c",
    "gwo": "#ff7f0e",
    "woa": "#9467bd",
    "boa": "#8c564b",
}
_SPARE_COLOURS = ("#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#000000")

_Info = TypeVar("_Info")


# --- colours ------------------------------------------------------------------------------


def scenario_of(scenario: Scenario | LoadedScenario) -> Scenario:
    """The :class:`Scenario` of a scenario or a loaded scenario."""
    return scenario.scenario if isinstance(scenario, LoadedScenario) else scenario


def auv_colours(scenario: Scenario | LoadedScenario) -> dict[str, str]:
    """The colour of every AUV of ``scenario`` in all auvfleet figures, by name.

    Parameters
    ----------
    scenario : Scenario or LoadedScenario

    Returns
    -------
    dict of str to str
        AUV name → hex colour, in the order of ``scenario.auvs``.
    """
    scenario = scenario_of(scenario)
    return {a.name: AUV_COLOURS[i % len(AUV_COLOURS)] for i, a in enumerate(scenario.auvs)}


def fleet_colours(names: Sequence[str], by_name: Mapping[str, str]) -> list[str]:
    """Each AUV's colour: its colour by name, else the colour of its index in ``names``."""
    return [by_name.get(name, AUV_COLOURS[i % len(AUV_COLOURS)]) for i, name in enumerate(names)]


def algorithm_colours(algorithms: Sequence[str]) -> dict[str, str]:
    """One colour per algorithm: fixed for the registry's, spare ones for the rest."""
    out: dict[str, str] = {}
    spare = iter(_SPARE_COLOURS * (1 + len(algorithms) // len(_SPARE_COLOURS)))
    for name in algorithms:
        if name not in out:
            out[name] = _ALGORITHM_COLOURS.get(name) or next(spare)
    return out


# --- fitness axes -------------------------------------------------------------------------


def fitness_yscale(*curves: Sequence[float]) -> str:
    """The scale of a fitness axis: ``"log"`` when the curves span > :data:`LOG_DECADES`.

    Non-finite values (NaN means, infinite bests) are ignored; any finite value ≤ 0 makes
    the axis linear (a log axis cannot show it).

    Parameters
    ----------
    *curves : sequence of float
        The values to be drawn on the axis.

    Returns
    -------
    str
        ``"log"`` or ``"linear"``.
    """
    values = np.concatenate([np.asarray(c, dtype=np.float64).ravel() for c in curves] or [[]])
    values = values[np.isfinite(values)]
    if values.size == 0 or values.min() <= 0.0:
        return "linear"
    return "log" if np.log10(values.max() / values.min()) > LOG_DECADES else "linear"


def format_fitness(value: float) -> str:
    """A fitness value in 4 significant digits (scientific beyond 10⁵)."""
    if not np.isfinite(value):
        return str(value)
    return f"{value:.4g}" if abs(value) < 1e5 else f"{value:.3e}"


# --- figure furniture ---------------------------------------------------------------------


def beside(ax: Axes, gap: float, width: float) -> tuple[float, float, float, float]:
    """A colour bar's rectangle (figure coordinates) right of ``ax`` once its aspect is set."""
    ax.apply_aspect()
    pos = ax.get_position()
    return (pos.x1 + gap, pos.y0, width, pos.height)


def depth_colourbar(fig: Figure, mappable, rect: tuple[float, float, float, float]):
    """The depth colour bar in ``rect``; deeper is further down, as in the water."""
    cbar = fig.colorbar(mappable, cax=fig.add_axes(rect))
    cbar.set_label("depth [m]")
    cbar.ax.invert_yaxis()
    return cbar


def legend_below(fig: Figure, handles: Sequence[Artist], ncol: int, fontsize: float) -> None:
    """The figure's legend centred along its bottom edge, without a frame."""
    fig.legend(
        handles=handles,
        loc="lower center",
        ncol=ncol,
        frameon=False,
        fontsize=fontsize,
        bbox_to_anchor=(0.5, 0.0),
    )


def draw_titles(
    fig: Figure, title: str, verdict: str, feasible: bool, y: float, gap: float = 0.03
) -> None:
    """The figure's title and, ``gap`` (figure fraction) below it, the verdict in red
    (infeasible) or green."""
    fig.suptitle(title, fontsize=11.5, y=y)
    fig.text(
        0.5,
        y - gap,
        verdict,
        ha="center",
        va="top",
        fontsize=11.5,
        fontweight="bold",
        color=FEASIBLE_COLOUR if feasible else VIOLATION_COLOUR,
        gid="verdict",
    )


def mission_verdict(result: Any) -> str:
    """The verdict line of a mission figure: SUCCESS, or FAILED with the reasons.

    Parameters
    ----------
    result : MissionResult
        The finished mission.
    """
    if result.success:
        return "SUCCESS — every AUV reached its goal, no collisions"
    reasons = []
    missed = [name for name in result.names if not result.reached.get(name, False)]
    if missed:
        reasons.append(f"not arrived: {', '.join(missed)}")
    k = len(result.collisions)
    if k:
        reasons.append(f"{k} collision{'s' * (k != 1)}")
    return ("FAILED — " + "; ".join(reasons)) if reasons else "FAILED"


def count_gid(ax: Axes, prefix: str) -> int:
    """Artists of ``ax`` whose gid starts with ``prefix``."""
    return sum(
        1
        for a in ax.get_children()
        if isinstance(a.get_gid(), str) and a.get_gid().startswith(prefix)
    )


# --- saving -----------------------------------------------------------------------------


def finish(fig: Figure, info: _Info, path: str | os.PathLike) -> _Info:
    """Save ``fig`` atomically to ``path``, free it and return ``info`` with the path.

    ``info`` is a dataclass with a ``path`` field; the one returned is a copy.
    """
    target = Path(path)
    try:
        _save_png_atomic(fig, target)
    finally:
        fig.clear()
    return replace(info, path=target)


def _save_png_atomic(fig: Figure, target: Path) -> None:
    """Write ``fig`` as PNG to a temporary sibling of ``target``, then rename it over.

    Missing folders are created.
    """
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(target.name + ".tmp")
    try:
        fig.savefig(tmp, format="png", dpi=DPI)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
