"""Mission benchmark: the DWA step, the default mission end to end, simulated vs wall time.

Run:  python benchmarks/bench_mission.py [--repeats 5] [--steps 200]

Prints Markdown tables:

1. the decision of one AUV per step (K = 50 samples of (v, ω) × 3 vertical levels,
   T_p = 10, 10 moving obstacles in sensing range, two neighbours), over ``--steps``
   consecutive simulated steps of a scene where the AUV crosses the obstacles' lanes:
   the DWA step alone (with the prediction as input: admissibility against it and the
   collision probability), the prediction update (observation, ARIMA update or refit,
   physics prior, blend), and the two together — median, 90th percentile and mean (the
   mean carries the ARIMA refits, every ``arima_refit`` steps);
2. the default mission (imopso plan given): wall time of ``run_mission``, simulated time,
   and their ratio, median of ``--repeats`` runs;
3. ``auvfleet run`` on the default scenario as a user runs it (a fresh process: imports,
   environment, planning, mission, files and figures), median of ``--repeats``.

Timings are medians on a warm process (numba kernels compiled and cached first).
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np

from auvfleet.environment.build import build_environment
from auvfleet.mission import dwa
from auvfleet.mission.fleet import dwa_config
from auvfleet.mission.simulate import run_mission
from auvfleet.mission.tracking import ObstacleTracker
from auvfleet.mission.vehicle import VehicleLimits, VehicleState, advance
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario import load_scenario


def _ten_obstacle_scene():
    """The stress scenario's scene with its first 10 moving obstacles."""
    sc = load_scenario("stress").scenario
    dyn = sc.dynamic.model_copy(update={"obstacles": sc.dynamic.obstacles[:10]})
    return sc.model_copy(update={"dynamic": dyn})


def bench_dwa_step(steps: int) -> dict[str, list[float]]:
    scenario = _ten_obstacle_scene()
    env = build_environment(scenario)
    cfg = dwa_config(scenario)
    ms = scenario.mission
    safety = dwa.Safety(scenario.safety.d_safe, scenario.safety.delta_min, scenario.safety.t_resp)
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    tracker = ObstacleTracker(
        env.dynamic,
        ms.dt,
        cfg.horizon,
        alpha=ms.prediction_blend,
        position_noise=ms.sensor_noise[0],
        velocity_noise=ms.sensor_noise[1],
        refit_every=ms.arima_refit,
    )
    rng = np.random.default_rng(0)
    obstacles = env.dynamic.initial_state()
    state = VehicleState(np.array([40.0, 60.0, 50.0]), 0.8, speed=1.5)
    goal = np.array([170.0, 160.0, 50.0])
    times = {"dwa": [], "prediction": [], "both": []}
    for k in range(steps + 20):
        t = k * ms.dt
        # Two neighbours 20 m off either side, announcing straight rollouts.
        side = np.array([-np.sin(state.heading), np.cos(state.heading), 0.0]) * 20.0
        ahead = np.arange(1, cfg.horizon + 1)[:, None] * state.water_velocity()[None] * ms.dt
        neighbours = [
            dwa.Neighbour(
                n, state.position + s, state.water_velocity(), state.position + s + ahead, h
            )
            for n, s, h in (("left", side, True), ("right", -side, False))
        ]
        t0 = time.perf_counter()
        # The AUV senses everything (range 300 m): all 10 obstacles are predicted.
        tracker.observe(obstacles, state.position[None], [300.0], rng)
        hazards = tracker.predict(obstacles)
        t1 = time.perf_counter()
        decision = dwa.dwa_step(
            env,
            t,
            state,
            limits,
            goal,
            hazards,
            neighbours,
            cfg,
            safety,
            dt=ms.dt,
            progress=k / 400,
        )
        t2 = time.perf_counter()
        if k >= 20:  # after the ARIMA models' first fits
            times["prediction"].append(t1 - t0)
            times["dwa"].append(t2 - t1)
            times["both"].append(t2 - t0)
        state = advance(state, decision.control, env.current(state.position, t), ms.dt)
        obstacles = env.dynamic.step(obstacles, ms.dt, rng)
    return times


def _stats(samples: list[float]) -> tuple[float, float, float]:
    ms = np.asarray(samples) * 1e3
    return float(np.median(ms)), float(np.percentile(ms, 90)), float(ms.mean())


def bench_mission(repeats: int):
    scenario = load_scenario("default").scenario
    env = build_environment(scenario)
    plan = plan_fleet(scenario, env, algorithm="imopso", seed=0)
    run_mission(scenario, env, plan, seed=0)  # warm-up
    walls, sims = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = run_mission(scenario, env, plan, seed=0)
        walls.append(time.perf_counter() - t0)
        sims.append(result.metrics["sim_time"])
    return walls, sims, result


def bench_cli(repeats: int) -> list[float]:
    exe = shutil.which("auvfleet")
    cmd = [exe] if exe else [sys.executable, "-m", "auvfleet"]
    walls = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            res = subprocess.run([*cmd, "run", "--out", tmp], capture_output=True, text=True)
            walls.append(time.perf_counter() - t0)
            if res.returncode != 0:
                raise SystemExit(f"auvfleet run failed ({res.returncode}): {res.stderr}")
    return walls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"{os.cpu_count()} cores, {time.strftime('%Y-%m-%d')}\n"
    )
    bench_dwa_step(30)  # compile and warm up
    times = bench_dwa_step(args.steps)
    print(f"### DWA step, one AUV: K = 50 × 3 levels, T_p = 10, 10 obstacles, {args.steps} steps\n")
    print("| part | median | p90 | mean |")
    print("|---|---:|---:|---:|")
    for name, label in (
        ("dwa", "DWA decision (given the prediction)"),
        ("prediction", "prediction update (sense, ARIMA, prior, blend)"),
        ("both", "DWA step with prediction"),
    ):
        med, p90, mean = _stats(times[name])
        print(f"| {label} | {med:.3f} ms | {p90:.3f} ms | {mean:.3f} ms |")
    walls, sims, result = bench_mission(args.repeats)
    wall = statistics.median(walls)
    sim = statistics.median(sims)
    print(f"\n### Default mission (imopso plan, seed 0), median of {args.repeats}\n")
    print("| simulated time | steps | wall time | simulated / wall |")
    print("|---:|---:|---:|---:|")
    print(f"| {sim:.1f} s | {result.metrics['steps']} | {wall:.2f} s | {sim / wall:.0f}× |")
    cli = bench_cli(args.repeats)
    print(f"\n### `auvfleet run` (default scenario, fresh process), median of {args.repeats}\n")
    print(
        f"| wall time | min | max |\n|---:|---:|---:|\n| {statistics.median(cli):.1f} s "
        f"| {min(cli):.1f} s | {max(cli):.1f} s |"
    )


if __name__ == "__main__":
    main()
