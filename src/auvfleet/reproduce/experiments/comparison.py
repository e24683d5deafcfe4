"""The comparison of the six global planners (paper Table 3, Figs 15–20), over the seeds,
from the published starts and from the same start, beside the paper's numbers.

The median plans and the fitness curves are drawn by
:func:`auvfleet.reproduce.figures.draw_comparison_plan` and
:func:`~auvfleet.reproduce.figures.draw_comparison_curves`.
"""

from __future__ import annotations

import numpy as np

from ..sections import Section, Table, fmt, p_value, pm
from ..stats import mean_std, paired_wilcoxon, percent_change
from ..tasks import PLAN_METRICS
from .base import ALGORITHMS, METRIC_TITLES, NAMES, Experiment, arm_plans, best_curves, curves_table

__all__ = ["PAPER_TABLE3", "ComparisonExperiment"]

#: Paper Table 3 (length, energy, smoothness, threat penalty, total fitness); no WOA row.
PAPER_TABLE3 = {
    "ga": (560.08, 213.57, 1.811, 4214.24, 422_197.93),
    "boa": (536.04, 184.48, 1.569, 4190.34, 419_754.35),
    "gwo": (589.83, 220.64, 1.865, 4187.64, 419_574.23),
    "pso": (549.54, 190.54, 1.472, 3991.32, 399_736.68),
    "imopso": (463.84, 200.28, 1.562, 3862.72, 387_020.33),
}


