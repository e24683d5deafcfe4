"""``auvfleet env``, ``plan`` and ``init-quality``: build the environment, plan the fleet or
compare the planner's initialisations, write the files and say what they hold."""

from __future__ import annotations

import re
import sys
import time
from pathlib import Path

from auvfleet.cli.export import write_mission_files
from auvfleet.cli.output import out_dir
from auvfleet.cli.progress import progress_printer
from auvfleet.cli.scenario import load_checked
from auvfleet.cli.status import EXIT_NOT_SUCCESS, EXIT_OK, UsageError
from auvfleet.scenario.load import LoadedScenario

__all__ = [
    "cmd_env",
    "cmd_init_quality",
    "cmd_plan",
    "export_environment",
    "plan_and_write",
    "planner_choice",
    "print_plan_summary",
    "write_plan",
]


def export_environment(env, scenario, out: Path) -> tuple[dict, list[Path]]:
    """Write ``environment.json`` and ``environment.npz``; the JSON's content and the paths."""
    from auvfleet.io.environment_export import write_environment_json, write_environment_npz

    written = [out / "environment.json", out / "environment.npz"]
    summary = write_environment_json(written[0], env, scenario)
    write_environment_npz(written[1], env)
    return summary, written


def _write_environment(args) -> tuple[dict, list[Path], float]:
    from auvfleet.environment.build import build_loaded

    loaded = load_checked(args.scenario, seed=args.seed)
    out = out_dir(args.out, args)
    start = time.perf_counter()
    env = build_loaded(loaded, seed=args.seed)
    build_s = time.perf_counter() - start
    summary, written = export_environment(env, loaded.scenario, out)
    if not args.no_figures:
        from auvfleet.viz.environment_figures import plot_currents, plot_environment

        plot_environment(env, loaded.scenario, out / "environment.png")
        plot_currents(env, out / "currents.png")
        written += [out / "environment.png", out / "currents.png"]
    return summary, written, build_s


def _print_environment_summary(summary: dict, written: list[Path], build_s: float) -> None:
    cur = summary["current"]
    print(f"scenario       {summary['name']} (seed {summary['seed']})")
    print(f"terrain        z {summary['terrain']['min']:.1f}..{summary['terrain']['max']:.1f} m")
    print(
        f"solids         {len(summary['cylinders'])} cylinders, {len(summary['cuboids'])} cuboids"
        f"; {len(summary['dynamic_obstacles'])} moving obstacles"
    )
    print(
        f"current        {cur['mode']}, {len(cur['layers_z'])} layers, "
        f"{cur['snapshots']} snapshots, max speed {cur['max_speed']:.3f} m/s"
    )
    print(f"density        global {summary['global_density']:.3f}")
    print(f"built in       {build_s:.2f} s")
    for path in written:
        print(f"wrote          {path}")


def cmd_env(args) -> int:
    summary, written, build_s = _write_environment(args)
    _print_environment_summary(summary, written, build_s)
    return EXIT_OK


def planner_choice(args, scenario) -> tuple[str, dict]:
    """The algorithm and parameter overrides ``args`` ask for, checked before any output
    is written: an unknown algorithm, parameter or value is a usage error (exit 2) that
    leaves no folder behind."""
    from auvfleet.planning.optimizers import available, canonical_name, get_optimizer
    from auvfleet.planning.plan import resolve_params

    algorithm = args.algorithm or scenario.planner.algorithm
    try:
        algorithm = canonical_name(algorithm)  # `--algorithm IMOPSO` is imopso
    except ValueError:
        raise UsageError(
            f"--algorithm: unknown algorithm {algorithm!r} (available: {', '.join(available())})"
        ) from None
    if getattr(args, "outputs", None) is not None:
        args.outputs.info["algorithm"] = algorithm  # the manifest names the one used
    params = _parse_params(algorithm, args.param)
    for key in ("particles", "iterations"):
        if getattr(args, key) is not None:
            params[key] = getattr(args, key)
    try:  # the optimizer checks its values when it is made
        get_optimizer(algorithm, **resolve_params(scenario, algorithm, params))
    except ValueError as exc:
        raise UsageError(_name_param(str(exc), algorithm, params, scenario)) from None
    return algorithm, params


