"""The timeline of a mission: separation, clearance and speed over time.

:func:`plot_mission_timeline` (``mission_timeline.png``) draws, for one
:class:`~auvfleet.mission.result.MissionResult`, the least separation between AUVs, each
AUV's clearance against its dynamic safety distance, and each AUV's speed, with the
recoveries and replans marked. It reports what it drew as a
:class:`~auvfleet.viz.mission_figures.MissionFigureInfo`, as the mission's top and 3-D views
do, and follows the conventions of :mod:`auvfleet.viz._figure` (a private Agg figure,
never pyplot; PNGs written atomically). An AUV has the same colour as in every other figure
(:func:`~auvfleet.viz._figure.auv_colours`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from auvfleet.io.mission_export import active_rows
from auvfleet.mission.result import MissionResult
from auvfleet.viz._figure import DPI, THIN_HALO, finish, fleet_colours, mission_verdict
from auvfleet.viz.mission_figures import MissionFigureInfo

__all__ = ["mission_timeline_figure", "plot_mission_timeline"]

#: Figure size [in].
FIGSIZE_MISSION_TIMELINE = (10.5, 10.0)
#: Colours of the event ticks of the timeline, by event.
EVENT_COLOURS = {"recovery": "#d62728", "replan": "#6a3d9a"}
#: Background of the timeline's panels: light grey, so that every AUV colour reads.
TIMELINE_FACE = "0.88"
_MARKED_EVENTS = ("recovery", "replan")


def plot_mission_timeline(
    result: MissionResult,
    d_safe: float,
    path: str | os.PathLike,
    *,
    delta_min: float | None = None,
    colours: Mapping[str, str] | None = None,
) -> MissionFigureInfo:
    """Draw a mission's timeline and write it as a PNG (``mission_timeline.png``).

    Three panels sharing the time axis: (a) the least separation between two AUVs under
    way, with ``d_safe`` as a labelled red line; (b) each AUV's clearance to solids,
    seabed and moving obstacles (solid) and the dynamic safety distance v·t_resp + δ_min
    in force (dashed), in the AUV's colour, and δ_min when given; (c) each AUV's speed
    through the water. An AUV's values are drawn while it is under way and at its arrival
    step (:func:`auvfleet.io.mission_export.active_rows`). Recoveries are ticked along the
    bottom edge and replans along the top edge of every panel.

    Parameters
    ----------
    result : MissionResult
        The finished mission.
    d_safe : float
        The least AUV–AUV separation (``scenario.safety.d_safe``) [m].
    path : str or PathLike
        The PNG to write; missing folders are created.
    delta_min : float, optional
        The threat band (``scenario.safety.delta_min``) [m], drawn in panel (b).
    colours : mapping of str to str, optional
        AUV name → colour; by default the colour of the AUV's index in ``result.names``,
        which is :func:`~auvfleet.viz._figure.auv_colours` of the scenario flown.

    Returns
    -------
    MissionFigureInfo
        What was drawn, with ``path`` set to the file written.
    """
    fig, info = mission_timeline_figure(result, d_safe, delta_min=delta_min, colours=colours)
    return finish(fig, info, path)


def mission_timeline_figure(
    result: MissionResult,
    d_safe: float,
    *,
    delta_min: float | None = None,
    colours: Mapping[str, str] | None = None,
) -> tuple[Figure, MissionFigureInfo]:
    """Build the timeline of a mission without saving it; see :func:`plot_mission_timeline`.

    Returns
    -------
    fig : Figure
        A figure with its own Agg canvas (not registered with pyplot).
    info : MissionFigureInfo
        ``path`` is None.
    """
    trace = result.trace
    t = np.asarray(trace.t, dtype=np.float64)
    shown = active_rows(trace.active)
    cols = fleet_colours(result.names, colours or {})

    fig = Figure(figsize=FIGSIZE_MISSION_TIMELINE, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    ax_sep, ax_clr, ax_spd = fig.subplots(3, 1, sharex=True)

    sep = np.asarray(trace.separation, dtype=np.float64)
    sep = np.where(np.isfinite(sep), sep, np.nan)
    ax_sep.plot(t, sep, color="k", lw=1.6, label="least separation", gid="separation")
    ax_sep.axhline(
        d_safe, color="#d62728", ls="--", lw=1.3, label=f"d_safe = {d_safe:g} m", gid="d_safe"
    )
    if not np.isfinite(sep).any():
        ax_sep.text(
            0.5,
            0.5,
            "fewer than two AUVs under way",
            transform=ax_sep.transAxes,
            ha="center",
            va="center",
            color="0.4",
        )
    ax_sep.set_ylabel("separation [m]")
    ax_sep.set_title("(a) least separation between two AUVs under way", fontsize=10)

    clearance = np.asarray(trace.clearance, dtype=np.float64)
    d_dyn = np.asarray(trace.d_safe_dynamic, dtype=np.float64)
    speed = np.asarray(trace.speeds, dtype=np.float64)
    for i, (name, col) in enumerate(zip(result.names, cols, strict=True)):
        mask = shown[:, i]
        clr_i = np.where(mask, clearance[:, i], np.nan)
        dyn_i = np.where(mask, d_dyn[:, i], np.nan)
        spd_i = np.where(mask, speed[:, i], np.nan)
        halo = {"path_effects": THIN_HALO}
        ax_clr.plot(t, clr_i, color=col, lw=1.6, label=name, gid=f"clearance:{name}", **halo)
        ax_clr.plot(t, dyn_i, color=col, lw=1.5, ls="--", gid=f"d_safe_dynamic:{name}")
        ax_spd.plot(t, spd_i, color=col, lw=1.6, label=name, gid=f"speed:{name}", **halo)
    ax_clr.plot(
        [], [], color="0.4", lw=1.2, ls="--", label="dynamic safety distance v·t_resp + δ_min"
    )
    if delta_min is not None:
        ax_clr.axhline(
            delta_min,
            color="0.2",
            ls=":",
            lw=1.3,
            label=f"δ_min = {delta_min:g} m",
            gid="delta_min",
        )
    ax_clr.set_ylabel("clearance [m]")
    ax_clr.set_title(
        "(b) clearance to solids, seabed and moving obstacles, and the safety distance",
        fontsize=10,
    )
    ax_spd.set_ylabel("speed [m/s]")
    ax_spd.set_xlabel("t [s]")
    ax_spd.set_title("(c) speed through the water", fontsize=10)

    counts = _event_ticks((ax_sep, ax_clr, ax_spd), result.events)
    for kind, n in counts.items():
        edge = "bottom" if kind == "recovery" else "top"
        if n:
            ax_sep.plot(
                [],
                [],
                color=EVENT_COLOURS[kind],
                lw=1.4,
                label=f"{kind} ({n}), ticked at the {edge}",
            )
    for ax in (ax_sep, ax_clr, ax_spd):
        ax.set_facecolor(TIMELINE_FACE)
        ax.grid(True, color="white", alpha=0.8)
        ax.legend(fontsize=8, loc="upper right")
    if t.size:
        ax_spd.set_xlim(float(t[0]), float(max(t[-1], t[0] + 1e-9)))

    n_arrived = sum(bool(v) for v in result.reached.values())
    title = (
        f"Mission timeline: {n_arrived} of {len(result.names)} AUVs reached their goals, "
        f"{len(result.collisions)} collision{'s' * (len(result.collisions) != 1)}"
    )
    fig.suptitle(title, fontsize=11.5)
    info = MissionFigureInfo(
        n_panels=3,
        panel_titles=(ax_sep.get_title(), ax_clr.get_title(), ax_spd.get_title()),
        title=title,
        verdict=mission_verdict(result),
        success=bool(result.success),
        auv_names=tuple(result.names),
        auv_colours=tuple(cols),
        n_recovery_ticks=counts["recovery"],
        n_replan_ticks=counts["replan"],
        d_safe=float(d_safe),
        delta_min=None if delta_min is None else float(delta_min),
    )
    return fig, info


def _event_ticks(axes: Sequence[Axes], events: Sequence[dict]) -> dict[str, int]:
    """Tick recoveries (bottom edge) and replans (top edge) on every panel; count them."""
    counts = dict.fromkeys(_MARKED_EVENTS, 0)
    for kind, (lo, hi) in zip(_MARKED_EVENTS, ((0.0, 0.09), (0.91, 1.0)), strict=True):
        times = [
            float(e["t"])
            for e in events
            if e.get("event") == kind and np.isfinite(float(e.get("t", np.nan)))
        ]
        counts[kind] = len(times)
        if not times:
            continue
        for ax in axes:
            ticks = ax.vlines(
                times, lo, hi, transform=ax.get_xaxis_transform(), colors=EVENT_COLOURS[kind]
            )
            ticks.set(linewidths=1.4, zorder=5, gid=f"event:{kind}")
    return counts
