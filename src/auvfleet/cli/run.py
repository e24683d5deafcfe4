"""``auvfleet run``, the main job: plan the fleet (or read ``--plan``), fly the mission,
write its results and figures, and say how it went."""

from __future__ import annotations

import sys
import time

from auvfleet.cli.export import write_mission_files, write_viewer
from auvfleet.cli.output import out_dir
from auvfleet.cli.pareto import plan_from_file
from auvfleet.cli.plan import (
    export_environment,
    plan_and_write,
    planner_choice,
    print_plan_summary,
    write_plan,
)
from auvfleet.cli.progress import mission_progress
from auvfleet.cli.scenario import load_checked
from auvfleet.cli.status import EXIT_NOT_SUCCESS, EXIT_OK

__all__ = ["cmd_run"]


def cmd_run(args) -> int:
    """Plan, fly, judge and show one mission (the main job)."""
    from auvfleet.environment.build import build_loaded
    from auvfleet.io.mission_export import (
        write_obstacles_csv,
        write_result_json,
        write_trajectories_csv,
    )
    from auvfleet.mission.simulate import run_mission

    wall0 = time.perf_counter()
    loaded = load_checked(args.scenario)
    scenario = loaded.scenario
    choice = planner_choice(args, scenario)
    out = out_dir(args.out, args)
    env = build_loaded(loaded)
    if args.plan:  # fly a given plan: checked against the scenario before any output
        given = plan_from_file(args, loaded, env)
    _, written = export_environment(env, scenario, out)
    if args.plan:
        plan, algorithm, plan_files, plan_doc = write_plan(args, loaded, env, out, given)
        algorithm = choice[0]  # re-planning during the mission uses the scalar planner
    else:
        plan, algorithm, plan_files, plan_doc = plan_and_write(args, loaded, env, out, choice)
    written += plan_files
    print_plan_summary(plan, [])
    if not plan.feasible:
        written += write_mission_files(out, plan_doc)
        for path in written:
            print(f"wrote          {path}")
        print(
            f"no mission flown: the global plan is infeasible ({len(plan.violations)} violations)",
            file=sys.stderr,
        )
        print(plan.validation.summary(), file=sys.stderr)
        return EXIT_NOT_SUCCESS
    result = run_mission(
        scenario, env, plan, seed=args.seed, algorithm=algorithm, progress=mission_progress()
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
    written += write_mission_files(out, plan_doc, tracks, mission_doc)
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
        written += write_viewer(out)
    _print_mission_summary(result, time.perf_counter() - wall0)
    for path in written:
        print(f"wrote          {path}")
    if not result.success:
        for line in _mission_failures(result):
            print(line, file=sys.stderr)
        return EXIT_NOT_SUCCESS
    return EXIT_OK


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
