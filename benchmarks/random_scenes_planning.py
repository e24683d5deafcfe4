"""How the global planner does on random scenes of every kind (a first look; the full
campaign against OMPL is issue 12's `planning_campaign.py`).

Run:  python benchmarks/random_scenes_planning.py [--seeds 5]
          [--kinds seamounts,islands,canyon,real] [--algorithm imopso] [--equal-budget]

For each kind and seed 0 … N−1: draws the scene (`auvfleet scenario random --seed S
--kind K`), plans it at its budget with seed 0, and prints one Markdown row: AUVs, the
validator's verdict, path length against the sum of straight lines, and the violations
by kind; then a summary line per kind. ``--equal-budget`` makes the planner spend its whole
budget (``equal_budget_params``: IMOPSO without its convergence stop), as
``planning_campaign.py`` runs it: with ``--seeds 25`` the scenes are the campaign's 100
random ones (scene i of the campaign is kind i mod 4, seed ⌊i / 4⌋), without its OMPL
references.
"""

from __future__ import annotations

import argparse
import collections
import tempfile
import time
from pathlib import Path

import numpy as np

from auvfleet.environment.build import build_loaded
from auvfleet.environment.random_scenes import write_random_scenario
from auvfleet.planning.optimizers import equal_budget_params
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario import load_scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--kinds", default="seamounts,islands,canyon,real")
    parser.add_argument("--algorithm", default="imopso")
    parser.add_argument(
        "--equal-budget", action="store_true", help="spend the whole budget (no early stop)"
    )
    args = parser.parse_args()
    params = equal_budget_params(args.algorithm) if args.equal_budget else {}
    flag = " --equal-budget" if args.equal_budget else ""
    print(
        f"`python benchmarks/random_scenes_planning.py --seeds {args.seeds} --kinds "
        f"{args.kinds} --algorithm {args.algorithm}{flag}` — {time.strftime('%Y-%m-%d')}\n"
    )
    print("| kind | seed | AUVs | plan | length / straight | violations | planning |")
    print("|---|---:|---:|---|---:|---|---:|")
    summary = []
    for kind in args.kinds.split(","):
        feasible = 0
        for seed in range(args.seeds):
            with tempfile.TemporaryDirectory() as tmp:
                write_random_scenario(Path(tmp), seed=seed, kind=kind)
                loaded = load_scenario(Path(tmp) / "scenario.toml")
                env = build_loaded(loaded)
                plan = plan_fleet(
                    loaded.scenario, env, algorithm=args.algorithm, seed=0, params=params
                )
            straight = sum(
                float(np.linalg.norm(np.subtract(a.goal, a.start))) for a in loaded.scenario.auvs
            )
            kinds = collections.Counter(v.kind for v in plan.violations)
            feasible += plan.feasible
            print(
                f"| {kind} | {seed} | {len(loaded.scenario.auvs)} | "
                f"{'feasible' if plan.feasible else 'INFEASIBLE'} | "
                f"{plan.metrics['path_length'] / straight:.2f} | "
                f"{', '.join(f'{k} {n}' for k, n in sorted(kinds.items())) or '—'} | "
                f"{plan.optimization.elapsed_s:.1f} s |"
            )
        summary.append(f"{kind} {feasible}/{args.seeds}")
    print("\nFeasible plans: " + ", ".join(summary) + ".")


if __name__ == "__main__":
    main()
