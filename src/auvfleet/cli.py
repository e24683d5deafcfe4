"""The ``auvfleet`` command line: a thin layer over the library.

Exit status: 0 success, 2 bad input (with one line per problem on stderr), 3 a result that
is not a success (later commands: an infeasible plan, a failed mission).
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

from auvfleet import __version__
from auvfleet.cli_help import (
    DEFAULT_REPRODUCE_OUT,
    algorithm_in,
    main_epilog,
    param_epilog,
    scenario_help,
)
from auvfleet.cli_interrupt import CtrlC
from auvfleet.cli_output import DEFAULT_FOLDERS, OutputFolder, OutputFolderError
from auvfleet.scenario.load import (
    BUILTIN_SCENARIOS,
    LoadedScenario,
    ScenarioError,
    builtin_scenario_text,
    load_scenario,
)

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_NOT_SUCCESS = 3

EXIT_INTERRUPTED = 130


class UsageError(Exception):
    """Bad input found by the CLI itself (a directory that cannot be made, ...)."""


def _parser(algorithm: str | None = None) -> argparse.ArgumentParser:
    """The command line; ``algorithm`` (from ``--algorithm`` on it) narrows the ``--param``
    keys that ``plan --help`` and ``run --help`` list to that algorithm's."""
    raw = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(
        prog="auvfleet",
        description="Plan and simulate cooperative missions for fleets of AUVs.",
        epilog=main_epilog(),
        formatter_class=raw,
    )
    parser.add_argument("--version", action="version", version=f"auvfleet {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    scen = sub.add_parser("scenario", help="print, list, validate, summarise or generate scenarios")
    scen_sub = scen.add_subparsers(dest="scenario_command", required=True, metavar="ACTION")
    scen_sub.add_parser("default", help="print the default scenario (TOML) to stdout")
    scen_sub.add_parser("list", help="name the built-in scenarios")
    val = scen_sub.add_parser("validate", help="check a scenario file: 'ok' or its problems")
    val.add_argument("file", metavar="FILE")
    show = scen_sub.add_parser("show", help="print a readable summary of a scenario")
    _add_scenario_argument(show)
    rnd = scen_sub.add_parser(
        "random",
        help="write a random scene that validates: seamounts, islands, canyon or real",
        description="Write DIR/scenario.toml (and the terrain file it names) for a random "
        "scene whose AUVs' straight lines are all blocked; the same arguments write the "
        "same bytes.",
    )
    # Values are checked by the command, so that a bad one is a one-line message.
    rnd.add_argument("--seed", required=True, metavar="N", help="seed of every draw (>= 0)")
    rnd.add_argument(
        "--kind",
        default=None,
        metavar="KIND",
        help="seamounts, islands, canyon or real (default: chosen by the seed)",
    )
    rnd.add_argument(
        "--auvs", default=None, metavar="M", help="number of AUVs, 2-10 (default: drawn)"
    )
    rnd.add_argument(
        "--size",
        default=None,
        metavar="METRES",
        help="side of the square domain [m] (default: 300, or 25000 for real)",
    )
    rnd.add_argument(
        "--max-current",
        default=None,
        metavar="FRACTION",
        help="cap the current's speed at FRACTION of the AUVs' cruise speed (default: none)",
    )
    rnd.add_argument("--out", required=True, metavar="DIR", help="output directory")

    env = sub.add_parser("env", help="build the environment; write its figures and exports")
    _add_scenario_argument(env)
    _add_common_run_options(env)

    plan = sub.add_parser(
        "plan",
        help="plan all AUVs' global paths with one optimizer",
        epilog=param_epilog(algorithm),
        formatter_class=raw,
    )
    _add_scenario_argument(plan)
    _add_plan_options(plan, "plan")

    init = sub.add_parser(
        "init-quality", help="compare the initialisations of IMOPSO (the paper's Figs 3-5)"
    )
    _add_scenario_argument(init)
    _add_out(init, "init-quality")
    init.add_argument(
        "--particles",
        type=_positive_int,
        default=None,
        help="population size (default: the scenario's planner.particles)",
    )
    init.add_argument(
        "--seeds",
        type=_positive_int,
        default=30,
        help="seeds to take the medians over (default 30)",
    )
    init.add_argument("--no-figures", action="store_true", help="write the data files only")

    run = sub.add_parser(
        "run",
        help="the main job: plan the fleet, fly the mission, write results and figures",
        epilog=param_epilog(algorithm),
        formatter_class=raw,
    )
    _add_scenario_argument(run)
    _add_plan_options(run, "run", seed_help="seed of the planner and the mission (default 0)")
    from auvfleet.cli_pareto import add_pareto_parser, add_plan_file_option

    add_plan_file_option(run)
    add_pareto_parser(sub, _add_scenario_argument, _seed, _positive_int, DEFAULT_FOLDERS["pareto"])

    export = sub.add_parser(
        "export",
        help="write plan.geojson, mission.geojson and vehicles/ (QGroundControl, MOOS-IvP) "
        "from a plan.json or result.json folder",
    )
    export.add_argument("folder", metavar="DIR", help="a folder written by plan or run")
    export.add_argument(
        "--out", default=None, metavar="DIR", help="where to write (default: DIR itself)"
    )

    view = sub.add_parser(
        "view",
        help="write mission.html (or plan.html), the interactive 3-D viewer, from a folder "
        "that run (or plan) wrote",
    )
    view.add_argument("folder", metavar="DIR", help="a folder written by run or plan")
    view.add_argument(
        "--out",
        default=None,
        metavar="FILE",
        help="file to write (default: DIR/mission.html, or DIR/plan.html for a plan folder)",
    )

    from auvfleet.reproduce.run import CHOICES

    rep = sub.add_parser(
        "reproduce",
        help="rerun the paper's experiments over seeds: tables (CSV), figures, report",
    )
    rep.add_argument("experiment", choices=CHOICES, metavar="EXPERIMENT", help=", ".join(CHOICES))
    _add_scenario_argument(rep)
    rep.add_argument(
        "--seeds", type=_positive_int, default=30, help="seeds 0…N-1 per arm (default 30)"
    )
    rep.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        help="local worker processes (default: the number of cores; 1 runs in this process)",
    )
    rep.add_argument(
        "--dask-scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the tasks on this Dask distributed scheduler, e.g. tcp://host:8786",
    )
    rep.add_argument(
        "--out",
        default=DEFAULT_REPRODUCE_OUT,
        metavar="DIR",
        help="output directory (default: %(default)s)",
    )
    rep.add_argument(
        "--particles",
        type=_positive_int,
        default=None,
        help="population size of every planning run (default: each experiment's own)",
    )
    rep.add_argument(
        "--iterations",
        type=_positive_int,
        default=None,
        help="iterations of every planning run (default: each experiment's own)",
    )
    rep.add_argument("--no-figures", action="store_true", help="tables and report only")
    return parser


