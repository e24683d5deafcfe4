"""The paper's experiments (§6) as sweeps: their tasks, tables, figures, findings.

Each experiment lists the tasks it needs (:meth:`Experiment.specs`), turns their stored
results into tables and findings (:meth:`Experiment.summarise`, pure: the same results
give the same tables), and draws its figures (:meth:`Experiment.draw`). A figure of "the
median run" re-runs that one task here and checks it reproduces the stored numbers.

The paper reports single runs on a map it does not publish; these report every seed's
run on the built-in default scene, mean ± std, and a paired test, with the paper's own
numbers beside ours where it gives any.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from auvfleet.scenario.load import LoadedScenario

from .sections import FigureRef, Section, Table, fmt, p_value, pm
from .stats import convergence_bands, mean_std, median_index, paired_wilcoxon, percent_change
from .store import StoredTask
from .tasks import PLAN_METRICS, TaskSpec, scenario_digest

__all__ = ["ALGORITHMS", "EXPERIMENTS", "Setup"]

ALGORITHMS = ("ga", "boa", "gwo", "woa", "pso", "imopso")
NAMES = {a: a.upper() for a in ALGORITHMS}

#: Paper Table 3 (length, energy, smoothness, threat penalty, total fitness); no WOA row.
PAPER_TABLE3 = {
    "ga": (560.08, 213.57, 1.811, 4214.24, 422_197.93),
    "boa": (536.04, 184.48, 1.569, 4190.34, 419_754.35),
    "gwo": (589.83, 220.64, 1.865, 4187.64, 419_574.23),
    "pso": (549.54, 190.54, 1.472, 3991.32, 399_736.68),
    "imopso": (463.84, 200.28, 1.562, 3862.72, 387_020.33),
}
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
METRIC_TITLES = {
    "path_length": "path length [m]",
    "energy": "energy",
    "smoothness": "smoothness [rad]",
    "threat_penalty": "threat penalty",
    "total_fitness": "total fitness",
}


@dataclass(frozen=True)
class Setup:
    """What every experiment of one reproduction shares.

    Attributes
    ----------
    loaded : LoadedScenario
    seeds : tuple of int
    particles, iterations : int or None
        A reduced (or enlarged) budget for every planning run; None keeps each
        experiment's own (the scenario's ``[planner]`` budget, Table 2's N = 100,
        T_max = 50 for the sensitivity study).
    """

    loaded: LoadedScenario
    seeds: tuple[int, ...]
    particles: int | None = None
    iterations: int | None = None

    @cached_property
    def digest(self) -> str:
        # Every spec carries it; hashing the scenario once per reproduction is enough.
        return scenario_digest(self.loaded)

    def budget(self, particles: int | None = None, iterations: int | None = None) -> dict:
        out: dict[str, int] = {}
        p = self.particles or particles
        t = self.iterations or iterations
        if p:
            out["particles"] = int(p)
        if t:
            out["iterations"] = int(t)
        return out

    def resolved_budget(self, particles=None, iterations=None) -> tuple[int, int]:
        b = self.budget(particles, iterations)
        plan = self.loaded.scenario.planner
        return b.get("particles", plan.particles), b.get("iterations", plan.iterations)

    def spec(self, kind: str, algorithm: str, seed: int, params: Mapping[str, Any]) -> TaskSpec:
        return TaskSpec.make(kind, algorithm, seed, dict(params), self.digest)

    @property
    def seeds_text(self) -> str:
        s = self.seeds
        return f"seed {s[0]}" if len(s) == 1 else f"seeds {s[0]}…{s[-1]} ({len(s)} runs)"

    def describe(self, particles=None, iterations=None) -> str:
        n, t = self.resolved_budget(particles, iterations)
        return (
            f"scenario `{self.loaded.scenario.name}`, {n} particles × {t} iterations, "
            f"{self.seeds_text}"
        )


Results = Mapping[TaskSpec, StoredTask]


class Experiment:
    name = ""
    title = ""

    def specs(self, setup: Setup) -> list[TaskSpec]:
        raise NotImplementedError

    def summarise(self, setup: Setup, results: Results) -> Section:
        raise NotImplementedError

    def figure_jobs(self, setup: Setup, section: Section) -> list[tuple[str, tuple]]:
        """The independent pieces of the figure drawing, as (method name, arguments).

        Each method is called as ``method(setup, out, section, *arguments)``, draws into
        ``out/figures`` and appends its figures (and any problem) to ``section``; the
        pieces may run in separate processes (:func:`draw_figures`).
        """
        return [("draw", ())]

    def draw(self, setup: Setup, out: Path, section: Section) -> None:
        """Draw every figure into ``out/figures`` and list them in ``section``."""


# --- helpers ---------------------------------------------------------------------------


def _plans(setup: Setup, results: Results, kind: str, algorithm: str, params) -> list[dict]:
    """The plan summaries of one arm over the seeds, in seed order."""
    out = []
    for seed in setup.seeds:
        r = results[setup.spec(kind, algorithm, seed, params)].result
        out.append(r["plan"])
    return out


def _curves(plans: Sequence[dict]) -> np.ndarray:
    """Best-so-far histories of runs as an array (n_runs, n_iterations)."""
    n = max(len(p["history_best"]) for p in plans)
    a = np.full((len(plans), n), np.nan)
    for i, p in enumerate(plans):
        h = np.asarray(p["history_best"], dtype=np.float64)
        a[i, : h.size] = h
        a[i, h.size :] = h[-1]  # a run that stopped early keeps its last best
    return a


def _curves_table(name: str, title: str, label_key: str, curves) -> Table:
    """CSV of convergence bands: per curve label and iteration the median and quartiles."""
    rows = []
    for label, c in curves.items():
        med, lo, hi = convergence_bands(c)
        rows += [[label, i, float(med[i]), float(lo[i]), float(hi[i])] for i in range(med.size)]
    cols = [label_key, "iteration", "median_best", "q25_best", "q75_best"]
    return Table(name, title, cols, rows, [], [])


def _figure(out: Path, name: str) -> Path:
    return out / "figures" / name


def _rerun_plan(setup: Setup, algorithm: str, seed: int, params, expected: dict, problems):
    """Plan one task again here for its figures; note it if it differs from the stored."""
    from auvfleet.planning.plan import plan_fleet

    from .tasks import _scene, plan_summary

    scene = _scene(setup.loaded)
    plan = plan_fleet(
        setup.loaded.scenario, scene.env, algorithm=algorithm, seed=seed, params=dict(params)
    )
    again = plan_summary(plan)
    if again != expected:  # the whole summary, as the mission's re-run is checked
        problems.append(
            f"{algorithm} seed {seed}: the plan re-run for the figure differs from the stored "
            f"one (total fitness {again['total_fitness']!r}, stored "
            f"{expected['total_fitness']!r})"
        )
    return scene, plan


# --- init (Figs 3–5) -------------------------------------------------------------------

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

    def draw(self, setup, out, section):
        from auvfleet.planning.init_quality import initial_populations
        from auvfleet.planning.optimizers.seeding import injected_count
        from auvfleet.planning.plan import full_params
        from auvfleet.planning.problem import problem_from_scenario
        from auvfleet.viz.init_figures import plot_init_scatter

        from .tasks import _scene

        scene = _scene(setup.loaded)
        problem = problem_from_scenario(setup.loaded.scenario, scene.env)
        params = full_params(setup.loaded.scenario, "imopso", setup.budget())
        n = params["particles"]
        seed = setup.seeds[0]
        pops = initial_populations(
            problem,
            n,
            np.random.default_rng(seed),
            pre_iterations=params["pre_iterations"],
            n_base=params["n_base"],
            k_boundary=params["k_boundary"],
        )
        k = injected_count(problem, n, params["n_base"], params["k_boundary"])
        figures = [
            (
                "fig03_init_random_vs_cpb.png",
                ("random", "cpb"),
                "Fig. 3: random vs CPB initialisation",
            ),
            (
                "fig04_init_pre_iteration.png",
                ("chebyshev", "chebyshev+pre"),
                "Fig. 4: without and with pre-iteration",
            ),
            (
                "fig05_init_boundary_injection.png",
                ("chebyshev+pre", "cpb"),
                "Fig. 5: without and with boundary injection",
            ),
        ]
        for file, methods, caption in figures:
            plot_init_scatter(
                scene.env,
                setup.loaded.scenario,
                {m: pops[m] for m in methods},
                _figure(out, file),
                channels=problem.channels,
                injected={"cpb": range(n - k, n)} if "cpb" in methods else None,
            )
            section.figures.append(
                FigureRef(
                    f"figures/{file}",
                    f"{caption} (seed {seed}, {n} particles; each AUV's knots from above, "
                    "injected particles emphasised).",
                )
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


# --- ablation (Figs 6–7) ---------------------------------------------------------------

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
            a: _plans(setup, results, "plan", "imopso", self._params(setup, a))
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
        curves = {arm: _curves(plans) for arm, plans in arms.items()}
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
                _curves_table("ablation_curves", "Convergence bands", "variant", curves),
            ],
            findings=findings,
            headline=(0, 1),
            data={"curves": curves},
        )

    def draw(self, setup, out, section):
        from auvfleet.viz.sweep_figures import plot_convergence_bands

        curves = section.data["curves"]
        for file, other, caption in (
            (
                "fig06_dynamic_parameters.png",
                "fixed parameters",
                "Fig. 6: with and without dynamic parameters",
            ),
            (
                "fig07_hybrid_perturbation.png",
                "no hybrid perturbation",
                "Fig. 7: with and without the hybrid perturbation",
            ),
        ):
            pair = {"IMOPSO": curves["IMOPSO"], other: curves[other]}
            tail = max(1, curves["IMOPSO"].shape[1] // 5)
            plot_convergence_bands(
                [(caption, pair), (f"from iteration {tail}", pair, tail)],
                _figure(out, file),
                title=caption.split(": ", 1)[1].capitalize(),
                colour_keys={"IMOPSO": "imopso", other: "pso"},
            )
            section.figures.append(
                FigureRef(
                    f"figures/{file}",
                    f"{caption}: best-so-far fitness, median and IQR band over "
                    f"{len(setup.seeds)} seeds; right, the same from iteration {tail}, where "
                    "the two separate.",
                )
            )


# --- sensitivity (Table 2) -------------------------------------------------------------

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
                plans = _plans(setup, results, "plan", "imopso", self._params(setup, par, v))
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
                curves[par][f"{SENSITIVITY_TITLES[par]} = {v:g}"] = _curves(plans)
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

    def draw(self, setup, out, section):
        from auvfleet.viz.sweep_figures import plot_convergence_bands

        file = "sensitivity_convergence.png"
        keys = {}
        for curves in section.data["curves"].values():
            for lab, colour in zip(curves, ("pso", "imopso", "ga"), strict=True):
                keys[lab] = colour
        plot_convergence_bands(
            [(f"{SENSITIVITY_TITLES[p]}", c) for p, c in section.data["curves"].items()],
            _figure(out, file),
            title="IMOPSO with one coefficient held fixed",
            colour_keys=keys,
        )
        section.figures.append(
            FigureRef(
                f"figures/{file}",
                f"Convergence for each setting of Table 2, median and IQR over "
                f"{len(setup.seeds)} seeds.",
            )
        )


# --- comparison (Table 3, Figs 15–20) --------------------------------------------------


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
        plans = {a: _plans(setup, results, "plan", a, setup.budget()) for a in ALGORITHMS}
        equal = {a: _plans(setup, results, "plan", a, self._arms(setup, a)[-1]) for a in ALGORITHMS}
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
                _curves_table(
                    "comparison_curves",
                    "Convergence bands",
                    "algorithm",
                    {a: _curves(ps) for a, ps in plans.items()},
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

    def figure_jobs(self, setup, section):
        return [("draw_plan", (a,)) for a in ALGORITHMS] + [("draw_curves", ())]

    def draw_plan(self, setup, out, section, a):
        """Figs 15–19: the algorithm's median plan, re-run, from above and in 3-D."""
        from auvfleet.viz.plan_figures import plot_plan_3d, plot_plan_top

        fig_no = {"ga": 15, "boa": 16, "gwo": 17, "woa": None, "pso": 18, "imopso": 19}
        ps = section.data["plans"][a]
        i = median_index([p["total_fitness"] for p in ps], setup.seeds)
        seed = setup.seeds[i]
        scene, plan = _rerun_plan(setup, a, seed, setup.budget(), ps[i], section.problems)
        stem = f"fig{fig_no[a]:02d}_{a}" if fig_no[a] else f"extra_{a}"
        plot_plan_top(scene.env, setup.loaded.scenario, plan, _figure(out, f"{stem}_top.png"))
        plot_plan_3d(scene.env, setup.loaded.scenario, plan, _figure(out, f"{stem}_3d.png"))
        what = f"Fig. {fig_no[a]}" if fig_no[a] else "Not in the paper"
        verdict = (
            "feasible"
            if ps[i]["feasible"]
            else f"INFEASIBLE: {ps[i]['violations']} violations marked ✕"
        )
        for view in ("top", "3d"):
            section.figures.append(
                FigureRef(
                    f"figures/{stem}_{view}.png",
                    f"{what}: {NAMES[a]}'s median plan (seed {seed}, total fitness "
                    f"{fmt(ps[i]['total_fitness'], 1)}, {verdict}), "
                    + ("from above." if view == "top" else "in 3-D."),
                )
            )

    def draw_curves(self, setup, out, section):
        """Fig. 20: the six planners' fitness curves."""
        from auvfleet.viz.sweep_figures import plot_convergence_bands

        file = "fig20_fitness_curves.png"
        plot_convergence_bands(
            [
                (
                    "all six planners",
                    {NAMES[a]: _curves(ps) for a, ps in section.data["plans"].items()},
                )
            ],
            _figure(out, file),
            title="Fitness curves of the six planners",
            colour_keys={NAMES[a]: a for a in ALGORITHMS},
        )
        section.figures.append(
            FigureRef(
                f"figures/{file}",
                f"Fig. 20: best-so-far total fitness, median and IQR band over "
                f"{len(setup.seeds)} seeds.",
            )
        )


