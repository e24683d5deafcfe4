"""What the time-varying weights of the global objective (§5.2) do to IMOPSO's plans.

Run:  python benchmarks/weight_schedule.py [--seeds 30] [--scenarios default,stress]
      [--schedules fixed,safety-first] [--amplitudes 1]

For each scenario, schedule (``[planner.weights] schedule``, with each amplitude for a
schedule other than ``fixed``) and seed: plan with the scenario's planner (IMOPSO, its
default parameters) and report, over the seeds, the median J at the fixed weights (every
schedule's J is scored there, progress 1), median fleet path length [m], median energy
[a.u.], median threat penalty ΣT, the share of feasible plans (the validator's verdict),
the least clearance to a solid and altitude above the seabed over all seeds [m], and the
two-sided Wilcoxon signed-rank p-value of J against ``fixed`` on the same seeds.
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

import numpy as np
from scipy import stats

from auvfleet.environment.build import build_environment
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario import load_scenario

FIELDS = ("total_fitness", "path_length", "energy", "threat_penalty")


def with_schedule(scenario, schedule: str, amplitude: float):
    """``scenario`` with ``[planner.weights] schedule`` and ``amplitude`` set."""
    weights = scenario.planner.weights.model_copy(
        update={"schedule": schedule, "amplitude": amplitude}
    )
    planner = scenario.planner.model_copy(update={"weights": weights})
    return scenario.model_copy(update={"planner": planner})


def run(scenario, env, seeds) -> list[dict]:
    """One plan per seed: its metrics and the validator's verdict."""
    rows = []
    for seed in seeds:
        r = plan_fleet(scenario, env, seed=seed)
        measured = {k: r.metrics[k] for k in (*FIELDS, "min_clearance", "min_altitude")}
        rows.append({**measured, "feasible": r.feasible})
    return rows


def paired_p(a: list[dict], b: list[dict]) -> float:
    x = np.array([r["total_fitness"] for r in a])
    y = np.array([r["total_fitness"] for r in b])
    if np.allclose(x, y):
        return float("nan")
    return float(stats.wilcoxon(x, y).pvalue)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--scenarios", default="default,stress")
    parser.add_argument("--schedules", default="fixed,safety-first")
    parser.add_argument("--amplitudes", default="1")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    seeds = range(args.seeds)
    amplitudes = [float(a) for a in args.amplitudes.split(",")]
    print(f"seeds 0…{args.seeds - 1}, {time.strftime('%Y-%m-%d')}\n")
    print(
        "| scenario | schedule | median J | median length [m] | median energy | "
        "median ΣT | feasible | least clearance [m] | least altitude [m] | p (J vs fixed) |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in args.scenarios.split(","):
        base = load_scenario(name).scenario
        env = build_environment(base)
        fixed = None
        for schedule in args.schedules.split(","):
            for amplitude in [1.0] if schedule == "fixed" else amplitudes:
                rows = run(with_schedule(base, schedule, amplitude), env, seeds)
                if schedule == "fixed":
                    fixed = rows
                label = schedule if schedule == "fixed" else f"{schedule}, A = {amplitude:g}"
                med = {k: statistics.median(r[k] for r in rows) for k in FIELDS}
                p = paired_p(fixed, rows) if fixed is not None else float("nan")
                print(
                    f"| {name} | {label} | {med['total_fitness']:,.1f} | "
                    f"{med['path_length']:,.1f} | {med['energy']:,.1f} | "
                    f"{med['threat_penalty']:.3f} | {sum(r['feasible'] for r in rows)}/"
                    f"{len(rows)} | {min(r['min_clearance'] for r in rows):.2f} | "
                    f"{min(r['min_altitude'] for r in rows):.2f} | {p:.3g} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
