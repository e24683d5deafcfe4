"""The ablation (paper Figs 6–7): IMOPSO against itself without its dynamic parameters,
and without its hybrid perturbation, over the seeds.

The convergence figures are drawn by :func:`auvfleet.reproduce.figures.draw_ablation`.
"""

from __future__ import annotations

import numpy as np

from ..sections import Section, Table, fmt, p_value, pm
from ..stats import mean_std, paired_wilcoxon, percent_change
from ..tasks import PLAN_METRICS
from .base import Experiment, arm_plans, best_curves, curves_table

__all__ = ["ABLATION_ARMS", "AblationExperiment"]

ABLATION_ARMS = {
    "IMOPSO": {},
    "fixed parameters": {"dynamic_parameters": False},
    "no hybrid perturbation": {"levy": False, "differential": False, "local_search": False},
}


class AblationExperiment(Experiment):
    name = "ablation"
    title = "Dynamic parameters and hybrid perturbation (paper Figs 6–7)"

    def _params(self, setup, arm):
        return {**setup.budget(), **ABLATION_ARMS[arm]}

    def specs(self, setup):
        return [
            setup.spec("plan", "imopso", s, self._params(setup, arm))
            for arm in ABLATION_ARMS
            for s in setup.seeds
        ]

    def summarise(self, setup, results):
        arms = {
            a: arm_plans(setup, results, "plan", "imopso", self._params(setup, a))
            for a in ABLATION_ARMS
        }
        full = arms["IMOPSO"]
        cols = ["variant", "n", "feasible_share"]
        for k in ("total_fitness", "path_length", "stop_iteration"):
            cols += [f"{k}_mean", f"{k}_std", f"{k}_median"]
        cols += ["p_wilcoxon_total_fitness_vs_imopso"]
        rows, shown, runs = [], [], []
        for arm, plans in arms.items():
            row = [arm, len(plans), float(np.mean([p["feasible"] for p in plans]))]
            cells = [arm, f"{sum(p['feasible'] for p in plans)}/{len(plans)}"]
            for k in ("total_fitness", "path_length", "stop_iteration"):
                v = [p[k] for p in plans]
                m, s = mean_std(v)
                row += [m, s, float(np.median(v))]
                cells.append(f"{fmt(float(np.median(v)), 1)} ({pm(m, s, 1)})")
            p = (
                paired_wilcoxon(
                    [q["total_fitness"] for q in plans], [q["total_fitness"] for q in full]
                )
                if arm != "IMOPSO"
                else float("nan")
            )
            row.append(p)
            cells.append(p_value(p))
            rows.append(row)
            shown.append(cells)
            runs += [
                [arm, s, *(q[k] for k in ("feasible", *PLAN_METRICS, "stop_iteration"))]
                for s, q in zip(setup.seeds, plans, strict=True)
            ]
        table = Table(
            "ablation",
            "Final plans of each variant: median (mean ± std) over seeds",
            cols,
            rows,
            [
                "variant",
                "feasible",
                "total fitness",
                "path length [m]",
                "stop iteration",
                "p vs IMOPSO",
            ],
            shown,
            note=(
                "Stop iteration: where the convergence test of §5.6 first fired (the budget "
                "is used in full either way, so the variants compare at equal cost). p: "
                "two-sided paired Wilcoxon signed-rank test on the total fitness over the "
                "shared seeds. The paper shows single convergence curves only (no numbers)."
            ),
        )
        curves = {arm: best_curves(plans) for arm, plans in arms.items()}
        j = {
            arm: float(np.median([p["total_fitness"] for p in plans]))
            for arm, plans in arms.items()
        }
        findings = []
        for arm in ("fixed parameters", "no hybrid perturbation"):
            p = rows[list(arms).index(arm)][-1]
            findings.append(
                f"With {arm}, the median final fitness is {fmt(j[arm], 1)} against IMOPSO's "
                f"{fmt(j['IMOPSO'], 1)} ({percent_change(j[arm], j['IMOPSO']):+.1f} %; "
                f"paired Wilcoxon p = {p_value(p)}"
                + ("" if np.isnan(p) or p >= 0.05 else ", significant at 5 %")
                + ")."
            )
        return Section(
            self.name,
            self.title,
            question=(
                "Do IMOPSO's time-varying coefficients (inertia falling from 0.9 to 0.4, "
                "cognitive c1 falling and social c2 rising over the run) and its hybrid "
                "perturbation (Lévy flights, differential mutation, local search around the "
                "best, kept only when they improve) make the swarm converge to better plans "
                "than the same algorithm without them?"
            ),
            method=(
                f"IMOPSO as a whole, with the three coefficients held constant, and with the "
                f"three perturbations switched off; {setup.describe()}."
            ),
            tables=[table],
            data_tables=[
                Table(
                    "ablation_runs",
                    "Per seed",
                    ["variant", "seed", "feasible", *PLAN_METRICS, "stop_iteration"],
                    runs,
                    [],
                    [],
                ),
                curves_table("ablation_curves", "Convergence bands", "variant", curves),
            ],
            findings=findings,
            headline=(0, 1),
            data={"curves": curves},
        )
