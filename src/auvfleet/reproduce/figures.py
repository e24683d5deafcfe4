"""Draw the experiments' figures, the independent pieces side by side in worker processes.

The tables (:mod:`auvfleet.reproduce.experiments`) leave in each section's
:attr:`~auvfleet.reproduce.sections.Section.data` what its figures need; the pieces here
draw them with :mod:`auvfleet.viz` into ``OUT/figures`` and list them in the section.
Half the figures' cost is re-running the median plan or mission of each algorithm (to
draw it, and to check it reproduces the stored numbers); those re-runs are independent,
so they are spread over the same number of local processes as the sweep.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np

from .engine import _init_worker, _stop_pool
from .experiments import ALGORITHMS, Setup
from .experiments.base import NAMES, best_curves
from .experiments.sensitivity import SENSITIVITY_TITLES
from .sections import FigureRef, Section, fmt
from .stats import median_index

__all__ = ["FIGURE_PIECES", "draw_figures"]

#: One independent piece of an experiment's drawing, called as
#: ``piece(setup, out, section, *arguments)``: it draws into ``out/figures`` and appends
#: its figures (and any problem) to ``section``.
Piece = Callable[..., None]
Job = tuple[int, str, Piece, tuple]  # (section index, experiment, piece, arguments)


def draw_figures(
    setup: Setup, out: Path, sections: Sequence[Section], workers: int | None = None
) -> None:
    """Draw every section's figures into ``out/figures`` and list them in the sections.

    The figures and problems of each section come in the order of its experiment's
    pieces in :data:`FIGURE_PIECES`, whatever order the pieces finish in.
    """
    jobs: list[Job] = [
        (k, s.experiment, piece, args)
        for k, s in enumerate(sections)
        for piece, args in FIGURE_PIECES[s.experiment]
    ]
    n = min(workers or os.cpu_count() or 1, len(jobs))
    calls = [(setup, out, sections[k], piece, args) for k, _, piece, args in jobs]
    if n <= 1:
        done = [_draw(*call) for call in calls]
    else:
        pool = ProcessPoolExecutor(
            max_workers=n,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker,
            initargs=(setup.loaded, max(1, (os.cpu_count() or 1) // n)),
        )
        try:
            # Long pieces (the missions) first, so no worker is left with one at the end.
            order = sorted(range(len(calls)), key=lambda i: jobs[i][1] != "dynamic")
            futures = {i: pool.submit(_draw, *calls[i]) for i in order}
            done = [futures[i].result() for i in range(len(calls))]
        except BaseException:
            _stop_pool(pool)
            raise
        pool.shutdown(wait=True)
    for (k, *_), (figures, problems) in zip(jobs, done, strict=True):
        sections[k].figures.extend(figures)
        sections[k].problems.extend(problems)


def _draw(
    setup: Setup, out: Path, section: Section, piece: Piece, args: tuple
) -> tuple[list[FigureRef], list[str]]:
    own = replace(section, figures=[], problems=[])
    piece(setup, out, own, *args)
    return own.figures, own.problems


def _figure(out: Path, name: str) -> Path:
    return out / "figures" / name


def _numbered(number: int | None, name: str) -> tuple[str, str]:
    """File stem and caption prefix of a figure the paper numbers (or does not)."""
    if number:
        return f"fig{number:02d}_{name}", f"Fig. {number}"
    return f"extra_{name}", "Not in the paper"


def _two_views(section: Section, out: Path, stem: str, plots, args: tuple, caption) -> None:
    """Draw ``stem``'s view from above and in 3-D (``plots``, each called with ``args``
    and its file) and list both in ``section`` with ``caption(view)``."""
    for view, plot in zip(("top", "3d"), plots, strict=True):
        plot(*args, _figure(out, f"{stem}_{view}.png"))
        section.figures.append(FigureRef(f"figures/{stem}_{view}.png", caption(view)))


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


def draw_init(setup: Setup, out: Path, section: Section) -> None:
    """Figs 3–5: the first seed's initial swarms, two methods side by side."""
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


