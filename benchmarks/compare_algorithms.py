"""The six global planners on the default scenario at the paper's budget, over seeds.

Run:  python benchmarks/compare_algorithms.py [--seeds 30]

GA, BOA, GWO, WOA, PSO and IMOPSO, each over seeds 0…N−1 with 100 particles × 100
iterations: median [IQR] of the total fitness and path length, mean ± std of energy,
smoothness and threat penalty, the feasible share, the median optimizer time, and a
two-sided paired Wilcoxon signed-rank test of each against IMOPSO on the total fitness
(plus IMOPSO's one-sided test against PSO and its path length relative to PSO's).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy import stats

from _runs import default_setup, mean_std, median_iqr, median_of, paired_p, run_seeds

ALGORITHMS = ("ga", "boa", "gwo", "woa", "pso", "imopso")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30)
    args = parser.parse_args()
    scenario, env = default_setup()
    seeds = range(args.seeds)
    start = time.perf_counter()
    results = {name: run_seeds(scenario, env, name, seeds) for name in ALGORITHMS}
    ref = results["imopso"]
    print(f"Six planners — default scenario, 100 × 100, seeds 0…{args.seeds - 1}\n")
    print(
        "| algorithm | total fitness | path length [m] | energy | smoothness [rad] | "
        "threat | feasible | time [s] | p vs IMOPSO |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, runs in results.items():
        p = paired_p(runs, ref) if name != "imopso" else float("nan")
        print(
            f"| {name} | {median_iqr([r.total_fitness for r in runs])} | "
            f"{median_iqr([r.path_length for r in runs])} | "
            f"{mean_std([r.energy for r in runs])} | {mean_std([r.smoothness for r in runs])} | "
            f"{mean_std([r.threat_penalty for r in runs])} | "
            f"{sum(r.feasible for r in runs)}/{len(runs)} | "
            f"{median_of(runs, 'elapsed_s'):.2f} | {'—' if p != p else f'{p:.3g}'} |"
        )
    pso = results["pso"]
    x = np.array([r.total_fitness for r in ref])
    y = np.array([r.total_fitness for r in pso])
    one_sided = stats.wilcoxon(x, y, alternative="less").pvalue
    dl = (median_of(ref, "path_length") / median_of(pso, "path_length") - 1) * 100
    dj = (median_of(ref, "total_fitness") / median_of(pso, "total_fitness") - 1) * 100
    best = min(results, key=lambda n: median_of(results[n], "total_fitness"))
    print(f"\nlowest median total fitness: {best}")
    print(
        f"IMOPSO vs PSO: median J {dj:+.1f} %, median path length {dl:+.1f} % "
        f"(paper: −3.2 % and −15.5 %); one-sided Wilcoxon p = {one_sided:.3g}"
    )
    print(f"wall time {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
