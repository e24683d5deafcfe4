"""The paper's experiments (§6) as sweeps: their tasks, tables and findings.

One module per experiment (:mod:`.init`, :mod:`.ablation`, :mod:`.sensitivity`,
:mod:`.comparison`, :mod:`.dynamic`), on the shared :mod:`.base`; their figures are drawn
apart, by :mod:`auvfleet.reproduce.figures`.

The paper reports single runs on a map it does not publish; these report every seed's
run on the built-in default scene, mean ± std, and a paired test, with the paper's own
numbers beside ours where it gives any.
"""

from __future__ import annotations

from .ablation import AblationExperiment
from .base import ALGORITHMS, Experiment, Setup
from .comparison import ComparisonExperiment
from .dynamic import DynamicExperiment
from .init import InitExperiment
from .sensitivity import SensitivityExperiment

__all__ = ["ALGORITHMS", "EXPERIMENTS", "Experiment", "Setup"]

#: Every experiment by name, in report order.
EXPERIMENTS: dict[str, Experiment] = {
    e.name: e
    for e in (
        InitExperiment(),
        AblationExperiment(),
        SensitivityExperiment(),
        ComparisonExperiment(),
        DynamicExperiment(),
    )
}
