"""Where one evaluation of box20's swarm goes: the planning kernels, part by part.

Run:  python benchmarks/bench_kernel_parts.py [--threads 1] [--repeats 7]

The ``box20`` case of ``bench_scale.py`` (the default scene with 20 AUVs, 400 particles):
a population of IMOPSO's channel-seeded candidates (``boundary_candidates``, seeded), then
the median wall time [ms] over ``--repeats`` calls (after one warm-up) of

- sampling the splines (``sample_paths_kernel``) into a new array, and into the scratch
  array the evaluation reuses,
- every term (``terms_of_paths``: the per-path kernel, then the pair kernel),
- the pair kernel alone (``fleet_pair_terms``),
- every term with the current reduced to its first snapshot (same layers: the time bracket
  collapses; what the lookup's second snapshot costs),
- every term without solids (what the clearance to the four solids costs),
- the whole evaluation (``terms``) as the optimizers call it,

with numba's thread count set to ``--threads`` (1: the kernels' own cost; 2: as planned).
The per-path kernel's share is "every term" less "the pair kernel".
"""

from __future__ import annotations

import argparse
import statistics
import time

import numba
import numpy as np

from auvfleet.environment.build import build_environment
from auvfleet.planning import _fused
from auvfleet.planning.problem import problem_from_scenario
from auvfleet.scenario import load_scenario
from bench_planning import fleet_of


def median_ms(call, repeats: int) -> float:
    call()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    scenario = load_scenario("default").scenario
    env = build_environment(scenario)
    problem = problem_from_scenario(fleet_of(scenario, 20), env)
    X = problem.boundary_candidates(400, np.random.default_rng(0))
    ctrl = np.ascontiguousarray(problem.control_points(X))
    paths = problem._sampled(ctrl)
    s = problem.settings
    _, t_node = problem.terms_of_paths(paths, ctrl)
    pair = np.empty((paths.shape[0], 5))

    def pair_kernel():
        _fused.fleet_pair_terms(
            paths, t_node, s.time_samples, s.d_safe, s.separation_margin, s.d_com,
            problem._comm, s.starts, s.goals, s.straight_times, pair,
        )  # fmt: skip

    rows = [
        ("sampling the splines", lambda: problem._sampled(ctrl)),
        ("sampling the splines into the reused scratch", lambda: problem._sampled(ctrl, True)),
        ("every term", lambda: problem.terms_of_paths(paths, ctrl)),
        ("the pair kernel alone", pair_kernel),
    ]
    out = [(name, median_ms(call, args.repeats)) for name, call in rows]
    scene = problem._scene
    heights, tgeom, cyl, cub, cgeom, czs, cts, cuv = scene
    variants = {
        "every term, the current's first snapshot only": (
            heights, tgeom, cyl, cub, cgeom, czs, cts[:1].copy(), np.ascontiguousarray(cuv[:1]),
        ),
        "every term, no solids": (
            heights, tgeom, cyl[:0].copy(), cub[:0].copy(), cgeom, czs, cts, cuv,
        ),
    }  # fmt: skip
    for name, arrays in variants.items():
        problem._scene = arrays
        out.append((name, median_ms(lambda: problem.terms_of_paths(paths, ctrl), args.repeats)))
    problem._scene = scene
    out.append(("the whole evaluation (terms)", median_ms(lambda: problem.terms(X), args.repeats)))
    print(
        f"`python benchmarks/bench_kernel_parts.py --threads {args.threads} --repeats "
        f"{args.repeats}` — {time.strftime('%Y-%m-%d')}: box20, 400 plans × 20 AUVs × "
        f"{paths.shape[2]} samples\n"
    )
    print("| part | median [ms] |\n|---|---:|")
    for name, ms in out:
        print(f"| {name} | {ms:.1f} |")


if __name__ == "__main__":
    main()