def _add_out(p: argparse.ArgumentParser, command: str) -> None:
    p.add_argument(
        "--out",
        default=DEFAULT_FOLDERS[command],
        metavar="DIR",
        help="output directory (default: %(default)s; its auvfleet.json names what the "
        "last run wrote, and the next run replaces those files)",
    )


def _add_plan_options(p: argparse.ArgumentParser, command: str, seed_help: str = "") -> None:
    from auvfleet.planning.optimizers import available

    p.add_argument(
        "--algorithm",
        default=None,
        metavar="NAME",
        help=f"{', '.join(available())}, any case (default: the scenario's planner.algorithm)",
    )
    p.add_argument(
        "--seed", type=_seed, default=0, help=seed_help or "seed of the optimizer (default 0)"
    )
    _add_out(p, command)
    p.add_argument(
        "--particles",
        type=_positive_int,
        default=None,
        help="population size (default: the scenario's planner.particles)",
    )
    p.add_argument(
        "--iterations",
        type=_positive_int,
        default=None,
        help="iterations (default: the scenario's planner.iterations)",
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an optimizer parameter, e.g. --param w=0.6 (repeatable; keys, defaults and "
        "ranges below)",
    )
    p.add_argument("--no-figures", action="store_true", help="write the data files only")


def _add_scenario_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "scenario",
        nargs="?",
        default="default",
        metavar="SCENARIO",
        help=scenario_help(),
    )


