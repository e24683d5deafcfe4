"""``auvfleet pareto`` and ``auvfleet run --plan``: the command-line side of issue 16.

Their options are in :mod:`auvfleet.cli.parser`.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from auvfleet.cli.output import out_dir
from auvfleet.cli.scenario import load_checked
from auvfleet.cli.status import EXIT_NOT_SUCCESS, EXIT_OK, UsageError

__all__ = ["cmd_pareto", "plan_from_file"]


def _choice(args, scenario):
    """Algorithm, objectives and parameters of ``args``, checked before any output."""
    from auvfleet.planning.front import pick_rules, resolve_mo_params
    from auvfleet.planning.multiobjective import parse_objectives
    from auvfleet.planning.optimizers import get_mo_optimizer, mo_available, mo_parameters

    algorithm = args.algorithm
    if algorithm not in mo_available():
        raise UsageError(
            f"--algorithm: unknown multi-objective planner {algorithm!r} "
            f"(available: {', '.join(mo_available())})"
        )
    try:
        objectives = parse_objectives(args.objectives)
    except ValueError as exc:
        raise UsageError(f"--{exc}") from None
    if args.pick is not None and args.pick not in pick_rules(objectives):
        raise UsageError(
            f"--pick: unknown rule {args.pick!r} for objectives {','.join(objectives)} "
            f"(rules: {', '.join(pick_rules(objectives))})"
        )
    known = mo_parameters(algorithm)
    params = {}
    for item in args.param:
        key, sep, value = item.partition("=")
        key = key.strip().removeprefix(f"{algorithm}.")
        if not sep or key not in known:
            raise UsageError(
                f"--param: expected KEY=VALUE with KEY one of {', '.join(known)}, got {item!r}"
            )
        params[key] = _typed(key, value.strip(), known[key])
    for key in ("particles", "iterations", "seeding"):
        if getattr(args, key) is not None:
            params[key] = getattr(args, key)
    try:
        resolved = resolve_mo_params(scenario, algorithm, params)
        get_mo_optimizer(algorithm, **resolved)
    except ValueError as exc:
        raise UsageError(f"{algorithm}: {exc}") from None
    return algorithm, objectives, params


def _typed(key: str, text: str, default):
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
        raise UsageError(f"--param {key}: expected a {kind}, got {text!r}") from None
    return text


def cmd_pareto(args) -> int:
    """Run ``auvfleet pareto``; returns the exit status (0, or 3 when no point of the
    front passes the validator)."""
    from auvfleet.environment.build import build_loaded
    from auvfleet.io.pareto_export import write_pareto, write_picked_plan
    from auvfleet.planning.front import pareto_fleet

    loaded = load_checked(args.scenario)
    scenario = loaded.scenario
    algorithm, objectives, params = _choice(args, scenario)
    out = out_dir(args.out, args)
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
        return EXIT_NOT_SUCCESS
    return EXIT_OK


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


def plan_from_file(args, loaded, env):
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
        raise UsageError(str(exc)) from None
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
