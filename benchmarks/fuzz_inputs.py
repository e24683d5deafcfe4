"""Fuzzed inputs at scale (issue 15 point 3): the strategies of ``tests/fuzz_cases.py`` for
``--examples`` examples, reporting every command's exit codes, tracebacks and the oracle's
failures.

    PYTHONPATH=src python benchmarks/fuzz_inputs.py --examples 10000 [--parts param]

The examples are split as in the test suite: 70 % scenario files (each fed to
``scenario validate`` and, when rejected, to show, env, plan, run and init-quality), 25 %
``--param`` sets, 5 % bathymetry / current files. The target: 0 tracebacks, 0 exit codes
other than 0 or 2 (3 is counted apart: ``plan`` of a valid scene whose tiny-budget plan is
infeasible), 0 oracle failures.
"""

from __future__ import annotations

import argparse
import collections
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from hypothesis import HealthCheck, given, seed, settings

import fuzz_cases


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", type=int, default=10000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--parts",
        default="scenario,param,file",
        help="which of the three parts to run, comma-separated (each keeps its share of "
        "--examples)",
    )
    args = parser.parse_args(argv)
    parts = {x.strip() for x in args.parts.split(",") if x.strip()}
    if not parts or parts - {"scenario", "param", "file"}:
        parser.error("--parts: some of scenario, param, file")
    n = args.examples
    shares = {"scenario": round(0.70 * n), "param": round(0.25 * n)}
    shares["file"] = n - shares["scenario"] - shares["param"]
    fuzz_cases.RECORDER = outcomes = []
    failures: list[str] = []
    run_counts = collections.Counter()
    base = settings(
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
        derandomize=False,
    )
    work = Path(tempfile.mkdtemp(prefix="auvfleet-fuzz-"))
    scenario = work / "small.toml"
    scenario.write_text(fuzz_cases.SMALL_BASE)

    def guarded(kind, check):
        run_counts[kind] += 1
        with tempfile.TemporaryDirectory() as folder:
            try:
                check(Path(folder))
            except fuzz_cases.OracleError as exc:
                failures.append(f"{kind}: {str(exc)[:500]}")

    @seed(args.seed)
    @settings(base, max_examples=shares["scenario"])
    @given(case=fuzz_cases.scenario_cases())
    def scenarios(case):
        guarded("scenario", lambda f: fuzz_cases.check_scenario_case(case, f))

    @seed(args.seed)
    @settings(base, max_examples=shares["param"])
    @given(case=fuzz_cases.param_cases())
    def params(case):
        guarded("param", lambda f: fuzz_cases.check_param_case(case, scenario, f))

    @seed(args.seed)
    @settings(base, max_examples=shares["file"])
    @given(case=fuzz_cases.file_cases())
    def files(case):
        guarded(
            "file",
            lambda f: fuzz_cases.check_scenario_case(fuzz_cases.file_scenario_case(case, f), f),
        )

    start = time.perf_counter()
    for name, test in (("scenario", scenarios), ("param", params), ("file", files)):
        if name in parts:
            test()
    wall = time.perf_counter() - start
    codes = collections.Counter()
    tracebacks = 0
    for command, outcome in outcomes:
        codes[(command, outcome.code)] += 1
        tracebacks += outcome.exception is not None or "Traceback" in outcome.stderr
    print(f"examples       {sum(run_counts.values())} ({dict(run_counts)}), {wall:.0f} s")
    print(f"commands run   {len(outcomes)}")
    for (command, code), count in sorted(codes.items()):
        print(f"  {command:18s} exit {code:3d}: {count}")
    other = sum(c for (_, code), c in codes.items() if code not in (0, 2, 3))
    print(f"tracebacks     {tracebacks}")
    print(f"exit not 0/2/3 {other}")
    print(f"oracle failures {len(failures)}")
    for line in failures[:20]:
        print("  " + line.replace("\n", " | "))
    return 1 if failures or tracebacks or other else 0


if __name__ == "__main__":
    sys.exit(main())
