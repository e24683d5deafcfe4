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

from auvfleet.viz.plan_figures import (
    PlanFigureInfo,
    auv_colours,
    convergence_figure,
    convergence_many_figure,
    fitness_yscale,
    plan_3d_figure,
    plan_top_figure,
    plot_convergence,
    plot_convergence_many,
    plot_plan_3d,
    plot_plan_top,
)

__all__ += [
    "PlanFigureInfo",
    "auv_colours",
    "convergence_figure",
    "convergence_many_figure",
    "fitness_yscale",
    "plan_3d_figure",
    "plan_top_figure",
    "plot_convergence",
    "plot_convergence_many",
    "plot_plan_3d",
    "plot_plan_top",
]