def _add_common_run_options(p: argparse.ArgumentParser) -> None:
    _add_out(p, "env")
    p.add_argument("--seed", type=_seed, default=None, help="override the scenario's seed")
    p.add_argument("--no-figures", action="store_true", help="write the data files only")


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer (got {text!r})") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer (got {value})")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive integer (got {text!r})") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer (got {value})")
    return value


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
        try:
            params[key.strip()] = parse_param(algorithm, key.strip(), value.strip())
        except ValueError as exc:
            raise UsageError(f"--param {key.strip()}: {exc}") from None
    return params


def _out_dir(path: str, args=None) -> Path:
    """The output folder ``path``, made if needed; for a command with a manifest
    (:mod:`auvfleet.cli_output`), through ``args.outputs``, which removes an earlier
    run's files and refuses another command's."""
    folder = getattr(args, "outputs", None)
    if folder is not None:
        try:
            out = folder.open(path)
        except OutputFolderError as exc:
            raise UsageError(str(exc)) from None
        _announce_compilation()  # the input is checked; the work (and numba) starts
        return out
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out: cannot create directory {path!r}: {exc.strerror}") from None
    if not out.is_dir():
        raise UsageError(f"--out: {path!r} is not a directory")
    return out


def _announce_compilation() -> None:
    """One line on stderr at the first numba compilation (:mod:`auvfleet.cli_jit`)."""
    from auvfleet.cli_jit import announce_compilation

    announce_compilation()


# --- scenario -----------------------------------------------------------------------


def _cmd_scenario(args) -> int:
    action = args.scenario_command
    if action == "default":
        sys.stdout.write(builtin_scenario_text("default"))
    elif action == "list":
        for name in BUILTIN_SCENARIOS:
            loaded = load_scenario(name, check=False)
            print(f"{name:12s} {loaded.scenario.description}")
    elif action == "validate":
        load_scenario(args.file if Path(args.file).exists() else _missing(args.file))
        print("ok")
    elif action == "show":
        print(describe_scenario(load_scenario(args.scenario)))
    elif action == "random":
        return _cmd_scenario_random(args)
    return EXIT_OK


