"""What keeping to the vehicle's turning radius and climb costs the global plan.

Run:  python benchmarks/envelope_cost.py [--scenario default] [--seeds 10]
          [--algorithm imopso] [--enforce both|true|false]

For seeds 0 … N−1, plans the scenario at its budget — with ``planner.enforce_flyability``
off (the paper's planning) and on (the default), or only one of them (``--enforce``) — and
prints a Markdown table of the median path length and J, how many plans the validator
finds feasible, and how many are flyable at cruise speed (``plan.json``'s ``flyable``).
"""

from __future__ import annotations

import argparse
import statistics
import time

from auvfleet.environment.build import build_loaded
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario import load_scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="default")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--algorithm", default="imopso")
    parser.add_argument(
        "--enforce", choices=("both", "true", "false"), default="both", help="rows to plan"
    )
    args = parser.parse_args()
    settings = {"both": (False, True), "true": (True,), "false": (False,)}[args.enforce]
    loaded = load_scenario(args.scenario)
    env = build_loaded(loaded)
    print(
        f"`python benchmarks/envelope_cost.py --scenario {args.scenario} --seeds {args.seeds} "
        f"--algorithm {args.algorithm} --enforce {args.enforce}` — {time.strftime('%Y-%m-%d')}\n"
    )
    print("| enforce_flyability | median path length | median J | feasible | flyable |")
    print("|---|---:|---:|---:|---:|")
    for enforce in settings:
        planner = loaded.scenario.planner.model_copy(update={"enforce_flyability": enforce})
        scenario = loaded.scenario.model_copy(update={"planner": planner})
        lengths, fitness, feasible, flyable = [], [], 0, 0
        for seed in range(args.seeds):
            plan = plan_fleet(scenario, env, algorithm=args.algorithm, seed=seed)
            lengths.append(plan.metrics["path_length"])
            fitness.append(plan.metrics["total_fitness"])
            feasible += plan.feasible
            flyable += plan.metrics["flyable"]
        print(
            f"| {str(enforce).lower()} | {statistics.median(lengths):.1f} m | "
            f"{statistics.median(fitness):.1f} | {feasible}/{args.seeds} | "
            f"{flyable}/{args.seeds} |"
        )


if __name__ == "__main__":
    main()
