"""``auvfleet pareto`` and ``auvfleet run --plan``: the command-line side of issue 16.

Kept apart from :mod:`auvfleet.cli` (which adds the subparser and calls in here).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from auvfleet.scenario.load import load_scenario

__all__ = ["add_pareto_parser", "cmd_pareto", "plan_from_file"]


def add_pareto_parser(sub, add_scenario_argument, seed_type, positive_int, default_out) -> None:
    """The ``pareto`` subparser (its options checked by :func:`cmd_pareto`)."""
    p = sub.add_parser(
        "pareto",
        help="plan the fleet as a Pareto front of length, energy and risk; pick a plan",
        description="Write DIR/pareto.json, pareto.csv, pareto.png and plans/<k>/plan.json "
        "for every point of the front; with --pick, also DIR/plan.json of the picked point "
        "(fly it with `auvfleet run --plan DIR/plan.json`).",
    )
    add_scenario_argument(p)
    p.add_argument(
        "--algorithm",
        default="mo-imopso",
        metavar="NAME",
        help="mo-imopso (default), nsga2 or mopso-cd (pymoo)",
    )
    p.add_argument("--seed", type=seed_type, default=0, help="seed of the planner (default 0)")
    p.add_argument(
        "--objectives",
        default="length,energy,risk",
        metavar="NAMES",
        help="comma-separated objectives (default length,energy,risk; also smoothness, "
        "threat, separation, arrival)",
    )
    p.add_argument("--out", default=default_out, metavar="DIR", help="output directory")
    p.add_argument(
        "--pick",
        default=None,
        metavar="RULE",
        help="also write DIR/plan.json of one point: knee, weighted, min-length, "
        "min-energy, min-risk (min-<objective>)",
    )
    p.add_argument(
        "--particles", type=positive_int, default=None, help="population size (default: scenario)"
    )
    p.add_argument(
        "--iterations", type=positive_int, default=None, help="iterations (default: scenario)"
    )
    p.add_argument(
        "--seeding",
        default=None,
        metavar="START",
        help="initial population: channels (IMOPSO's; mo-imopso's default) or uniform "
        "(the pymoo planners' default)",
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a planner parameter, e.g. --param archive_size=50 (repeatable)",
    )
    p.add_argument("--no-figures", action="store_true", help="write the data files only")


def _choice(args, scenario, usage_error):
    """Algorithm, objectives and parameters of ``args``, checked before any output."""
    from auvfleet.planning.front import pick_rules, resolve_mo_params
    from auvfleet.planning.multiobjective import parse_objectives
    from auvfleet.planning.optimizers import get_mo_optimizer, mo_available, mo_parameters

    algorithm = args.algorithm
    if algorithm not in mo_available():
        raise usage_error(
            f"--algorithm: unknown multi-objective planner {algorithm!r} "
            f"(available: {', '.join(mo_available())})"
        )
    try:
        objectives = parse_objectives(args.objectives)
    except ValueError as exc:
        raise usage_error(f"--{exc}") from None
    if args.pick is not None and args.pick not in pick_rules(objectives):
        raise usage_error(
            f"--pick: unknown rule {args.pick!r} for objectives {','.join(objectives)} "
            f"(rules: {', '.join(pick_rules(objectives))})"
        )
    known = mo_parameters(algorithm)
    params = {}
    for item in args.param:
        key, sep, value = item.partition("=")
        key = key.strip().removeprefix(f"{algorithm}.")
        if not sep or key not in known:
            raise usage_error(
                f"--param: expected KEY=VALUE with KEY one of {', '.join(known)}, got {item!r}"
            )
        params[key] = _typed(key, value.strip(), known[key], usage_error)
    for key in ("particles", "iterations", "seeding"):
        if getattr(args, key) is not None:
            params[key] = getattr(args, key)
    try:
        resolved = resolve_mo_params(scenario, algorithm, params)
        get_mo_optimizer(algorithm, **resolved)
    except ValueError as exc:
        raise usage_error(f"{algorithm}: {exc}") from None
    return algorithm, objectives, params


def _typed(key: str, text: str, default, usage_error):
    try:
        if isinstance(default, bool):
            if text.lower() not in ("true", "false"):
                raise ValueError
            return text.lower() == "true"
        if isinstance(default, int):
            return int(text)
        if isinstance(default, float):
            return float(text)
    except ValueError:
        kind = type(default).__name__
        raise usage_error(f"--param {key}: expected a {kind}, got {text!r}") from None
    return text


def cmd_pareto(args, usage_error, out_dir) -> int:
    """Run ``auvfleet pareto``; returns the exit status (0, or 3 when no point of the
    front passes the validator)."""
    from auvfleet.environment.build import build_loaded
    from auvfleet.io.pareto_export import write_pareto, write_picked_plan
    from auvfleet.planning.front import pareto_fleet

    loaded = load_scenario(args.scenario)
    scenario = loaded.scenario
    algorithm, objectives, params = _choice(args, scenario, usage_error)
    out = out_dir(args.out)
    env = build_loaded(loaded)
    result = pareto_fleet(
        scenario, env, algorithm=algorithm, seed=args.seed, objectives=objectives, params=params
    )
    written = write_pareto(out, result, scenario)
    if args.pick is not None:
        picked, _ = write_picked_plan(out, result, args.pick, scenario, loaded.frame)
        written += picked
    if not args.no_figures:
        from auvfleet.viz.pareto_figures import plot_pareto

        plot_pareto(
            result.front.F,
            objectives,
            result.feasible,
            result.picks,
            out / "pareto.png",
            title=f"{scenario.name}: {algorithm}, seed {args.seed}",
        )
        written.append(out / "pareto.png")
    _print_summary(result, args.pick, written)
    if not result.feasible.any():
        print("no point of the front passes the validator", file=sys.stderr)
        return 3
    return 0


def _print_summary(result, pick, written) -> None:
    front = result.front
    n, ok = len(result.plans), int(result.feasible.sum())
    print(
        f"pareto         {result.scenario} with {result.algorithm}, seed {result.seed}: "
        f"{n} points, {ok} feasible"
    )
    print(f"budget         {front.nfev} evaluations, {front.elapsed_s:.2f} s")
    names = ", ".join(result.objectives)
    if result.reference_point is not None:
        ref = ", ".join(f"{v:.4g}" for v in result.reference_point)
        print(f"hypervolume    {result.hypervolume:.6g} ({names}; reference point {ref})")
    for rule, k in result.picks.items():
        values = ", ".join(f"{o} {front.F[k, j]:.4g}" for j, o in enumerate(result.objectives))
        mark = "  <- plan.json" if rule == pick else ""
        print(f"{rule:14s} point {k}: {values} (J {front.J[k]:.2f}){mark}")
    shown = [p for p in written if Path(p).parent.parent.name != "plans"]
    for path in shown:
        print(f"wrote          {path}")
    if n:
        print(f"wrote          {Path(written[0]).parent / 'plans'}/<k>/plan.json ({n} plans)")


def plan_from_file(args, loaded, env, usage_error):
    """The :class:`~auvfleet.planning.plan.PlanResult` of ``--plan FILE`` for the scenario,
    re-scored and judged by the validator, and its document's algorithm name."""
    from auvfleet.io.plan_import import PlanFileError, plan_decision_vector, read_plan_document
    from auvfleet.planning.optimizers import OptimizeResult
    from auvfleet.planning.plan import judge_plan
    from auvfleet.planning.problem import problem_from_scenario

    scenario = loaded.scenario
    problem = problem_from_scenario(scenario, env)
    try:
        doc = read_plan_document(args.plan)
        x = plan_decision_vector(doc, args.plan, scenario, problem)
    except PlanFileError as exc:
        raise usage_error(str(exc)) from None
    history = doc.get("history") or {}
    opt = OptimizeResult(
        x=x,
        fun=float("nan"),
        success=True,
        message=f"read from {args.plan}",
        nit=int(doc.get("iterations") or 0),
        nfev=int(doc.get("evaluations") or 0),
        history={
            k: np.asarray(
                [np.nan if v is None else v for v in history.get(k) or [np.nan]], dtype=float
            )
            for k in ("best", "mean", "diversity")
        },
        elapsed_s=float(doc.get("elapsed_s") or 0.0),
        stop_iteration=int(doc.get("stop_iteration") or 0),
        algorithm=str(doc.get("algorithm", "")),
        params=dict(doc.get("params") or {}),
    )
    plan = judge_plan(
        scenario,
        env,
        problem,
        x,
        algorithm=opt.algorithm,
        seed=int(doc.get("seed") or 0),
        params=opt.params,
        optimization=opt,
    )
    opt.fun = float(plan.metrics["total_fitness"])
    return plan


def add_plan_file_option(run: argparse.ArgumentParser) -> None:
    """``auvfleet run --plan FILE``."""
    run.add_argument(
        "--plan",
        default=None,
        metavar="FILE",
        help="fly this plan.json (from plan or pareto) instead of planning",
    )
