"""Feasibility of each optimizer's plan on the default scenario at the paper's budget.

Run:  python benchmarks/feasibility_baselines.py [--seeds 10] [--algorithms pso,ga,...]

For every registered optimizer (or those given) and seeds 0…N−1: plan with 100 particles
× 100 iterations, and report how many plans the independent validator accepts, with the
median total fitness and path length, and the violation kinds of the rejected plans.
"""

from __future__ import annotations

import argparse
import statistics
from collections import Counter

from auvfleet.environment.build import build_environment
from auvfleet.planning.optimizers import available
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario import load_scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--algorithms", default=",".join(available()))
    args = parser.parse_args()
    scenario = load_scenario("default").scenario
    env = build_environment(scenario)
    print(f"Default scenario, 100 particles × 100 iterations, seeds 0…{args.seeds - 1}\n")
    print("| optimizer | feasible | median J | median path length | violations of rejected plans |")
    print("|---|---:|---:|---:|---|")
    for name in args.algorithms.split(","):
        results = [plan_fleet(scenario, env, algorithm=name, seed=s) for s in range(args.seeds)]
        kinds = Counter(v.kind for r in results if not r.feasible for v in r.violations)
        feasible = sum(r.feasible for r in results)
        med_j = statistics.median(r.metrics["total_fitness"] for r in results)
        med_l = statistics.median(r.metrics["path_length"] for r in results)
        kinds_text = ", ".join(f"{k} {n}" for k, n in kinds.most_common()) or "—"
        print(
            f"| {name} | {feasible}/{args.seeds} | {med_j:,.0f} | {med_l:,.0f} m | {kinds_text} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
