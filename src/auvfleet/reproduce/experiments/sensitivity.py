"""Parameter sensitivity (paper Table 2): IMOPSO with c1, α_Levy or w held at each of
three values, over the seeds, beside the paper's numbers.

The convergence figure is drawn by :func:`auvfleet.reproduce.figures.draw_sensitivity`.
"""

from __future__ import annotations

import numpy as np

from ..sections import Section, Table, fmt, pm
from ..stats import mean_std
from .base import Experiment, arm_plans, best_curves

__all__ = ["PAPER_TABLE2", "SENSITIVITY", "SENSITIVITY_TITLES", "SensitivityExperiment"]

#: Paper Table 2: (parameter, value) → (iteration count, path length, energy).
PAPER_TABLE2 = {
    ("c1", 1.0): (38, 562.4, 215.7),
    ("c1", 2.0): (22, 541.1, 197.9),
    ("c1", 3.0): (18, 548.3, 206.5),
    ("levy_alpha", 0.01): (18, 558.2, 208.3),
    ("levy_alpha", 0.1): (24, 542.7, 199.1),
    ("levy_alpha", 1.0): (29, 551.6, 211.8),
    ("w", 0.4): (32, 552.9, 205.4),
    ("w", 0.6): (23, 543.3, 200.2),
    ("w", 0.8): (27, 547.5, 209.7),
}

SENSITIVITY = {
    "c1": (1.0, 2.0, 3.0),
    "levy_alpha": (0.01, 0.1, 1.0),
    "w": (0.4, 0.6, 0.8),
}
SENSITIVITY_TITLES = {"c1": "c1", "levy_alpha": "α_Levy", "w": "w"}


def _sensitivity_params(parameter: str, value: float) -> dict[str, float]:
    """The IMOPSO overrides that hold one coefficient at ``value``.

    c1 and w are constants in the paper's Table 2 but schedules in IMOPSO (§3.2); holding
    a schedule's two ends equal makes it that constant while the others stay dynamic.
    """
    if parameter == "c1":
        return {"c1_initial": value, "c1_final": value}
    if parameter == "w":
        return {"w_max": value, "w_min": value}
    return {"levy_alpha": value}


class SensitivityExperiment(Experiment):
    name = "sensitivity"
    title = "Parameter sensitivity (paper Table 2)"

    def _params(self, setup, parameter, value):
        return {**setup.budget(100, 50), **_sensitivity_params(parameter, value)}

    def specs(self, setup):
        return [
            setup.spec("plan", "imopso", s, self._params(setup, par, v))
            for par, values in SENSITIVITY.items()
            for v in values
            for s in setup.seeds
        ]

    def summarise(self, setup, results):
        cols = ["parameter", "value", "n", "feasible_share"]
        for k in ("stop_iteration", "path_length", "energy"):
            cols += [f"{k}_mean", f"{k}_std"]
        cols += ["paper_iteration_count", "paper_path_length", "paper_energy"]
        rows, shown, runs = [], [], []
        curves: dict[str, dict[str, np.ndarray]] = {}
        means: dict[str, dict[float, tuple]] = {}
        for par, values in SENSITIVITY.items():
            curves[par] = {}
            means[par] = {}
            for v in values:
                plans = arm_plans(setup, results, "plan", "imopso", self._params(setup, par, v))
                st = [
                    mean_std([p[k] for p in plans])
                    for k in ("stop_iteration", "path_length", "energy")
                ]
                paper = PAPER_TABLE2[(par, v)]
                rows.append(
                    [
                        par,
                        v,
                        len(plans),
                        float(np.mean([p["feasible"] for p in plans])),
                        *(x for s in st for x in s),
                        *paper,
                    ]
                )
                shown.append(
                    [
                        f"{SENSITIVITY_TITLES[par]} = {v:g}",
                        f"{sum(p['feasible'] for p in plans)}/{len(plans)}",
                    ]
                    + [f"{pm(*s, 1)} ({paper[i]:g})" for i, s in enumerate(st)]
                )
                means[par][v] = tuple(s[0] for s in st)
                curves[par][f"{SENSITIVITY_TITLES[par]} = {v:g}"] = best_curves(plans)
                runs += [
                    [
                        par,
                        v,
                        s,
                        p["feasible"],
                        p["stop_iteration"],
                        p["path_length"],
                        p["energy"],
                        p["total_fitness"],
                    ]
                    for s, p in zip(setup.seeds, plans, strict=True)
                ]
        _, t = setup.resolved_budget(100, 50)
        table = Table(
            "sensitivity",
            "IMOPSO with one coefficient held fixed: mean ± std over seeds (paper's value)",
            cols,
            rows,
            ["setting", "feasible", "stop iteration", "path length [m]", "energy"],
            shown,
            note=(
                "Stop iteration: where the convergence test (relative change of the best "
                f"fitness < 1e-3 over 10 iterations, or positional variance < 1e-4) first "
                f"fired, of T_max = {t}. c1 and w are schedules in IMOPSO; each row holds "
                "one at the constant shown (both ends of its schedule equal) and leaves the "
                "rest as IMOPSO has them. Path length and energy are summed over the fleet; "
                "the paper's scene, and so its scale, differs from ours."
            ),
        )
        findings = []
        for par, values in SENSITIVITY.items():
            ours = min(values, key=lambda v: means[par][v][1])
            paper = min(values, key=lambda v: PAPER_TABLE2[(par, v)][1])
            fastest = min(values, key=lambda v: means[par][v][0])
            paper_fast = min(values, key=lambda v: PAPER_TABLE2[(par, v)][0])
            findings.append(
                f"{SENSITIVITY_TITLES[par]}: the shortest mean path at {ours:g} "
                f"(paper: {paper:g}); the earliest mean stop at {fastest:g} (paper: "
                f"{paper_fast:g}); mean path length from "
                f"{fmt(min(m[1] for m in means[par].values()), 1)} "
                f"to {fmt(max(m[1] for m in means[par].values()), 1)} m across the three values."
            )
        return Section(
            self.name,
            self.title,
            question=(
                "How sensitive is IMOPSO to its cognitive coefficient c1, the Lévy-flight "
                "step factor α_Levy and the inertia weight w: how soon does it converge, and "
                "how long and costly are the paths it finds?"
            ),
            method=(
                f"Each value in turn, the others as IMOPSO has them; "
                f"{setup.describe(100, 50)} (Table 2's budget unless overridden)."
            ),
            tables=[table],
            data_tables=[
                Table(
                    "sensitivity_runs",
                    "Per seed",
                    [
                        "parameter",
                        "value",
                        "seed",
                        "feasible",
                        "stop_iteration",
                        "path_length",
                        "energy",
                        "total_fitness",
                    ],
                    runs,
                    [],
                    [],
                ),
            ],
            findings=findings,
            headline=(0, 1, 2),
            data={"curves": curves},
        )
