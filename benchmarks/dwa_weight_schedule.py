"""How the DWA's time-varying weights (§4.2) change a mission: t̃ = progress × scale.

Run:  python benchmarks/dwa_weight_schedule.py [--seeds 5] [--scales 1,3] [--scenario default]

For each scale and seed: plan (IMOPSO, seed s), fly the mission with
``[dwa] progress_scale`` = scale, and report the weights at the end of the mission, the
share of AUVs that reached, collisions, least obstacle gap, mean arrival time and the
number of speed and yaw-rate changes per 100 steps (how smooth the flight was).
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

import numpy as np

from auvfleet.environment.build import build_loaded
from auvfleet.mission.dwa import cost_weights
from auvfleet.mission.simulate import run_mission
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario import load_scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--scales", default="1,3")
    parser.add_argument("--scenario", default="default")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    loaded = load_scenario(args.scenario)
    scenario, env = loaded.scenario, build_loaded(loaded)
    plans = [plan_fleet(scenario, env, seed=s) for s in range(args.seeds)]
    print(f"{args.scenario}, seeds 0…{args.seeds - 1}, {time.strftime('%Y-%m-%d')}\n")
    print(
        "| scale | weights at the end (goal, obstacle, smooth, energy) | reached | collisions "
        "| least obstacle gap | mean arrival | speed changes /100 steps | turn changes /100 steps |"
    )
    print("|---:|---|---:|---:|---:|---:|---:|---:|")
    for scale in (float(v) for v in args.scales.split(",")):
        dwa = scenario.dwa.model_copy(update={"progress_scale": scale})
        sc = scenario.model_copy(update={"dwa": dwa})
        reached = total = collisions = 0
        gaps, arrivals, dv, dh = [], [], [], []
        for seed, plan in enumerate(plans):
            r = run_mission(sc, env, plan, seed=seed)
            reached += sum(r.reached.values())
            total += len(r.reached)
            collisions += len(r.collisions)
            gaps.append(r.metrics["min_obstacle_distance"])
            arrivals += [t for t in r.arrival_times.values() if t is not None]
            for m in range(len(r.names)):
                act = r.trace.active[:, m]
                v = r.trace.speeds[act, m][8:]
                h = np.unwrap(r.trace.headings[act, m][8:])
                dv.append(100.0 * np.mean(np.abs(np.diff(v)) > 1e-9))
                dh.append(100.0 * np.mean(np.abs(np.diff(np.diff(h))) > 1e-3))
        w = cost_weights(1.0, scenario.dwa.weight_rates, scale)
        print(
            f"| {scale:g} | {', '.join(f'{x:.2f}' for x in w)} | {reached}/{total} | "
            f"{collisions} | {min(gaps):.2f} m | {statistics.mean(arrivals):.1f} s | "
            f"{statistics.median(dv):.1f} | {statistics.median(dh):.1f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