def _option_int(option: str, text: str, what: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise UsageError(f"{option}: must be {what} (got {text!r})") from None


def _cmd_scenario_random(args) -> int:
    import math

    from auvfleet.scenario.random_scenes import RandomSceneError, random_scenario, write_scene

    seed = _option_int("--seed", args.seed, "a non-negative integer")
    auvs = None
    if args.auvs is not None:
        auvs = _option_int("--auvs", args.auvs, "an integer from 2 to 10")
    size = None
    if args.size is not None:
        try:
            size = float(args.size)
        except ValueError:
            size = math.nan
        if not math.isfinite(size):
            raise UsageError(f"--size: must be a positive number of metres (got {args.size!r})")
    cap = None
    if args.max_current is not None:
        try:
            cap = float(args.max_current)
        except ValueError:
            raise UsageError(
                f"--max-current: must be a fraction of the cruise speed (got {args.max_current!r})"
            ) from None
    try:
        scene = random_scenario(seed, args.kind, auvs, size, cap)
    except RandomSceneError as exc:
        raise UsageError(f"--{exc.option}: {exc.problem}") from None
    written = write_scene(scene, _out_dir(args.out))
    print(
        f"scenario       {scene.name}: {scene.kind}, {scene.size:g} m, {scene.auvs} AUVs"
        f" — {scene.command}"
    )
    for path in written:
        print(f"wrote          {path}")
    return EXIT_OK


def _missing(file: str) -> str:
    # `validate` takes a FILE; a built-in name is fine too, a missing path is not.
    if file in BUILTIN_SCENARIOS:
        return file
    raise ScenarioError([f"FILE: no such file {file!r}"])


def describe_scenario(loaded: LoadedScenario) -> str:
    """A readable, multi-line summary of a scenario."""
    s = loaded.scenario
    d = s.domain
    lines = [
        f"scenario   {s.name}  ({loaded.source})",
    ]
    if s.description:
        lines.append(f"           {s.description}")
    lines += [
        f"seed       {s.seed}",
        f"domain     x {d.x[0]:g}..{d.x[1]:g} m, y {d.y[0]:g}..{d.y[1]:g} m, "
        f"z {d.z[0]:g}..{d.z[1]:g} m (surface at z = {d.z[1]:g} m)",
    ]
    if s.geo is not None:
        lat, lon = s.geo.origin
        ns, ew = ("N" if lat >= 0 else "S"), ("E" if 0 <= lon <= 180 else "W")
        lon_abs = abs(lon) if lon <= 180 else 360.0 - lon
        lines.append(
            f"geo        origin (x = 0, y = 0) at {abs(lat):.6f}° {ns}, {lon_abs:.6f}° {ew} (WGS84)"
        )
    t = s.terrain
    source = f"file {t.file}" if t.file else "procedural"
    lines.append(f"terrain    {source}, {t.resolution:g} m grid, {len(s.seamounts)} seamounts")
    lines.append(f"solids     {len(s.cylinders)} cylinders, {len(s.cuboids)} cuboids")
    for c in s.cylinders:
        lines.append(
            f"  cylinder {c.name:12s} centre ({c.center[0]:g}, {c.center[1]:g}) "
            f"R {c.radius:g} m, top z {c.height:g} m"
        )
    for c in s.cuboids:
        lines.append(
            f"  cuboid   {c.name:12s} corner ({c.corner[0]:g}, {c.corner[1]:g}) "
            f"{c.size[0]:g} × {c.size[1]:g} m, top z {c.height:g} m"
        )
    dyn = s.dynamic
    lines.append(
        f"moving     {len(dyn.obstacles)} spheres, R {dyn.radius:g} m, "
        f"κ {dyn.tendency_gain:g}, γ {dyn.damping:g} ({dyn.damping_model})"
    )
    for o in dyn.obstacles:
        lines.append(f"  {o.name:12s} start {_xyz(o.start)}, {len(o.waypoints)} waypoints")
    c = s.current
    if c.mode == "file":
        snaps = loaded.current_snapshots or {}
        n_t, n_l = len(snaps.get("t", ())), len(snaps.get("layers_z", ()))
        lines.append(
            f"current    file {c.file}: {n_l} layers, {n_t} snapshots"
            + (f" from {c.start_time}" if c.start_time else "")
        )
    else:
        lines.append(
            f"current    {c.mode}, {len(c.layers)} layers, {len(c.vortices)} vortices, "
            f"ν {c.viscosity:g} m²/s, {c.duration:g} s every {c.snapshot_dt:g} s"
        )
    for layer in c.layers:
        lines.append(
            f"  layer z {layer.z:g} m: background ({layer.background[0]:g}, "
            f"{layer.background[1]:g}) m/s"
        )
    lines.append(f"fleet      {len(s.auvs)} AUVs, d_safe {s.safety.d_safe:g} m")
    for a in s.auvs:
        dist = sum((g - st) ** 2 for g, st in zip(a.goal, a.start, strict=True)) ** 0.5
        lines.append(
            f"  {a.name:10s} {_xyz(a.start)} → {_xyz(a.goal)}  straight {dist:.1f} m, "
            f"V {a.speed:g} m/s, altitude {a.altitude[0]:g}..{a.altitude[1]:g} m"
        )
    p = s.planner
    lines.append(
        f"planner    {p.algorithm}: {p.particles} particles × {p.iterations} iterations, "
        f"{p.knots} knots, "
        + (
            "points per path from the route (auto)"
            if p.samples == "auto"
            else f"{p.samples} points per path"
        )
    )
    return "\n".join(lines)


def _xyz(p) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"


# --- environment --------------------------------------------------------------------


def _export_environment(env, scenario, out: Path) -> tuple[dict, list[Path]]:
    """Write ``environment.json`` and ``environment.npz``; the JSON's content and the paths."""
    from auvfleet.io.environment_export import write_environment_json, write_environment_npz

    written = [out / "environment.json", out / "environment.npz"]
    summary = write_environment_json(written[0], env, scenario)
    write_environment_npz(written[1], env)
    return summary, written


def _write_environment(args) -> tuple[dict, list[Path], float]:
    from auvfleet.environment.build import build_loaded

    loaded = load_scenario(args.scenario)
    out = _out_dir(args.out, args)
    start = time.perf_counter()
    env = build_loaded(loaded, seed=args.seed)
    build_s = time.perf_counter() - start
    summary, written = _export_environment(env, loaded.scenario, out)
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


def _cmd_env(args) -> int:
    summary, written, build_s = _write_environment(args)
    _print_environment_summary(summary, written, build_s)
    return EXIT_OK


def _planner_choice(args, scenario) -> tuple[str, dict]:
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


def _plan(args, loaded: LoadedScenario, env, out: Path, choice: tuple[str, dict]):
    """Plan the scenario's fleet with ``choice`` (:func:`_planner_choice` of ``args``) and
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
            callback=_progress_printer(params.get("iterations", scenario.planner.iterations)),
        )
    except ValueError as exc:  # a parameter the optimizer rejects
        raise UsageError(str(exc)) from None
    return _write_plan(args, loaded, env, out, result)


def _write_plan(args, loaded: LoadedScenario, env, out: Path, result):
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


def _cmd_plan(args) -> int:
    from auvfleet.environment.build import build_loaded

    loaded = load_scenario(args.scenario)
    choice = _planner_choice(args, loaded.scenario)
    out = _out_dir(args.out, args)
    env = build_loaded(loaded)
    result, _, written, plan_doc = _plan(args, loaded, env, out, choice)
    written += _write_mission_files(out, plan_doc)
    _print_plan_summary(result, written)
    if not result.feasible:
        print(f"infeasible plan: {len(result.violations)} violations", file=sys.stderr)
        print(result.validation.summary(), file=sys.stderr)
        return EXIT_NOT_SUCCESS
    return EXIT_OK


def _progress_printer(iterations: int):
    """A one-line progress display on stderr, only when stderr is a terminal."""
    if not sys.stderr.isatty():
        return None

    def show(iteration: int, best: float) -> None:
        end = "\n" if iteration >= iterations else ""
        print(
            f"\r  iteration {iteration:4d}/{iterations}  best {best:.6g}",
            end=end,
            file=sys.stderr,
            flush=True,
        )

    return show


def _print_plan_summary(result, written: list[Path]) -> None:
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


def _cmd_init_quality(args) -> int:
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

    loaded = load_scenario(args.scenario)
    scenario = loaded.scenario
    out = _out_dir(args.out, args)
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


def _cmd_run(args) -> int:
    """Plan, fly, judge and show one mission (the main job)."""
    from auvfleet.environment.build import build_loaded
    from auvfleet.io.mission_export import (
        write_obstacles_csv,
        write_result_json,
        write_trajectories_csv,
    )
    from auvfleet.mission.simulate import run_mission

    wall0 = time.perf_counter()
    loaded = load_scenario(args.scenario)
    scenario = loaded.scenario
    choice = _planner_choice(args, scenario)
    out = _out_dir(args.out, args)
    env = build_loaded(loaded)
    if args.plan:  # fly a given plan: checked against the scenario before any output
        from auvfleet.cli_pareto import plan_from_file

        given = plan_from_file(args, loaded, env, UsageError)
    _, written = _export_environment(env, scenario, out)
    if args.plan:
        plan, algorithm, plan_files, plan_doc = _write_plan(args, loaded, env, out, given)
        algorithm = choice[0]  # re-planning during the mission uses the scalar planner
    else:
        plan, algorithm, plan_files, plan_doc = _plan(args, loaded, env, out, choice)
    written += plan_files
    _print_plan_summary(plan, [])
    if not plan.feasible:
        written += _write_mission_files(out, plan_doc)
        for path in written:
            print(f"wrote          {path}")
        print(
            f"no mission flown: the global plan is infeasible ({len(plan.violations)} violations)",
            file=sys.stderr,
        )
        print(plan.validation.summary(), file=sys.stderr)
        return EXIT_NOT_SUCCESS
    result = run_mission(
        scenario, env, plan, seed=args.seed, algorithm=algorithm, progress=_mission_progress()
    )
    mission_files = [out / "result.json", out / "trajectories.csv", out / "obstacles.csv"]
    write_result_json(mission_files[0], plan_doc, result)
    write_trajectories_csv(mission_files[1], result, loaded.frame)
    write_obstacles_csv(mission_files[2], result, loaded.frame)
    written += mission_files
    from auvfleet.io.mission_files import read_trajectories_csv

    # The tracks as trajectories.csv publishes them, so that `auvfleet export` of this
    # folder writes the same mission.geojson.
    tracks = read_trajectories_csv(mission_files[1])
    mission_doc = {"arrival_times": result.arrival_times, "reached": result.reached}
    written += _write_mission_files(out, plan_doc, tracks, mission_doc)
    if not args.no_figures:
        from auvfleet.viz import auv_colours
        from auvfleet.viz.mission_figures import plot_mission_3d, plot_mission_top
        from auvfleet.viz.mission_timeline import plot_mission_timeline

        figures = [out / n for n in ("mission_top.png", "mission_3d.png", "mission_timeline.png")]
        plot_mission_top(env, scenario, result, figures[0])
        plot_mission_3d(env, scenario, result, figures[1])
        plot_mission_timeline(
            result,
            scenario.safety.d_safe,
            figures[2],
            delta_min=scenario.safety.delta_min,
            colours=auv_colours(scenario),
        )
        written += figures
        written += _write_viewer(out)
    _print_mission_summary(result, time.perf_counter() - wall0)
    for path in written:
        print(f"wrote          {path}")
    if not result.success:
        for line in _mission_failures(result):
            print(line, file=sys.stderr)
        return EXIT_NOT_SUCCESS
    return EXIT_OK


def _cmd_pareto(args) -> int:
    from auvfleet.cli_pareto import cmd_pareto

    return cmd_pareto(args, UsageError, lambda path: _out_dir(path, args))


def _write_mission_files(out: Path, plan_doc: dict, tracks=None, mission=None) -> list[Path]:
    """The vehicle and GIS files of a plan (:mod:`auvfleet.io.mission_files`)."""
    from auvfleet.io.mission_files import write_mission_files

    return _mission_files(write_mission_files, out, plan_doc, tracks, mission)


def _mission_files(write, *args) -> list[Path]:
    """Call a mission-file writer; a document it cannot export is bad input (exit 2), and
    what it skipped (the geo files of a scenario without ``[geo]``, the vehicle files of
    an infeasible plan) is said on stderr."""
    from auvfleet.io.mission_files import ExportError

    try:
        written, skipped = write(*args)
    except ExportError as exc:
        raise UsageError(str(exc)) from None
    if skipped:
        print(f"note: {skipped}", file=sys.stderr)
    return written


def _cmd_export(args) -> int:
    """Write the vehicle and GIS files of an existing plan or result folder."""
    from auvfleet.cli_output import add_to_manifest
    from auvfleet.io.mission_files import export_folder

    written = _mission_files(export_folder, args.folder, args.out)
    # Files written into a run's folder belong to it: the next run there removes them.
    add_to_manifest(Path(args.out or args.folder), written)
    for path in written:
        print(f"wrote          {path}")
    return EXIT_OK


def _write_viewer(out: Path) -> list[Path]:
    """``mission.html`` of a finished run; a failure to write it is said on stderr and
    does not change the run's result (its files are all written already)."""
    try:
        from auvfleet.viz.mission_html import view_folder

        return [view_folder(out)]
    except Exception as exc:  # the viewer (even a missing plotly) must not hide the outcome
        print(f"note: mission.html not written: {exc}", file=sys.stderr)
        return []


def _cmd_view(args) -> int:
    """Write the viewer page of an existing result folder."""
    from auvfleet.viz.mission_html import FolderError, view_folder

    try:
        print(f"wrote          {view_folder(args.folder, args.out)}")
    except FolderError as exc:
        raise UsageError(str(exc)) from None
    folder = Path(args.folder)
    if not (folder / "result.json").is_file() and not (folder / "environment.npz").is_file():
        print(
            f"note: {folder} has no environment.json / environment.npz: plan.html shows the "
            "paths only (`auvfleet env SCENARIO --out DIR` writes them)",
            file=sys.stderr,
        )
    return EXIT_OK


def _mission_progress():
    """A one-line progress bar of simulated time on stderr, only when it is a terminal."""
    if not sys.stderr.isatty():
        return None
    width = 30

    def show(t: float, t_max: float, arrived: int, fleet: int) -> None:
        done = min(1.0, t / t_max) if t_max > 0 else 1.0
        bar = "#" * round(done * width)
        print(
            f"\r  mission [{bar:<{width}}] t {t:6.1f} s  arrived {arrived}/{fleet}",
            end="\n" if arrived == fleet else "",
            file=sys.stderr,
            flush=True,
        )

    return show


def _print_mission_summary(result, wall_s: float) -> None:
    m = result.metrics
    reached = sum(result.reached.values())
    verdict = "SUCCESS" if result.success else "FAILED"
    print(
        f"mission        {verdict}: {reached}/{len(result.reached)} AUVs reached their goals, "
        f"{len(result.collisions)} collisions"
    )
    arrivals = ", ".join(
        f"{n} {t:.1f} s" if t is not None else f"{n} -" for n, t in result.arrival_times.items()
    )
    print(f"arrivals       {arrivals}")
    print(
        f"margins        clearance {m['min_clearance']:.2f} m, altitude {m['min_altitude']:.2f} m,"
        f" separation {m['min_separation']:.2f} m, moving obstacles "
        f"{m['min_obstacle_distance']:.2f} m"
    )
    print(
        f"energy         {m['energy']:.1f} a.u. (the index Σ (α|v|² + β|a|² + γ|v − c|)·Δt "
        "of [planner.energy] over every track, not joules)"
    )
    print(
        f"deviation      max {m['max_deviation']:.1f} m, mean {m['mean_deviation']:.1f} m; "
        f"{m['replans']} re-plans, {m['recoveries']} recoveries"
    )
    print(
        f"simulated      {m['sim_time']:.1f} s in {m['steps']} steps, {m['wall_time']:.2f} s "
        f"wall ({m['sim_time'] / max(m['wall_time'], 1e-9):.0f}x real time); run {wall_s:.1f} s"
    )


def _mission_failures(result) -> list[str]:
    lines = [f"unreached goal: {n}" for n, ok in result.reached.items() if not ok]
    lines += [
        f"collision: {c.auv} with {c.with_} ({c.kind}) at t = {c.t:.1f} s, "
        f"({c.position[0]:.1f}, {c.position[1]:.1f}, {c.position[2]:.1f})"
        for c in result.collisions[:10]
    ]
    if len(result.collisions) > 10:
        lines.append(f"... and {len(result.collisions) - 10} more collisions")
    return lines


def _cmd_reproduce(args) -> int:
    """Rerun the paper's experiments over seeds (see :mod:`auvfleet.reproduce`)."""
    import shlex
    import signal

    from auvfleet.reproduce.engine import SchedulerError, SweepInterrupted
    from auvfleet.reproduce.run import ReproductionFailed, reproduce

    loaded = load_scenario(args.scenario)
    out = _out_dir(args.out)
    _announce_compilation()
    command = shlex.join(["auvfleet", *args.argv])  # for the report's header
    # A SIGTERM (a scheduler's kill, a closed terminal) stops the sweep as Ctrl-C does:
    # every finished task is already stored, and the next run resumes from them.
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    bar = _SweepProgress()
    try:
        outcome = reproduce(
            args.experiment,
            loaded,
            out,
            seeds=range(args.seeds),
            workers=args.workers,
            scheduler=args.dask_scheduler,
            particles=args.particles,
            iterations=args.iterations,
            figures=not args.no_figures,
            progress=bar,
            command=command,
        )
    except SchedulerError as exc:
        bar.close()
        raise UsageError(str(exc)) from None
    except ReproductionFailed as exc:
        bar.close()
        print(
            f"reproduce: {exc}; the finished tasks are stored in {out / 'tasks'}", file=sys.stderr
        )
        return EXIT_NOT_SUCCESS
    except SweepInterrupted as exc:
        bar.close()
        print(
            f"interrupted: {exc.stored} tasks stored in {out / 'tasks'}, {exc.remaining} "
            "not run; run the same command again to resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)
    bar.close()
    sweep = outcome.sweep
    for line in sweep.corrupt:
        print(f"redone (corrupt task file): {line}", file=sys.stderr)
    print(
        f"reproduce {args.experiment} — {loaded.scenario.name}, {args.seeds} seeds: "
        f"{sweep.computed} tasks computed, {sweep.reused} reused"
        + (f" ({sweep.derived} plans taken from the missions' results)" if sweep.derived else "")
        + "; "
        f"wall time {outcome.wall_s:.1f} s"
    )
    for section in outcome.sections:
        print(f"\n{section.title}")
        for finding in section.findings:
            print(f"  - {finding}")
    for path in outcome.written:
        print(f"wrote          {path}")
    if outcome.problems:
        for line in outcome.problems:
            print(line, file=sys.stderr)
        return EXIT_NOT_SUCCESS
    return EXIT_OK


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


class _SweepProgress:
    """Tasks done, failed and remaining: a bar on a terminal, else a line per 10 %."""

    def __init__(self) -> None:
        self.tty = sys.stderr.isatty()
        self.last = -1
        self.shown = False

    def __call__(self, done: int, failed: int, remaining: int) -> None:
        total = done + failed + remaining
        if total == 0:
            return
        frac = (done + failed) / total
        text = f"{done} done, {failed} failed, {remaining} remaining"
        if self.tty:
            width = 30
            fill = round(frac * width)
            print(f"\r[{'#' * fill}{'.' * (width - fill)}] {text}   ", end="", file=sys.stderr)
            self.shown = True
        else:
            decile = int(frac * 10)
            if decile != self.last:
                self.last = decile
                print(f"tasks: {text}", file=sys.stderr)
        sys.stderr.flush()

    def close(self) -> None:
        if self.tty and self.shown:
            print(file=sys.stderr)
            self.shown = False


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``auvfleet`` console script; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = _parser(algorithm_in(argv)).parse_args(argv)
    args.argv = argv
    handlers = {
        "scenario": _cmd_scenario,
        "env": _cmd_env,
        "plan": _cmd_plan,
        "init-quality": _cmd_init_quality,
        "run": _cmd_run,
        "reproduce": _cmd_reproduce,
        "export": _cmd_export,
        "view": _cmd_view,
        "pareto": _cmd_pareto,
    }
    if args.command in DEFAULT_FOLDERS:
        args.outputs = OutputFolder(
            args.command,
            argv,
            {
                "scenario": args.scenario,
                "seed": getattr(args, "seed", None),
                "algorithm": getattr(args, "algorithm", None),
            },
        )
    status, code = "failed", EXIT_BAD_INPUT
    ctrl_c = CtrlC()
    try:
        try:
            with ctrl_c:
                code = handlers[args.command](args)
        except Exception:
            if ctrl_c.received:  # an error the interruption caused (cli_interrupt)
                raise KeyboardInterrupt from None
            raise
        status = {EXIT_OK: "ok", EXIT_NOT_SUCCESS: "not-success"}.get(code, "failed")
        return code
    except ScenarioError as exc:
        for line in exc.problems:
            print(line, file=sys.stderr)
        return EXIT_BAD_INPUT
    except UsageError as exc:
        print(str(exc), file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        # Ctrl-C: one line, no traceback; files are written atomically, so none is half
        # written, and a folder this run made is removed (auvfleet.cli_output).
        status, code = "interrupted", EXIT_INTERRUPTED
        print("\ninterrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        status = "ok"
        return EXIT_OK
    except MemoryError:
        # The last line of defence: the scenario's sizes are capped when it is loaded, but
        # a population or sample count can still ask for more than the machine has.
        print(
            "memory: the input asks for more memory than this machine has (lower the "
            "particles, samples, grids or the domain)",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    except OSError as exc:  # a full disk, an unwritable folder: atomic writes left no part
        print(os_error_line(exc), file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        if getattr(args, "outputs", None) is not None:
            args.outputs.close(status, code)


def os_error_line(exc: OSError) -> str:
    """One line naming the file an I/O error is about and what happened."""
    what = exc.strerror or str(exc) or type(exc).__name__
    return f"cannot write {exc.filename}: {what}" if exc.filename else f"I/O error: {what}"


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
