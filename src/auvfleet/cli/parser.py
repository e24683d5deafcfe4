"""The command line's whole argument grammar: every command, option and its help text.

Option values that are simple types are checked here (argparse's exit 2); values that need
the scenario or the registries are checked by the commands, so that a bad one is a
one-line message.
"""

from __future__ import annotations

import argparse

from auvfleet import __version__
from auvfleet.cli.help import (
    DEFAULT_REPRODUCE_OUT,
    main_epilog,
    param_epilog,
    scenario_help,
)
from auvfleet.cli.output import DEFAULT_FOLDERS

__all__ = ["build_parser"]


def build_parser(algorithm: str | None = None) -> argparse.ArgumentParser:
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
    run.add_argument(
        "--plan",
        default=None,
        metavar="FILE",
        help="fly this plan.json (from plan or pareto) instead of planning",
    )
    _add_pareto_parser(sub)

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


def _add_pareto_parser(sub) -> None:
    """The ``pareto`` subparser (its options checked by :func:`cmd_pareto`)."""
    p = sub.add_parser(
        "pareto",
        help="plan the fleet as a Pareto front of length, energy and risk; pick a plan",
        description="Write DIR/pareto.json, pareto.csv, pareto.png and plans/<k>/plan.json "
        "for every point of the front; with --pick, also DIR/plan.json of the picked point "
        "(fly it with `auvfleet run --plan DIR/plan.json`).",
    )
    _add_scenario_argument(p)
    p.add_argument(
        "--algorithm",
        default="mo-imopso",
        metavar="NAME",
        help="mo-imopso (default), nsga2 or mopso-cd (pymoo)",
    )
    p.add_argument("--seed", type=_seed, default=0, help="seed of the planner (default 0)")
    p.add_argument(
        "--objectives",
        default="length,energy,risk",
        metavar="NAMES",
        help="comma-separated objectives (default length,energy,risk; also smoothness, "
        "threat, separation, arrival)",
    )
    p.add_argument(
        "--out", default=DEFAULT_FOLDERS["pareto"], metavar="DIR", help="output directory"
    )
    p.add_argument(
        "--pick",
        default=None,
        metavar="RULE",
        help="also write DIR/plan.json of one point: knee, weighted, min-length, "
        "min-energy, min-risk (min-<objective>)",
    )
    p.add_argument(
        "--particles", type=_positive_int, default=None, help="population size (default: scenario)"
    )
    p.add_argument(
        "--iterations", type=_positive_int, default=None, help="iterations (default: scenario)"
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
