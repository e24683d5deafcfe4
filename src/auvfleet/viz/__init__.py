"""Figures of auvfleet scenes; the only package that imports matplotlib and cmocean."""

from auvfleet.viz.environment_figures import (
    FigureInfo,
    currents_figure,
    environment_figure,
    plot_currents,
    plot_environment,
)

__all__ = [
    "FigureInfo",
    "currents_figure",
    "environment_figure",
    "plot_currents",
    "plot_environment",
]