# --- dynamic (Figs 21–25) --------------------------------------------------------------

DYNAMIC_FIELDS = (
    ("success", "missions where every AUV arrived without collision"),
    ("collisions", "collisions"),
    ("min_separation", "least AUV separation [m]"),
    ("min_obstacle_distance", "least distance to a moving obstacle [m]"),
    ("max_deviation", "largest deviation from the global path [m]"),
    ("mean_deviation", "mean deviation [m]"),
    ("energy", "energy"),
    ("replans", "re-plans"),
    ("recoveries", "recoveries"),
    ("sim_time", "mission time [s]"),
    ("deviation_markers", "deviation markers"),
)


class DynamicExperiment(Experiment):
    name = "dynamic"
    title = "Global planners followed by the DWA mission (paper Figs 21–25)"

    def specs(self, setup):
        return [
            setup.spec("mission", a, s, setup.budget()) for a in ALGORITHMS for s in setup.seeds
        ]

    def _runs(self, setup, results):
        return {
            a: [results[setup.spec("mission", a, s, setup.budget())].result for s in setup.seeds]
            for a in ALGORITHMS
        }

    def summarise(self, setup, results):
        runs = self._runs(setup, results)
        numeric = [k for k, _ in DYNAMIC_FIELDS if k not in ("success",)]
        cols = [
            "algorithm",
            "n",
            "plan_feasible_share",
            "success_share",
            "reached_share",
            "collisions_total",
        ]
        for k in numeric:
            if k != "collisions":
                cols += [f"{k}_mean", f"{k}_std"]
        cols += ["min_separation_min"]
        rows, shown, per_run = [], [], []
        for a, rs in runs.items():
            ms = [r["mission"] for r in rs]
            feasible = float(np.mean([r["plan"]["feasible"] for r in rs]))
            success = float(np.mean([m["success"] for m in ms]))
            reached = sum(m["reached"] for m in ms) / sum(m["fleet"] for m in ms)
            coll = int(sum(m["collisions"] for m in ms))
            row = [a, len(ms), feasible, success, reached, coll]
            stats_ = {}
            for k in numeric:
                if k == "collisions":
                    continue
                stats_[k] = mean_std([m[k] for m in ms])
                row += list(stats_[k])
            row.append(float(min(m["min_separation"] for m in ms)))
            rows.append(row)
            shown.append(
                [
                    NAMES[a],
                    f"{sum(r['plan']['feasible'] for r in rs)}/{len(rs)}",
                    f"{sum(m['success'] for m in ms)}/{len(ms)}",
                    str(coll),
                    f"{pm(*stats_['min_separation'], 1)} (least {fmt(row[-1], 1)})",
                    pm(*stats_["max_deviation"], 1),
                    pm(*stats_["energy"], 0),
                    pm(*stats_["replans"], 1),
                    pm(*stats_["sim_time"], 0),
                ]
            )
            per_run += [
                [
                    a,
                    s,
                    r["plan"]["feasible"],
                    r["plan"]["total_fitness"],
                    *(m[k] for k, _ in DYNAMIC_FIELDS),
                    m["reached"],
                    m["fleet"],
                ]
                for s, r, m in zip(setup.seeds, rs, ms, strict=True)
            ]
        table = Table(
            "dynamic",
            "Missions in the dynamic scene: mean ± std over seeds",
            cols,
            rows,
            [
                "global planner",
                "plan feasible",
                "mission success",
                "collisions",
                "AUV separation [m]",
                "max deviation [m]",
                "energy",
                "re-plans",
                "mission time [s]",
            ],
            shown,
            note=(
                "Each run plans globally with the named algorithm (same seed and budget as "
                "in the comparison), then flies the fleet with the improved DWA among the "
                "moving obstacles and the current, re-planning with IMOPSO's re-planner when "
                "the path is blocked. Success: every AUV reached its goal and the independent "
                "check of the executed tracks found no collision with terrain, solids, "
                "moving obstacles or another AUV. A global plan the validator rejects is "
                "flown all the same, as in the paper: the DWA and re-planning must repair "
                "it. The paper gives pictures and cost curves only (no numbers)."
            ),
        )
        total_coll = sum(r[5] for r in rows)
        findings = [
            f"Collisions over all {sum(len(rs) for rs in runs.values())} missions: {total_coll}.",
            "Missions completed (every AUV at its goal, no collision): "
            + ", ".join(
                f"{NAMES[a]} {sum(r['mission']['success'] for r in rs)}/{len(rs)}"
                for a, rs in runs.items()
            )
            + ".",
            "Mean mission energy (lowest first): "
            + ", ".join(
                f"{NAMES[a]} {fmt(mean_std([r['mission']['energy'] for r in runs[a]])[0], 0)}"
                for a in sorted(
                    ALGORITHMS, key=lambda a: mean_std([r["mission"]["energy"] for r in runs[a]])[0]
                )
            )
            + ".",
        ]
        return Section(
            self.name,
            self.title,
            question=(
                "When the fleet flies each planner's global paths among moving obstacles, "
                "in the current, with the improved DWA as the local planner, do the AUVs "
                "reach their goals safely, how far do they depart from the global paths, "
                "and what does each planner's start cost in energy and re-planning?"
            ),
            method=f"Plan with each algorithm, then fly the mission; {setup.describe()}.",
            tables=[table],
            data_tables=[
                Table(
                    "dynamic_runs",
                    "Per seed",
                    [
                        "algorithm",
                        "seed",
                        "plan_feasible",
                        "plan_total_fitness",
                        *(k for k, _ in DYNAMIC_FIELDS),
                        "reached",
                        "fleet",
                    ],
                    per_run,
                    [],
                    [],
                ),
            ],
            findings=findings,
            headline=(0, 1),
            data={"runs": runs},
        )

    def figure_jobs(self, setup, section):
        return [("draw_mission", (a,)) for a in ALGORITHMS] + [("draw_curves", ())]

    def draw_mission(self, setup, out, section, a):
        """Figs 21–25: the mission after the algorithm's plan, median seed by energy."""
        from auvfleet.mission.simulate import run_mission
        from auvfleet.viz.mission_figures import plot_mission_3d, plot_mission_top

        from .tasks import mission_summary

        fig_no = {"ga": 21, "boa": 22, "gwo": 23, "woa": None, "pso": 24, "imopso": 25}
        rs = section.data["runs"][a]
        i = median_index([r["mission"]["energy"] for r in rs], setup.seeds)
        seed = setup.seeds[i]
        scene, plan = _rerun_plan(setup, a, seed, setup.budget(), rs[i]["plan"], section.problems)
        mission = run_mission(setup.loaded.scenario, scene.env, plan, seed=seed, algorithm=a)
        if mission_summary(mission) != rs[i]["mission"]:
            section.problems.append(
                f"{a} seed {seed}: the mission re-run for the figure differs from the stored one"
            )
        stem = f"fig{fig_no[a]:02d}_{a}_mission" if fig_no[a] else f"extra_{a}_mission"
        plot_mission_top(scene.env, setup.loaded.scenario, mission, _figure(out, f"{stem}_top.png"))
        plot_mission_3d(scene.env, setup.loaded.scenario, mission, _figure(out, f"{stem}_3d.png"))
        what = f"Fig. {fig_no[a]}" if fig_no[a] else "Not in the paper"
        for view in ("top", "3d"):
            section.figures.append(
                FigureRef(
                    f"figures/{stem}_{view}.png",
                    f"{what}: the mission after {NAMES[a]}'s global plan (seed {seed}, the "
                    f"median by energy), {'from above' if view == 'top' else 'in 3-D'}; "
                    "red balls mark where the executed track departs from the global path.",
                )
            )

    def draw_curves(self, setup, out, section):
        """The global planners' cost curves before the missions."""
        from auvfleet.viz.sweep_figures import plot_convergence_bands

        runs = section.data["runs"]
        file = "dynamic_cost_curves.png"
        plot_convergence_bands(
            [
                (
                    "global planning before the mission",
                    {NAMES[a]: _curves([r["plan"] for r in rs]) for a, rs in runs.items()},
                )
            ],
            _figure(out, file),
            title="Cost curves of the global planners",
            colour_keys={NAMES[a]: a for a in ALGORITHMS},
        )
        section.figures.append(
            FigureRef(
                f"figures/{file}",
                "The cost function over the iterations of each global planner (the paper's "
                f"comparison for dynamic planning), median and IQR over {len(setup.seeds)} "
                "seeds.",
            )
        )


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