def draw_ablation(setup: Setup, out: Path, section: Section) -> None:
    """Figs 6–7: IMOPSO's convergence against each ablated variant's."""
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


def draw_sensitivity(setup: Setup, out: Path, section: Section) -> None:
    """Table 2's settings: the convergence of each, one panel per coefficient."""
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


def draw_comparison_plan(setup: Setup, out: Path, section: Section, a: str) -> None:
    """Figs 15–19: the algorithm's median plan, re-run, from above and in 3-D."""
    from auvfleet.viz.plan_figures import plot_plan_3d, plot_plan_top

    fig_no = {"ga": 15, "boa": 16, "gwo": 17, "woa": None, "pso": 18, "imopso": 19}
    ps = section.data["plans"][a]
    i = median_index([p["total_fitness"] for p in ps], setup.seeds)
    seed = setup.seeds[i]
    scene, plan = _rerun_plan(setup, a, seed, setup.budget(), ps[i], section.problems)
    stem, what = _numbered(fig_no[a], a)
    verdict = (
        "feasible"
        if ps[i]["feasible"]
        else f"INFEASIBLE: {ps[i]['violations']} violations marked ✕"
    )
    _two_views(
        section,
        out,
        stem,
        (plot_plan_top, plot_plan_3d),
        (scene.env, setup.loaded.scenario, plan),
        lambda view: (
            f"{what}: {NAMES[a]}'s median plan (seed {seed}, total fitness "
            f"{fmt(ps[i]['total_fitness'], 1)}, {verdict}), "
            + ("from above." if view == "top" else "in 3-D.")
        ),
    )


def draw_comparison_curves(setup: Setup, out: Path, section: Section) -> None:
    """Fig. 20: the six planners' fitness curves."""
    from auvfleet.viz.sweep_figures import plot_convergence_bands

    file = "fig20_fitness_curves.png"
    plot_convergence_bands(
        [
            (
                "all six planners",
                {NAMES[a]: best_curves(ps) for a, ps in section.data["plans"].items()},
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


def draw_dynamic_mission(setup: Setup, out: Path, section: Section, a: str) -> None:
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
    stem, what = _numbered(fig_no[a], f"{a}_mission")
    _two_views(
        section,
        out,
        stem,
        (plot_mission_top, plot_mission_3d),
        (scene.env, setup.loaded.scenario, mission),
        lambda view: (
            f"{what}: the mission after {NAMES[a]}'s global plan (seed {seed}, the "
            f"median by energy), {'from above' if view == 'top' else 'in 3-D'}; "
            "red balls mark where the executed track departs from the global path."
        ),
    )


def draw_dynamic_curves(setup: Setup, out: Path, section: Section) -> None:
    """The global planners' cost curves before the missions."""
    from auvfleet.viz.sweep_figures import plot_convergence_bands

    runs = section.data["runs"]
    file = "dynamic_cost_curves.png"
    plot_convergence_bands(
        [
            (
                "global planning before the mission",
                {NAMES[a]: best_curves([r["plan"] for r in rs]) for a, rs in runs.items()},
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


#: Per experiment, the independent pieces of its drawing as (piece, arguments), in the
#: order its figures are listed; the pieces may run in separate processes.
FIGURE_PIECES: dict[str, list[tuple[Piece, tuple]]] = {
    "init": [(draw_init, ())],
    "ablation": [(draw_ablation, ())],
    "sensitivity": [(draw_sensitivity, ())],
    "comparison": [(draw_comparison_plan, (a,)) for a in ALGORITHMS]
    + [(draw_comparison_curves, ())],
    "dynamic": [(draw_dynamic_mission, (a,)) for a in ALGORITHMS] + [(draw_dynamic_curves, ())],
}