def _name_param(message: str, algorithm: str, params: dict, scenario) -> str:
    """An optimizer's ``"w must be ..."`` as ``"--param w: must be ..."`` (or the
    option or scenario field the value came from), so that the line names its source."""
    m = re.match(r"^(?:parameter )?'?(\w+)'?:? (.*)$", message, re.DOTALL)
    if not m or m.group(1) in ("unknown",):
        return message
    key, rest = m.groups()
    if key in params:
        where = f"--{key}" if key in ("particles", "iterations") else f"--param {key}"
    elif key in scenario.algorithms.get(algorithm, {}):
        where = f"algorithms.{algorithm}.{key}"
    elif key in ("particles", "iterations"):
        where = f"planner.{key}"
    else:
        return message
    return f"{where}: {rest}"


_PLAIN_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _parse_params(algorithm: str, items: list[str]) -> dict:
    from auvfleet.planning.optimizers import parse_param

    params = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise UsageError(f"--param: expected KEY=VALUE, got {item!r}")
        # `--param imopso.chebyshev=false` names the algorithm as the scenario file does.
        prefix, dot, rest = key.strip().partition(".")
        if dot and prefix.lower() == algorithm:
            key = rest
        name = key.strip()
        try:
            params[name] = parse_param(algorithm, name, value.strip())
        except ValueError as exc:
            # A key that is not a plain name is shown by the message in quotes (repr), not
            # raw: its characters can be anything, a line separator (U+2028) among them.
            where = f"--param {name}" if _PLAIN_KEY.fullmatch(name) else "--param"
            raise UsageError(f"{where}: {exc}") from None
    return params


def plan_and_write(args, loaded: LoadedScenario, env, out: Path, choice: tuple[str, dict]):
    """Plan the scenario's fleet with ``choice`` (:func:`planner_choice` of ``args``) and
    write the plan's files."""
    from auvfleet.planning.plan import plan_fleet

    scenario = loaded.scenario
    algorithm, params = choice
    try:
        result = plan_fleet(
            scenario,
            env,
            algorithm=algorithm,
            seed=args.seed,
            params=params,
            callback=progress_printer(params.get("iterations", scenario.planner.iterations)),
        )
    except ValueError as exc:  # a parameter the optimizer rejects
        raise UsageError(str(exc)) from None
    return write_plan(args, loaded, env, out, result)


def write_plan(args, loaded: LoadedScenario, env, out: Path, result):
    """Write a plan's files (plan.json, paths.csv, figures)."""
    from auvfleet.io.plan_export import write_paths_csv, write_plan_json

    scenario = loaded.scenario
    algorithm = result.algorithm
    written = [out / "plan.json", out / "paths.csv"]
    plan_doc = write_plan_json(written[0], result, scenario)
    write_paths_csv(written[1], result, loaded.frame)
    if not args.no_figures:
        from auvfleet.viz.convergence_figures import plot_convergence
        from auvfleet.viz.plan_figures import plot_plan_3d, plot_plan_top

        plot_plan_top(env, scenario, result, out / "plan_top.png")
        plot_plan_3d(env, scenario, result, out / "plan_3d.png")
        plot_convergence(result, out / "convergence.png")
        written += [out / "plan_top.png", out / "plan_3d.png", out / "convergence.png"]
    return result, algorithm, written, plan_doc


def cmd_plan(args) -> int:
    from auvfleet.environment.build import build_loaded

    loaded = load_checked(args.scenario)
    choice = planner_choice(args, loaded.scenario)
    out = out_dir(args.out, args)
    env = build_loaded(loaded)
    result, _, written, plan_doc = plan_and_write(args, loaded, env, out, choice)
    written += write_mission_files(out, plan_doc)
    print_plan_summary(result, written)
    if not result.feasible:
        print(f"infeasible plan: {len(result.violations)} violations", file=sys.stderr)
        print(result.validation.summary(), file=sys.stderr)
        return EXIT_NOT_SUCCESS
    return EXIT_OK


def print_plan_summary(result, written: list[Path]) -> None:
    m = result.metrics
    opt = result.optimization
    verdict = "FEASIBLE" if result.feasible else "INFEASIBLE"
    print(
        f"plan           {result.scenario} with {result.algorithm}, seed {result.seed}: {verdict}"
    )
    # What happened: the convergence test may fire without ending the run.
    if opt.message.startswith("converged"):
        test = f" (stopped: convergence test fired at iteration {opt.stop_iteration})"
    elif opt.stop_iteration < opt.nit:
        test = f" (convergence test fired at iteration {opt.stop_iteration}; the run went on)"
    else:
        test = ""
    print(
        f"budget         {opt.nfev} evaluations, {opt.nit} iterations{test}, {opt.elapsed_s:.2f} s"
    )
    print(f"fitness        {_fitness_line(m)}")
    print(
        f"margins        clearance {m['min_clearance']:.2f} m, altitude "
        f"{m['min_altitude']:.2f} m, separation {m['min_separation']:.2f} m"
    )
    for line in _envelope_lines(result):
        print(line)
    arrivals = ", ".join(
        f"{p.auv} {t:.1f} s" for p, t in zip(result.paths, m["arrival_times"], strict=True)
    )
    print(f"arrivals       {arrivals}")
    for path in written:
        print(f"wrote          {path}")


