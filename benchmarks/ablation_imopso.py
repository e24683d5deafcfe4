"""IMOPSO ablation: each component switched off in turn, on the default scenario.

Run:  python benchmarks/ablation_imopso.py [--seeds 30]

For the full IMOPSO and for each variant with one component off (and with all off, which
is plain PSO), over seeds 0…N−1 at the paper's budget (100 particles × 100 iterations):
median [IQR] of the total fitness, the path length and the stopping iteration (the
iteration at which the convergence test first fired; 100 when it never did), the share
of feasible plans, and a paired Wilcoxon signed-rank test of each variant against the
full algorithm on the total fitness.
"""

from __future__ import annotations

import argparse
import time

from _runs import default_setup, median_iqr, median_of, paired_p, run_seeds

COMPONENTS = (
    "chebyshev",
    "pre_iteration",
    "boundary_injection",
    "dynamic_parameters",
    "levy",
    "differential",
    "local_search",
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30)
    args = parser.parse_args()
    scenario, env = default_setup()
    seeds = range(args.seeds)
    start = time.perf_counter()
    variants = {"full IMOPSO": {}}
    variants.update({f"without {c}": {c: False} for c in COMPONENTS})
    variants["all off (= PSO)"] = {c: False for c in COMPONENTS}
    results = {name: run_seeds(scenario, env, "imopso", seeds, p) for name, p in variants.items()}
    full = results["full IMOPSO"]
    print(f"IMOPSO ablation — default scenario, 100 × 100, seeds 0…{args.seeds - 1}\n")
    print(
        "| variant | total fitness | path length [m] | stop iteration | feasible | "
        "Δ median J vs full | p (Wilcoxon, J) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|")
    j_full = median_of(full, "total_fitness")
    for name, runs in results.items():
        dj = (median_of(runs, "total_fitness") - j_full) / j_full * 100
        p = paired_p(runs, full) if runs is not full else float("nan")
        print(
            f"| {name} | {median_iqr([r.total_fitness for r in runs])} | "
            f"{median_iqr([r.path_length for r in runs])} | "
            f"{median_iqr([r.stop_iteration for r in runs])} | "
            f"{sum(r.feasible for r in runs)}/{len(runs)} | {dj:+.1f} % | "
            f"{'—' if p != p else f'{p:.3g}'} |"
        )
    print(f"\nwall time {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
