"""Planning at scale: many AUVs in the paper's box, ten AUVs across 30 km × 20 km of sea.

Run:  python benchmarks/bench_scale.py [--repeats 3] [--cases box20,salish10]

Two cases, each planned ``--repeats`` times with IMOPSO (seed 0; the median wall time of
``plan_fleet`` is reported, after one warm-up plan that compiles the kernels):

- ``box20``: the default scenario with 20 AUVs crossing the box from west to east
  (``bench_planning.fleet_of``), 400 particles × 200 iterations.
- ``salish10``: the ``salish-sea`` bathymetry and current cropped to 30 km × 20 km
  (y = 0 … 20 km north of its origin), with 10 AUVs drawn in its water (seeded: starts
  in the western third, goals in the eastern third, each end 60 m or more deep, at 40 %
  of the depth there), at the scenario's budget (100 × 100) with ``samples`` and
  ``altitude_margin`` set to ``"auto"``
  (:mod:`auvfleet.planning.resolution`).

Prints a Markdown table: case, AUVs, budget, samples and margins used, median wall time
[s] (all runs), the validator's verdict and the fleet's path length.
"""

from __future__ import annotations

import argparse
import re
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from auvfleet.environment.build import build_environment, build_loaded
from auvfleet.planning.plan import plan_fleet
from auvfleet.planning.resolution import path_resolution
from auvfleet.scenario import load_scenario
from bench_planning import fleet_of

DATA = Path(__file__).resolve().parents[1] / "src" / "auvfleet" / "scenario" / "data"


def box20():
    scenario = load_scenario("default").scenario
    env = build_environment(scenario)
    return fleet_of(scenario, 20), env, {"particles": 400, "iterations": 200}


def salish10(tmp: Path):
    """The cropped salish-sea scene with 10 AUVs (module notes)."""
    full = load_scenario("salish-sea")
    env = build_loaded(full)
    rng = np.random.default_rng(0)
    top = float(env.bounds[2, 1])

    def draw(x_lo: float, x_hi: float) -> np.ndarray:
        while True:
            p = rng.uniform([x_lo, 1000.0], [x_hi, 19000.0])
            depth = top - float(env.seabed(p[None])[0])
            if depth >= 60.0:
                return np.r_[p, top - 0.4 * depth]

    auvs = []
    for k in range(10):
        a, b = draw(1000.0, 10000.0), draw(20000.0, 29000.0)
        auvs.append(
            f'[[auvs]]\nname = "auv-{k + 1}"\nstart = [{a[0]:.1f}, {a[1]:.1f}, {a[2]:.1f}]\n'
            f"goal = [{b[0]:.1f}, {b[1]:.1f}, {b[2]:.1f}]\nspeed = 1.8\nmax_speed = 2.2\n"
            "max_accel = 0.1\nmax_yaw_rate = 0.1\nmax_yaw_accel = 0.05\n"
            "max_vertical_speed = 0.3\nmax_vertical_accel = 0.05\nsensing_range = 300.0\n"
            "altitude = [5.0, 200.0]\n"
        )
    text = (DATA / "salish-sea.toml").read_text("utf-8")
    head, _, tail = text.partition("[[auvs]]")
    tail = tail[tail.index("\n[planner]") :]  # drop the four AUVs, keep what follows
    head = head.replace("y = [0.0, 30000.0]", "y = [0.0, 20000.0]")
    head = re.sub(r'file = "(salish-sea-[a-z]+\.nc)"', lambda m: f'file = "{DATA / m[1]}"', head)
    tail = re.sub(r"\nsamples = \d+", '\nsamples = "auto"', tail, count=1)
    tail = re.sub(r"\naltitude_margin = [0-9.]+", '\naltitude_margin = "auto"', tail, count=1)
    if 'samples = "auto"' not in tail:
        tail = tail.replace("[planner]\n", '[planner]\nsamples = "auto"\n', 1)
    path = tmp / "salish10.toml"
    path.write_text(head + "\n".join(auvs) + tail, "utf-8")
    loaded = load_scenario(path)
    return loaded.scenario, build_loaded(loaded), {}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cases", default="box20,salish10")
    args = parser.parse_args()
    print(
        f"`python benchmarks/bench_scale.py --repeats {args.repeats} --cases {args.cases}` — "
        f"{time.strftime('%Y-%m-%d')}\n"
    )
    print("| case | AUVs | budget | samples, margins | wall time (median) | runs | plan | length |")
    print("|---|---:|---|---|---:|---|---|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for case in args.cases.split(","):
            scenario, env, params = box20() if case == "box20" else salish10(Path(tmp))
            res = path_resolution(scenario, env)
            plan_fleet(scenario, env, seed=0, params={"particles": 10, "iterations": 2})
            times, plan = [], None
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                # The whole budget is timed: no stop at convergence.
                full = {"stop_on_convergence": False, **params}
                plan = plan_fleet(scenario, env, seed=0, params=full)
                times.append(time.perf_counter() - t0)
            budget = params or {
                "particles": scenario.planner.particles,
                "iterations": scenario.planner.iterations,
            }
            print(
                f"| {case} | {len(scenario.auvs)} | {budget['particles']} × "
                f"{budget['iterations']} | S = {res.samples}, altitude "
                f"{res.altitude_margin:.2f} m, clearance {res.clearance_margin:.2f} m | "
                f"{statistics.median(times):.1f} s | "
                f"{', '.join(f'{t:.1f}' for t in times)} | "
                f"{'feasible' if plan.feasible else 'INFEASIBLE'} | "
                f"{plan.metrics['path_length'] / 1000.0:.2f} km |",
                flush=True,
            )


if __name__ == "__main__":
    main()