class ComparisonExperiment(Experiment):
    name = "comparison"
    title = "Six global planners (paper Table 3, Figs 15–20)"

    def specs(self, setup):
        return [
            setup.spec("plan", a, s, params)
            for a in ALGORITHMS
            for params in self._arms(setup, a)
            for s in setup.seeds
        ]

    @staticmethod
    def _arms(setup, algorithm: str) -> list[dict]:
        """The published start and, for a baseline, IMOPSO's channel-seeded start."""
        if algorithm == "imopso":  # its own start is the channel-seeded one
            return [setup.budget()]
        return [setup.budget(), {**setup.budget(), "seeding": "channels"}]

    def summarise(self, setup, results):
        plans = {a: arm_plans(setup, results, "plan", a, setup.budget()) for a in ALGORITHMS}
        equal = {
            a: arm_plans(setup, results, "plan", a, self._arms(setup, a)[-1]) for a in ALGORITHMS
        }
        table, runs = self._table(
            "comparison",
            "Final plans: mean ± std over seeds (paper's single run)",
            plans,
            setup.seeds,
        )
        equal_table, _ = self._table(
            "comparison_equal_start",
            "With the same start: every baseline from IMOPSO's channel-seeded initial swarm",
            equal,
            setup.seeds,
        )
        equal_table.note = (
            "The same planners, budget and seeds, every baseline started from the population "
            "IMOPSO's boundary injection makes (`--param seeding=channels`: Chebyshev chaos "
            "after pre-iteration, bound vertices, channel- and terrain-routed particles) — "
            "the same initial swarm as IMOPSO's for the same seed. p: paired Wilcoxon "
            "against IMOPSO, as above. BOA, GWO and WOA are kept as published."
        )
        ref = plans["imopso"]
        rel = self._relative_table(plans)
        mean_j = {a: mean_std([p["total_fitness"] for p in ps])[0] for a, ps in plans.items()}
        order = sorted(ALGORITHMS, key=lambda a: mean_j[a])
        paper_order = sorted(PAPER_TABLE3, key=lambda a: PAPER_TABLE3[a][4])
        one_sided = paired_wilcoxon(
            [p["total_fitness"] for p in ref], [p["total_fitness"] for p in plans["pso"]], "less"
        )
        dl = percent_change(
            mean_std([p["path_length"] for p in ref])[0],
            mean_std([p["path_length"] for p in plans["pso"]])[0],
        )
        dj = percent_change(mean_j["imopso"], mean_j["pso"])
        findings = [
            "Ranking by mean total fitness (best first): "
            + ", ".join(NAMES[a] for a in order)
            + "; the paper's: "
            + ", ".join(NAMES[a] for a in paper_order)
            + ".",
            f"IMOPSO against PSO: mean path length {dl:+.1f} % (paper −15.5 %), mean total "
            f"fitness {dj:+.1f} % (paper −3.2 %); one-sided paired Wilcoxon p = "
            f"{p_value(one_sided)} for IMOPSO's total fitness being lower.",
            "Feasible plans: "
            + ", ".join(
                f"{NAMES[a]} {sum(p['feasible'] for p in ps)}/{len(ps)}" for a, ps in plans.items()
            )
            + ".",
            self._equal_start_finding(plans, equal),
        ]
        return Section(
            self.name,
            self.title,
            question=(
                "Given the same scene, objective and evaluation budget, which global planner "
                "finds the best fleet plans — shortest, least energy, smoothest, furthest "
                "from threats — and is IMOPSO's advantage larger than the spread over seeds?"
            ),
            method=(
                "GA, BOA, GWO, WOA, PSO and IMOPSO on the same fleet planning problem, "
                f"{setup.describe()}. As published, IMOPSO starts from its channel-seeded "
                "swarm (Chebyshev chaos, pre-iteration, boundary injection) and every "
                "baseline from knots uniform in the whole box, below the seabed included; "
                "the second table starts every baseline from IMOPSO's own initial swarm "
                "(`seeding=channels`), so it compares the search itself."
            ),
            tables=[table, rel, equal_table],
            data_tables=[
                Table(
                    "comparison_runs",
                    "Per seed",
                    [
                        "algorithm",
                        "seed",
                        "feasible",
                        *PLAN_METRICS,
                        "stop_iteration",
                        "violations",
                    ],
                    runs,
                    [],
                    [],
                ),
                curves_table(
                    "comparison_curves",
                    "Convergence bands",
                    "algorithm",
                    {a: best_curves(ps) for a, ps in plans.items()},
                ),
            ],
            findings=findings,
            headline=(1, 2),
            data={"plans": plans},
        )

    @staticmethod
    def _equal_start_finding(plans, equal) -> str:
        """How much of each baseline's gap to IMOPSO its start explains."""
        mean_j = {a: mean_std([p["total_fitness"] for p in ps])[0] for a, ps in plans.items()}
        same_j = {a: mean_std([p["total_fitness"] for p in ps])[0] for a, ps in equal.items()}
        ref = [p["total_fitness"] for p in equal["imopso"]]
        parts = []
        for a in ALGORITHMS:
            if a == "imopso":
                continue
            p = paired_wilcoxon([q["total_fitness"] for q in equal[a]], ref)
            parts.append(
                f"{NAMES[a]} {percent_change(mean_j[a], mean_j['imopso']):+.1f} % → "
                f"{percent_change(same_j[a], same_j['imopso']):+.1f} % (p = {p_value(p)})"
            )
        return (
            "Mean total fitness against IMOPSO's, from the published start → from the same "
            "start: " + "; ".join(parts) + "."
        )

    def _table(self, name: str, title: str, plans, seeds) -> tuple[Table, list]:
        """Table 3 of one set of runs (algorithm → plans over the seeds), and its rows per
        seed."""
        ref = plans["imopso"]
        cols = ["algorithm", "n", "feasible_share"]
        for k in PLAN_METRICS:
            cols += [f"{k}_mean", f"{k}_std", f"{k}_median"]
        cols += ["p_wilcoxon_total_fitness_vs_imopso", "p_wilcoxon_path_length_vs_imopso"]
        cols += [f"paper_{k}" for k in PLAN_METRICS]
        rows, shown, runs = [], [], []
        for a, ps in plans.items():
            row = [a, len(ps), float(np.mean([p["feasible"] for p in ps]))]
            cells = [NAMES[a], f"{sum(p['feasible'] for p in ps)}/{len(ps)}"]
            paper = PAPER_TABLE3.get(a)
            for i, k in enumerate(PLAN_METRICS):
                v = [p[k] for p in ps]
                m, s = mean_std(v)
                row += [m, s, float(np.median(v))]
                digits = 3 if k == "smoothness" else 1
                cells.append(f"{pm(m, s, digits)} ({fmt(paper[i], digits) if paper else '—'})")
            pj = pl = float("nan")
            if a != "imopso":
                pj = paired_wilcoxon(
                    [p["total_fitness"] for p in ps], [p["total_fitness"] for p in ref]
                )
                pl = paired_wilcoxon(
                    [p["path_length"] for p in ps], [p["path_length"] for p in ref]
                )
            row += [pj, pl, *(paper if paper else (float("nan"),) * 5)]
            cells.append(p_value(pj))
            rows.append(row)
            shown.append(cells)
            runs += [
                [
                    a,
                    s,
                    p["feasible"],
                    *(p[k] for k in PLAN_METRICS),
                    p["stop_iteration"],
                    p["violations"],
                ]
                for s, p in zip(seeds, ps, strict=True)
            ]
        table = Table(
            name,
            title,
            cols,
            rows,
            ["algorithm", "feasible"]
            + [METRIC_TITLES[k] for k in PLAN_METRICS]
            + ["p (J) vs IMOPSO"],
            shown,
            note=(
                "Sums over the fleet. Feasible: plans the independent validator accepts "
                "(clearance from seabed and solids, the altitude band's lower edge, AUV "
                "separation, box, and — with planner.enforce_flyability, the default — "
                "turns and climbs the vehicle can fly at cruise speed). p: two-sided paired "
                "Wilcoxon signed-rank test of the total fitness J against IMOPSO's on the "
                "same seeds. The paper's numbers come from its own, unpublished scene, so "
                "compare orderings and relative differences rather than absolute values; "
                "the paper has no WOA row."
            ),
        )
        return table, runs

    def _relative_table(self, plans) -> Table:
        """Each algorithm's mean relative to PSO's, ours beside the paper's."""
        cols = (
            ["algorithm"]
            + [f"{k}_vs_pso_percent" for k in PLAN_METRICS]
            + [f"paper_{k}_vs_pso_percent" for k in PLAN_METRICS]
        )
        base = {k: mean_std([p[k] for p in plans["pso"]])[0] for k in PLAN_METRICS}
        rows, shown = [], []
        for a, ps in plans.items():
            ours = [percent_change(mean_std([p[k] for p in ps])[0], base[k]) for k in PLAN_METRICS]
            paper = PAPER_TABLE3.get(a)
            theirs = [
                percent_change(paper[i], PAPER_TABLE3["pso"][i]) if paper else float("nan")
                for i in range(5)
            ]
            rows.append([a, *ours, *theirs])
            shown.append(
                [NAMES[a]]
                + [
                    f"{o:+.1f} % ({'—' if np.isnan(t) else f'{t:+.1f} %'})"
                    for o, t in zip(ours, theirs, strict=True)
                ]
            )
        return Table(
            "comparison_vs_pso",
            "Mean of each metric relative to PSO's (paper's single runs relative to its PSO)",
            cols,
            rows,
            ["algorithm"] + [METRIC_TITLES[k] for k in PLAN_METRICS],
            shown,
            note="Relative differences carry over between scenes better than absolute values.",
        )
