"""Environment benchmark: batch query throughput and build / solve times.

Run:  python benchmarks/bench_environment.py [--points 1000000] [--repeats 5]

Prints a Markdown table of medians over ``--repeats`` runs (after one warm-up run that
also compiles the numba kernels). Targets of issue 2 on a 2-core machine: seabed height
>= 10 M points/s, clearance to all solids >= 5 M points/s, current (x, y, z, t) >= 3 M
points/s, Navier–Stokes solve of the default scenario <= 5 s, building the default
Environment from its file <= 1 s plus the solve.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

from auvfleet.environment.build import (
    build_current,
    build_density,
    build_dynamic,
    build_environment,
    build_obstacles,
    build_terrain,
)
from auvfleet.scenario import load_scenario


def median_time(fn, repeats: int) -> tuple[float, float]:
    fn()  # warm-up: JIT compilation and caches
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    loaded = load_scenario("default")
    scenario = loaded.scenario
    env = build_environment(scenario)
    rng = np.random.default_rng(0)
    lo, hi = env.bounds[:, 0], env.bounds[:, 1]
    pts = rng.uniform(lo, hi, size=(args.points, 3))
    t = rng.uniform(0.0, scenario.current.duration, size=args.points)

    rows = []

    def rate(label, fn):
        med, _ = median_time(fn, args.repeats)
        rows.append((label, f"{args.points / med / 1e6:.1f} M points/s", f"{med * 1e3:.1f} ms"))

    rate("seabed height H(x, y)", lambda: env.seabed(pts))
    rate("clearance to all solids (2 cylinders + 2 cuboids)", lambda: env.clearance(pts))
    rate("current at (x, y, z, t)", lambda: env.current(pts, t))

    def static_build():
        load = load_scenario("default")
        terrain = build_terrain(load.scenario)
        obstacles = build_obstacles(load.scenario)
        build_dynamic(load.scenario, terrain)
        build_density(load.scenario, terrain, obstacles)

    med, _ = median_time(static_build, args.repeats)
    rows.append(
        ("load + validate + build (terrain, solids, obstacles, density)", "", f"{med:.2f} s")
    )
    med, _ = median_time(lambda: build_current(scenario), args.repeats)
    c = scenario.current
    rows.append(
        (
            f"Navier–Stokes solve ({len(c.layers)} layers, {c.grid}², {c.duration:g} s)",
            "",
            f"{med:.2f} s",
        )
    )

    print(
        f"Environment benchmark — {args.points:,} random points, median of {args.repeats} "
        f"runs; {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"numpy {np.__version__}"
    )
    print()
    print("| what | throughput | median time |")
    print("|---|---:|---:|")
    for label, thr, med in rows:
        print(f"| {label} | {thr} | {med} |")


if __name__ == "__main__":
    main()
