"""IMOPSO's initialisation time on the default scenario (target: <= 50 ms).

Run:  python benchmarks/bench_imopso_init.py [--repeats 7]

Times the whole initial swarm of IMOPSO (Chebyshev sequences, the Voronoi channel search,
channel scoring and the injected particles) on a *fresh* planning problem each time, so
the critical channels are computed every run, and separately with the channels already
cached on the problem (as in every run after the first one on the same problem). Median
of ``--repeats`` runs after a warm-up that compiles the numba kernels.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from auvfleet.environment.build import build_environment
from auvfleet.planning.optimizers import get_optimizer
from auvfleet.planning.problem import problem_from_scenario
from auvfleet.scenario import load_scenario


def init_time(problem, seed: int) -> float:
    opt = get_optimizer("imopso")
    opt._lower, opt._upper = problem.lower, problem.upper  # what minimize() sets first
    start = time.perf_counter()
    opt._initial_population(problem, np.random.default_rng(seed))
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    scenario = load_scenario("default").scenario
    env = build_environment(scenario)
    init_time(problem_from_scenario(scenario, env), 0)  # warm-up
    fresh = [init_time(problem_from_scenario(scenario, env), s) for s in range(args.repeats)]
    cached_problem = problem_from_scenario(scenario, env)
    init_time(cached_problem, 0)
    cached = [init_time(cached_problem, s) for s in range(args.repeats)]
    print(f"IMOPSO initialisation, default scenario, median of {args.repeats}\n")
    print("| | median | max |")
    print("|---|---:|---:|")
    print(
        f"| fresh problem (channels computed) | {statistics.median(fresh) * 1e3:.1f} ms | "
        f"{max(fresh) * 1e3:.1f} ms |"
    )
    print(
        f"| channels cached | {statistics.median(cached) * 1e3:.1f} ms | "
        f"{max(cached) * 1e3:.1f} ms |"
    )


if __name__ == "__main__":
    main()
