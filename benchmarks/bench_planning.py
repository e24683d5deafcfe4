"""Planning benchmark: optimizer wall time, throughput, memory, scaling, and other libraries.

Run:  python benchmarks/bench_planning.py [--repeats 5] [--skip-external]

Prints Markdown tables:

1. every registered optimizer on the default scenario at the paper's budget (3 AUVs,
   100 particles, 100 iterations, 10 knots, 200 points): median wall time of the optimizer
   run, fleet evaluations per second, peak traced memory (tracemalloc, one extra run);
2. scaling of PSO over AUVs {1, 3, 10, 20}, particles {50, 100, 400} and points
   {100, 200, 400}, one factor at a time around the default, with the time per
   (particle · point · AUV) so that linear growth shows as a constant;
3. 10 AUVs, 200 particles, 200 iterations;
4. the same problem through mealpy's one-solution-at-a-time interface (its GWO and PSO)
   and pyswarms' GlobalBestPSO (both benchmark-only: ``pip install mealpy pyswarms``;
   mealpy pins numpy <= 1.26 in its metadata but runs with numpy 2, so install it with
   ``--no-deps`` beside an existing environment). ``--skip-external`` leaves them out.

The first planning call of a fresh process compiles the numba kernels (cached on disk
afterwards); every timing here follows a warm-up run.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
import tracemalloc

import numpy as np

from auvfleet.environment.build import build_environment
from auvfleet.planning.optimizers import available, get_optimizer
from auvfleet.planning.problem import problem_from_scenario
from auvfleet.scenario import load_scenario
from auvfleet.scenario.model import AUV


def fleet_of(scenario, n_auvs: int):
    """The default scenario with ``n_auvs`` AUVs crossing the box from west to east."""
    if n_auvs == len(scenario.auvs):
        return scenario
    template = scenario.auvs[0]
    ys = np.linspace(15.0, 185.0, n_auvs)
    auvs = [
        AUV(
            **{
                **template.model_dump(),
                "name": f"auv-{i + 1}",
                "start": (5.0, y, 50.0),
                "goal": (195.0, 200.0 - y, 50.0),
            }
        )
        for i, y in enumerate(ys)
    ]
    return scenario.model_copy(update={"auvs": auvs})


def run_once(problem, algorithm: str, particles: int, iterations: int, seed: int = 0):
    optimizer = get_optimizer(algorithm, particles=particles, iterations=iterations)
    return optimizer.minimize(problem, np.random.default_rng(seed))


def median_run(problem, algorithm, particles, iterations, repeats):
    run_once(problem, algorithm, particles, iterations)  # warm-up (JIT, caches)
    results = [run_once(problem, algorithm, particles, iterations, seed) for seed in range(repeats)]
    return statistics.median(r.elapsed_s for r in results), results[0].nfev


def peak_memory_mb(problem, algorithm, particles, iterations) -> float:
    tracemalloc.start()
    run_once(problem, algorithm, particles, iterations)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--skip-external", action="store_true")
    args = parser.parse_args()

    scenario = load_scenario("default").scenario
    env = build_environment(scenario)
    problem = problem_from_scenario(scenario, env)
    print(
        f"Planning benchmark — default scenario; {platform.machine()}, {os.cpu_count()} cores, "
        f"numpy {np.__version__}; medians of {args.repeats} runs (seeds 0…{args.repeats - 1})"
    )

    print("\n### Paper budget: 3 AUVs, 100 particles × 100 iterations, 10 knots, 200 points\n")
    print("| optimizer | median time | fleet evaluations / s | peak traced memory |")
    print("|---|---:|---:|---:|")
    ours = {}
    for name in available():
        med, nfev = median_run(problem, name, 100, 100, args.repeats)
        mem = peak_memory_mb(problem, name, 100, 100)
        ours[name] = med
        print(f"| {name} | {med:.3f} s | {nfev / med:,.0f} | {mem:.0f} MB |")

    print(
        "\n### Scaling (pso, 20 iterations; one factor varied, the others at 3 AUVs, "
        "100 particles, 200 points)\n"
    )
    print("| AUVs | particles | points | median time | ns per particle·point·AUV·iteration |")
    print("|---:|---:|---:|---:|---:|")
    configs = [(m, 100, 200) for m in (1, 3, 10, 20)]
    configs += [(3, p, 200) for p in (50, 400)] + [(3, 100, s) for s in (100, 400)]
    for n_auvs, particles, points in configs:
        scen = fleet_of(scenario, n_auvs)
        scen = scen.model_copy(
            update={"planner": scen.planner.model_copy(update={"samples": points})}
        )
        prob = problem_from_scenario(scen, env)
        med, _ = median_run(prob, "pso", particles, 20, min(args.repeats, 3))
        unit = med / (particles * 21 * points * n_auvs) * 1e9
        print(f"| {n_auvs} | {particles} | {points} | {med:.3f} s | {unit:.1f} |")

    print("\n### 10 AUVs, 200 particles × 200 iterations (pso)\n")
    prob10 = problem_from_scenario(fleet_of(scenario, 10), env)
    med, nfev = median_run(prob10, "pso", 200, 200, min(args.repeats, 3))
    print(f"median {med:.2f} s, {nfev / med:,.0f} fleet evaluations / s")

    if args.skip_external:
        return
    external(problem, ours, args.repeats)


def external(problem, ours: dict, repeats: int) -> None:
    """The same problem through mealpy (one solution at a time) and pyswarms."""
    try:
        import mealpy
        import pyswarms
    except ImportError:
        print("\n(mealpy / pyswarms not installed: external comparison skipped)")
        return
    from mealpy import GWO, PSO, FloatVar

    lb, ub = problem.lower, problem.upper

    def one(x):
        return float(problem.evaluate(np.asarray(x)[None, :], 1.0)[0])

    def mealpy_run(model_cls, seed):
        model = model_cls(epoch=100, pop_size=100)
        spec = {"obj_func": one, "bounds": FloatVar(lb=lb, ub=ub), "minmax": "min", "log_to": None}
        start = time.perf_counter()
        best = model.solve(spec, seed=seed)
        return time.perf_counter() - start, best.target.fitness

    def pyswarms_run(seed):
        np.random.seed(seed)  # noqa: NPY002 - pyswarms draws from numpy's global generator
        opt = pyswarms.single.GlobalBestPSO(
            n_particles=100,
            dimensions=problem.n_var,
            options={"c1": 1.49618, "c2": 1.49618, "w": 0.7298},
            bounds=(lb, ub),
        )
        start = time.perf_counter()
        cost, _ = opt.optimize(lambda X: problem.evaluate(X, 1.0), iters=100, verbose=False)
        return time.perf_counter() - start, cost

    n = max(1, min(repeats, 3))
    rows = []
    for label, fn, ours_name in (
        (
            f"mealpy {mealpy.__version__} OriginalGWO (one at a time)",
            lambda s: mealpy_run(GWO.OriginalGWO, s),
            "gwo",
        ),
        (
            f"mealpy {mealpy.__version__} OriginalPSO (one at a time)",
            lambda s: mealpy_run(PSO.OriginalPSO, s),
            "pso",
        ),
        (f"pyswarms {pyswarms.__version__} GlobalBestPSO (vectorised cost)", pyswarms_run, "pso"),
    ):
        fn(0)  # warm-up
        runs = [fn(seed) for seed in range(n)]
        med = statistics.median(t for t, _ in runs)
        best = statistics.median(f for _, f in runs)
        rows.append((label, med, best, ours_name, med / ours[ours_name]))
    print(f"\n### Other libraries on the same problem (100 × 100, median of {n})\n")
    print("| library | median time | median best J | auvfleet counterpart | time ratio |")
    print("|---|---:|---:|---|---:|")
    for label, med, best, name, ratio in rows:
        print(
            f"| {label} | {med:.2f} s | {best:,.0f} | {name} ({ours[name]:.2f} s) | {ratio:.1f}× |"
        )


if __name__ == "__main__":
    main()