def _fitness_line(m: dict) -> str:
    """``J … = `` every term of J that is not zero, with its share of J."""
    parts = m.get("fitness_terms") or {}
    named = [(k, v) for k, v in parts.items() if v != 0.0]
    raw = {  # the term itself, where its weight makes its share differ
        "length": (m["path_length"], " m"),
        "energy": (m["energy"], " a.u."),  # the index f3, not joules
        "smoothness": (m["smoothness"], " rad"),
        "threat": (m["threat_penalty"], ""),
    }

    def term(name: str, share: float) -> str:
        value, unit = raw.get(name, (share, ""))
        extra = f" ({value:.3g}{unit})" if abs(value - share) > 1e-9 * max(1.0, share) else unit
        return f"{name} {share:.1f}{extra}"

    terms = ", ".join(term(k, v) for k, v in named) or "0"
    return f"J {m['total_fitness']:.2f} = {terms}"


def _envelope_lines(result) -> list[str]:
    """The soft bands each AUV entered, and what it cannot fly at cruise speed."""
    lines = []
    for name, values in result.per_auv.items():
        for band in values.get("threat_band") or []:
            lines.append(f"threat band    {name}: {band}")
        flyable = values.get("flyable") or {}
        notes = []
        if flyable and flyable["min_turn_radius"] < flyable["turn_radius_limit"]:
            notes.append(
                f"turns at {flyable['min_turn_radius']:.2f} m radius "
                f"(it can {flyable['turn_radius_limit']:.2f} m at cruise speed)"
            )
        if flyable and flyable["max_climb"] > flyable["climb_limit"]:
            notes.append(
                f"climbs at |dz/ds| {flyable['max_climb']:.3f} (it can "
                f"{flyable['climb_limit']:.3f} at cruise speed)"
            )
        if notes:
            lines.append(f"unflyable      {name}: " + "; ".join(notes))
    return lines


def cmd_init_quality(args) -> int:
    import json

    import numpy as np

    from auvfleet.environment.build import build_loaded
    from auvfleet.io.atomic import write_csv_atomic, write_text_atomic
    from auvfleet.planning.init_quality import (
        MEASURES,
        compare_initialisations,
        initial_populations,
    )
    from auvfleet.planning.optimizers import optimizer_parameters
    from auvfleet.planning.optimizers.seeding import injected_count
    from auvfleet.planning.problem import problem_from_scenario

    loaded = load_checked(args.scenario)
    scenario = loaded.scenario
    out = out_dir(args.out, args)
    env = build_loaded(loaded)
    problem = problem_from_scenario(scenario, env)
    n = args.particles or scenario.planner.particles
    rows = compare_initialisations(problem, n, range(args.seeds))
    written = [out / "init_quality.json", out / "init_quality.csv"]
    doc = {
        "scenario": scenario.name,
        "particles": n,
        "seeds": args.seeds,
        "density_ratio": problem.density_ratio,
        "rows": rows,
    }
    write_text_atomic(written[0], json.dumps(doc, indent=1) + "\n")
    columns = ["method", *MEASURES, "time_ms"]
    write_csv_atomic(written[1], columns, ([row[c] for c in columns] for row in rows))
    if not args.no_figures:
        from auvfleet.viz.init_figures import plot_init_scatter

        pops = initial_populations(problem, n, np.random.default_rng(0))
        imopso = optimizer_parameters("imopso")
        k = injected_count(problem, n, imopso["n_base"], imopso["k_boundary"])
        plot_init_scatter(
            env,
            scenario,
            pops,
            out / "init_scatter.png",
            channels=problem.channels,
            injected={"cpb": range(n - k, n)},
        )
        written.append(out / "init_scatter.png")
    print(f"initialisation quality — {scenario.name}, {n} particles, median of {args.seeds} seeds")
    print(f"{'method':15s} {'CD(x,y)':>10s} {'near-bound coords':>18s} {'NN CV':>8s} {'ms':>7s}")
    for row in rows:
        print(
            f"{row['method']:15s} {row['cd_xy']:10.5f} {row['near_bound_coords']:18.3f} "
            f"{row['nn_cv']:8.3f} {row['time_ms']:7.1f}"
        )
    for path in written:
        print(f"wrote          {path}")
    return EXIT_OK
