"""The initial swarm (paper Figs 3–5): how evenly each initialisation covers the search
space, over the seeds.

The four methods of :mod:`auvfleet.planning.init_quality` (uniform random, Chebyshev
chaos, with pre-iteration, and CPB with boundary injection), measured for uniformity and
for coverage of the box's faces; the swarms' pictures are drawn by
:func:`auvfleet.reproduce.figures.draw_init`.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..sections import Section, Table, fmt, p_value, pm
from ..stats import mean_std, paired_wilcoxon
from .base import Experiment

__all__ = ["INIT_MEASURES", "InitExperiment"]

INIT_LABELS = {
    "random": "uniform random (PSO)",
    "chebyshev": "Chebyshev chaos",
    "chebyshev+pre": "Chebyshev + pre-iteration",
    "cpb": "CPB: Chebyshev + pre-iteration + boundary injection (IMOPSO)",
}
INIT_MEASURES = {
    "cd_xy": ("CD (x, y) ↓", 4),
    "cd_full": ("CD (all variables) ↓", 4),
    "near_bound_particles": ("particles near a bound ↑", 3),
    "near_bound_coords": ("coordinates near a bound ↑", 3),
    "nn_cv": ("nearest-neighbour CV ↓", 3),
}
# Shown in the report. Over all n_var ≈ 90 variables the discrepancy is astronomically
# large and nearly every particle has some coordinate near a bound, so those two columns
# separate nothing; they stay in the CSV.
INIT_SHOWN = ("cd_xy", "near_bound_coords", "nn_cv")


class InitExperiment(Experiment):
    name = "init"
    title = "Initial swarm (paper Figs 3–5)"

    def specs(self, setup):
        return [setup.spec("init", "imopso", s, setup.budget()) for s in setup.seeds]

    def summarise(self, setup, results):
        from auvfleet.planning.init_quality import METHODS

        per = {m: {k: [] for k in INIT_MEASURES} for m in METHODS}
        runs = []
        for spec in self.specs(setup):
            measures = results[spec].result["measures"]
            for m in METHODS:
                for k in INIT_MEASURES:
                    per[m][k].append(measures[m][k])
                runs.append([m, spec.seed, *(measures[m][k] for k in INIT_MEASURES)])
        cols = ["method"] + [f"{k}_{s}" for k in INIT_MEASURES for s in ("mean", "std")]
        rows, shown = [], []
        for m in METHODS:
            stats_ = [mean_std(per[m][k]) for k in INIT_MEASURES]
            rows.append([m, *(v for st in stats_ for v in st)])
            shown.append(
                [INIT_LABELS[m]]
                + [
                    pm(*st, INIT_MEASURES[k][1])
                    for st, k in zip(stats_, INIT_MEASURES, strict=True)
                    if k in INIT_SHOWN
                ]
            )
        table = Table(
            "init",
            "Coverage of the initial swarm, mean ± std over seeds",
            cols,
            rows,
            ["initialisation"] + [INIT_MEASURES[k][0] for k in INIT_SHOWN],
            shown,
            note=(
                "CD (x, y): centred L2 discrepancy (scipy.stats.qmc.discrepancy) of each "
                "AUV's knots in the horizontal plane, box-normalised, averaged over the AUVs "
                "(lower = more uniform). Coordinates near a bound: share of all coordinates "
                "within 5 % of the box width of a face. NN CV: coefficient of variation of "
                "the nearest-neighbour distances in the whole decision space (lower = more "
                "even spacing). The CSV also has the discrepancy of the whole vector and the "
                "share of particles with any coordinate near a bound. The paper shows these "
                "swarms as pictures only (no numbers)."
            ),
        )
        runs_table = Table(
            "init_runs", "Per seed", ["method", "seed", *INIT_MEASURES], runs, [], []
        )
        n, _ = setup.resolved_budget()
        findings = [
            _compare_sentence(
                "CPB against uniform random initialisation", per["cpb"], per["random"]
            ),
            _compare_sentence(
                "Pre-iteration (Chebyshev + pre-iteration against Chebyshev)",
                per["chebyshev+pre"],
                per["chebyshev"],
            ),
            _compare_sentence(
                "Boundary injection (CPB against Chebyshev + pre-iteration)",
                per["cpb"],
                per["chebyshev+pre"],
            ),
        ]
        return Section(
            self.name,
            self.title,
            question=(
                "Does IMOPSO's initialisation — a Chebyshev chaotic sequence, its first "
                "iterates discarded (pre-iteration), and particles injected at the box "
                "corners and along narrow passages between obstacles (boundary injection) — "
                "cover the search space better than PSO's uniform random draw?"
            ),
            method=(
                f"{n} particles drawn by each of the four methods in scenario "
                f"`{setup.loaded.scenario.name}`, {setup.seeds_text}; each swarm measured for "
                "uniformity and for coverage of the box's faces."
            ),
            tables=[table],
            data_tables=[runs_table],
            findings=findings,
        )


def _compare_sentence(lead: str, new: Mapping[str, list], old: Mapping[str, list]) -> str:
    """Mean of each shown measure, old → new, with the paired test over the seeds."""
    parts = []
    for k in INIT_SHOWN:
        title, digits = INIT_MEASURES[k]
        a, b = mean_std(new[k])[0], mean_std(old[k])[0]
        if fmt(a, digits) == fmt(b, digits):
            verdict = "no change"
        else:
            verdict = "better" if ((a < b) if "↓" in title else (a > b)) else "worse"
        p = paired_wilcoxon(new[k], old[k])
        parts.append(
            f"{title.rstrip(' ↑↓')} {fmt(b, digits)} → {fmt(a, digits)} ({verdict}, "
            f"p = {p_value(p)})"
        )
    return f"{lead}, mean over seeds: " + "; ".join(parts) + "."
