"""The fast inner loop's wall time: ``python -m pytest -m "not slow"``, several runs.

Run:  python benchmarks/bench_test_suite.py [--repeats 3] [--marker "not slow"] [PATH ...]

One warm-up run first (it fills numba's cache, as any earlier run of the suite has on a
developer's machine; its time is printed, not counted), then ``--repeats`` timed runs in
fresh processes from the repository's root: median, min and max wall time, the number of
tests that ran, and the 1-minute load average before and after (the machine is shared:
a loaded machine stretches the figures). Issue 13's target: ≤ 90 s on 2 cores, warm
cache. Prints Markdown, with the date and the command line.
"""

from __future__ import annotations

import argparse
import datetime
import os
import re
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_suite(marker: str, paths: list[str]) -> tuple[float, str]:
    """Wall time [s] of one run of the suite (or of ``paths`` only) and its summary line
    ("N passed in …")."""
    # -o addopts= -q: the project's addopts (-q) once, so that pytest prints its summary.
    cmd = [sys.executable, "-m", "pytest", "-m", marker, "-o", "addopts=", "-q", "-p"]
    cmd += ["no:cacheprovider", *paths]
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - start
    lines = proc.stdout.strip().splitlines()
    summary = lines[-1] if lines else ""
    if proc.returncode != 0:
        raise SystemExit(f"the suite failed (exit {proc.returncode}): {summary}")
    return wall, summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--marker", default="not slow", help="pytest -m expression")
    parser.add_argument("paths", nargs="*", help="test files or folders (default: all)")
    args = parser.parse_args()

    load_before = os.getloadavg()[0]
    warm, _ = run_suite(args.marker, args.paths)
    runs, summary = [], ""
    for _ in range(args.repeats):
        wall, summary = run_suite(args.marker, args.paths)
        runs.append(wall)
    load_after = os.getloadavg()[0]
    passed = re.search(r"(\d+) passed", summary)
    command = shlex.join(["python", "benchmarks/bench_test_suite.py", *sys.argv[1:]])
    print(f"## The fast inner loop — {datetime.date.today().isoformat()}\n")
    print(f"Command: `{command}`. 1-minute load average before and after: "
          f"{load_before:.1f}, {load_after:.1f} ({os.cpu_count()} cores).\n")  # fmt: skip
    print("| what | figure | target |")
    print("|---|---:|---:|")
    print(
        f'| `python -m pytest -m "{args.marker}"{"".join(" " + p for p in args.paths)}`, '
        f"warm numba cache ({len(runs)} runs) "
        f"| {statistics.median(runs):.1f} s (min {min(runs):.1f}, max {max(runs):.1f}) "
        "| ≤ 90 s |"
    )
    print(f"| tests run | {passed.group(1) if passed else '?'} | |")
    print(f"| warm-up run (fills the numba cache if it is empty; not counted) | {warm:.1f} s | |")


if __name__ == "__main__":
    main()
