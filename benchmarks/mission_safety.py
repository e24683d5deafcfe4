"""Safety of the whole mission over many seeds: collisions, separation, goal reach.

Run:  python benchmarks/mission_safety.py [--seeds 20] [--scenarios default,stress,salish-sea]
          [--algorithm imopso]

For every scenario and seed s = 0 … N−1: plan with the algorithm (seed s), fly the
mission (seed s: obstacle motion, sensor noise, re-planning), and let the independent
validator judge the executed trajectories against the seabed, the solids, the domain, the
other AUVs (d_safe) and the moving obstacles. Prints one Markdown table per scenario, one
row per seed, and a summary line. "Speed changes (undone)" counts, over the fleet, the
steps at which an AUV under way changed its speed (after its first 8 steps, its
acceleration from rest), and in brackets those undone by a change the other way within
two steps (1 s at Δt = 0.5 s): chatter.
"""

from __future__ import annotations

import argparse
import time
import warnings
from collections import Counter

from auvfleet.environment.build import build_loaded
from auvfleet.mission.metrics import speed_changes
from auvfleet.mission.simulate import run_mission
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario import load_scenario


def fleet_speed_changes(trace) -> tuple[int, int]:
    """(changes of speed, changes undone within two steps) over the fleet's AUVs under way,
    after their first 8 steps (:func:`auvfleet.mission.metrics.speed_changes`)."""
    counts = [
        speed_changes(trace.speeds[trace.active[:, m], m][8:]) for m in range(trace.speeds.shape[1])
    ]
    return sum(c for c, _ in counts), sum(u for _, u in counts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--scenarios", default="default,stress")
    parser.add_argument("--algorithm", default="imopso")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    print(f"{args.algorithm} plans, seeds 0…{args.seeds - 1}, {time.strftime('%Y-%m-%d')}\n")
    for name in args.scenarios.split(","):
        loaded = load_scenario(name)  # a built-in name or a scenario file
        scenario, env = loaded.scenario, build_loaded(loaded)
        d_safe = scenario.safety.d_safe
        n_obs = len(scenario.dynamic.obstacles)
        print(f"### {name} (d_safe = {d_safe} m, {n_obs} moving obstacles)\n")
        print(
            "| seed | plan | reached | collisions | min separation | min clearance "
            "| min altitude | min obstacle gap | max deviation | replans (predicted) "
            "| speed corrections | weight adaptations | recoveries | speed changes (undone) "
            "| sim time | wall |"
        )
        print("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        reached_all = collisions = below_d_safe = infeasible = 0
        kinds: Counter = Counter()
        min_sep = float("inf")
        acts: Counter = Counter()
        for seed in range(args.seeds):
            plan = plan_fleet(scenario, env, algorithm=args.algorithm, seed=seed)
            if not plan.feasible:
                infeasible += 1
                print(f"| {seed} | infeasible |{' – |' * 14}")
                continue
            r = run_mission(scenario, env, plan, seed=seed, algorithm=args.algorithm)
            m = r.metrics
            n_reached = sum(r.reached.values())
            reached_all += n_reached == len(r.reached)
            collisions += len(r.collisions)
            kinds.update(c.kind for c in r.collisions)
            below_d_safe += m["min_separation"] < d_safe
            min_sep = min(min_sep, m["min_separation"])
            for key in ("replans", "predicted_replans", "speed_corrections", "weight_adaptations"):
                acts[key] += m[key]
            changes, undone = fleet_speed_changes(r.trace)
            acts["speed_changes"] += changes
            acts["undone"] += undone
            print(
                f"| {seed} | feasible | {n_reached}/{len(r.reached)} | {len(r.collisions)} "
                f"| {m['min_separation']:.2f} m | {m['min_clearance']:.2f} m "
                f"| {m['min_altitude']:.2f} m | {m['min_obstacle_distance']:.2f} m "
                f"| {m['max_deviation']:.1f} m | {m['replans']} ({m['predicted_replans']}) "
                f"| {m['speed_corrections']} | {m['weight_adaptations']} | {m['recoveries']} "
                f"| {changes} ({undone}) | {m['sim_time']:.0f} s | {m['wall_time']:.1f} s |",
                flush=True,
            )
        kinds_text = ", ".join(f"{k} {n}" for k, n in kinds.items()) or "none"
        print(
            f"\n**{name}**: {collisions} collisions ({kinds_text}); every AUV reached its goal "
            f"in {reached_all}/{args.seeds - infeasible} missions; least separation "
            f"{min_sep:.2f} m ({below_d_safe} missions below d_safe); infeasible plans "
            f"{infeasible}/{args.seeds}. Mechanisms that acted: {acts['replans']} re-plans "
            f"({acts['predicted_replans']} with the obstacles' forecast), "
            f"{acts['speed_corrections']} speed corrections, {acts['weight_adaptations']} "
            f"channel-weight adaptations. Speed: {acts['speed_changes']} changes, "
            f"{acts['undone']} of them undone within 1 s.\n",
            flush=True,
        )


if __name__ == "__main__":
    main()
