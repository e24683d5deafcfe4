"""`auvfleet run salish-sea`: wall time of the whole command and the mission's speed.

Run:  python benchmarks/bench_real_sea.py [--repeats 5] [--scenario salish-sea] [--figures]

Each repeat runs the installed ``auvfleet run SCENARIO --out <tmp> [--no-figures]`` in a
fresh process (after one untimed warm-up run, so that numba's cache is warm, as on any
run after the first) and reads ``result.json``: the mission's simulated time over its own
wall time is the real-time factor. Prints one Markdown table: median, min and max of the
command's wall time and of the real-time factor, and the mission's outcome (identical in
every repeat: same scenario, same seed).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run_once(scenario: str, out: Path, figures: bool) -> tuple[float, dict]:
    exe = shutil.which("auvfleet")
    cmd = [exe] if exe else [sys.executable, "-m", "auvfleet"]
    cmd += ["run", scenario, "--out", str(out)] + ([] if figures else ["--no-figures"])
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if res.returncode not in (0, 3):
        raise SystemExit(f"auvfleet run failed ({res.returncode}):\n{res.stderr}")
    result = out / "result.json"
    mission = json.loads(result.read_text("utf-8"))["mission"] if result.is_file() else {}
    return wall, mission


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scenario", default="salish-sea")
    parser.add_argument("--figures", action="store_true", help="draw the figures too")
    args = parser.parse_args()
    walls, factors, missions = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        run_once(args.scenario, Path(tmp) / "warm-up", args.figures)
        for k in range(args.repeats):
            wall, mission = run_once(args.scenario, Path(tmp) / f"run{k}", args.figures)
            walls.append(wall)
            missions.append(mission)
            if mission:
                factors.append(mission["sim_time"] / mission["wall_time"])
    cmd = " ".join(["python", "benchmarks/bench_real_sea.py", *sys.argv[1:]])
    print(f"`{cmd}` — {time.strftime('%Y-%m-%d')}, median of {args.repeats}\n")
    print("| what | median | min | max |")
    print("|---|---:|---:|---:|")
    print(
        f"| `auvfleet run {args.scenario}{'' if args.figures else ' --no-figures'}` wall | "
        f"{statistics.median(walls):.1f} s | {min(walls):.1f} s | {max(walls):.1f} s |"
    )
    if factors:
        print(
            f"| mission real-time factor (sim / wall) | {statistics.median(factors):.0f}x | "
            f"{min(factors):.0f}x | {max(factors):.0f}x |"
        )
    m = missions[-1]
    if m:
        reached = sum(bool(v) for v in m["reached"].values())
        print(
            f"\nMission: success {m['success']}, {reached}/{len(m['reached'])} reached, "
            f"{len(m['collisions'])} collisions, {m['sim_time']:.0f} s simulated in "
            f"{m['steps']} steps, least separation {m['min_separation']:.1f} m, "
            f"least altitude {m['min_altitude']:.2f} m."
        )
    else:
        print("\nNo mission flown (the global plan was infeasible).")


if __name__ == "__main__":
    main()
