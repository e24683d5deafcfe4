"""Wall time of `auvfleet reproduce` from an empty output folder, median of repeats.

Run:  python benchmarks/bench_reproduce.py [--experiment all] [--seeds 3] [--repeats 3]
      [--workers N]

Each repeat runs the command line in a fresh temporary folder (nothing to resume), so it
measures the whole sweep plus tables, figures and the report. The numba kernels' on-disk
cache is warm after the first run on a machine; the first run after installing also
compiles them (about 40 s per worker process). Prints each repeat's wall time and the
median, and the tasks' own summed compute time of the last repeat.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", default="all")
    parser.add_argument("--scenario", default="default")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    walls = []
    compute = 0.0
    for k in range(args.repeats):
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [sys.executable, "-m", "auvfleet", "reproduce", args.experiment, args.scenario]
            cmd += ["--seeds", str(args.seeds), "--out", tmp]
            if args.workers:
                cmd += ["--workers", str(args.workers)]
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            walls.append(time.perf_counter() - t0)
            compute = sum(
                json.loads(p.read_text())["elapsed_s"] for p in (Path(tmp) / "tasks").glob("*.json")
            )
        print(f"repeat {k + 1}: {walls[-1]:.1f} s")
    print(
        f"auvfleet reproduce {args.experiment} {args.scenario} --seeds {args.seeds}"
        + (f" --workers {args.workers}" if args.workers else "")
        + f": median wall {statistics.median(walls):.1f} s over {len(walls)} runs "
        f"(min {min(walls):.1f}, max {max(walls):.1f}); tasks' compute {compute:.0f} s"
    )


if __name__ == "__main__":
    main()
