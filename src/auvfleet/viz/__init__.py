"""Figures of auvfleet scenes; the only package that imports matplotlib, cmocean and plotly.

The figure functions are imported on first use (``from auvfleet.viz import
plot_environment`` works as before), so that ``auvfleet view``, which needs only
:mod:`auvfleet.viz.mission_html`, does not pay for matplotlib's figures and the
environment's kernels.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "auvfleet.viz.environment_figures": (
        "FigureInfo",
        "currents_figure",
        "environment_figure",
        "plot_currents",
        "plot_environment",
    ),
    "auvfleet.viz.plan_figures": (
        "PlanFigureInfo",
        "plan_3d_figure",
        "plan_top_figure",
        "plot_plan_3d",
        "plot_plan_top",
    ),
    "auvfleet.viz.convergence_figures": (
        "convergence_figure",
        "convergence_many_figure",
        "plot_convergence",
        "plot_convergence_many",
    ),
    # Shared by every figure: the AUVs' colours, and the fitness axes' log/linear rule.
    "auvfleet.viz._figure": ("auv_colours", "fitness_yscale"),
}
_MODULE_OF = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = [name for names in _EXPORTS.values() for name in names]


def __getattr__(name: str):
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module 'auvfleet.viz' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
