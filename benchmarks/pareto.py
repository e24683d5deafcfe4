"""Pareto fronts of MO-IMOPSO against pymoo's NSGA-II and MOPSO-CD (issue 16).

Run:  python benchmarks/pareto.py --seeds 10 [--scenes default,stress,salish-sea]
          [--particles N --iterations T] [--raw FILE] [--timing-runs R]

For every scene and seed 0 … N−1, each planner solves the same multi-objective fleet
problem (length, energy, risk) at the same budget, as ``auvfleet pareto`` does
(:func:`auvfleet.planning.front.pareto_fleet`, every front point judged by the validator):
``mo-imopso`` (its channel-seeded start), ``nsga2`` and ``mopso-cd`` with pymoo's defaults
(uniform start) and again from the same channel-seeded start (``+channels``). The scalar
IMOPSO plan of the same seed (``auvfleet plan``) is placed against MO-IMOPSO's front.

Hypervolume: of the front points the validator passes, objectives scaled by the ideal of
the union of every front of the scene (and the feasible weighted-sum plans) and the
reference point nadir + 10 % of the range of that union (so every run of a scene is
measured against one point; 1 = the whole box).
Tables: median [IQR] of hypervolume and feasible front size; paired Wilcoxon signed-rank
tests (``scipy.stats.wilcoxon``) of MO-IMOPSO against each peer over the seeds; where the
weighted-sum plan falls. With ``--timing-runs R``, the wall time of ``auvfleet pareto``
against ``auvfleet plan`` on the default scene, median of R runs each.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import stats

from auvfleet.environment.build import build_loaded
from auvfleet.planning.front import pareto_fleet
from auvfleet.planning.multiobjective import MultiObjectiveFleetProblem
from auvfleet.planning.pareto import dominance_matrix, hypervolume, reference_point
from auvfleet.planning.plan import plan_fleet
from auvfleet.planning.problem import problem_from_scenario
from auvfleet.scenario import load_scenario

ARMS = {
    "mo-imopso": ("mo-imopso", {}),
    "nsga2": ("nsga2", {}),
    "nsga2+channels": ("nsga2", {"seeding": "channels"}),
    "mopso-cd": ("mopso-cd", {}),
    "mopso-cd+channels": ("mopso-cd", {"seeding": "channels"}),
}


def run_scene(name: str, seeds, budget: dict, raw: list, save) -> None:
    """Every arm and the scalar IMOPSO on scene ``name``, records appended to ``raw``."""
    loaded = load_scenario(name)
    scenario = loaded.scenario
    env = build_loaded(loaded)
    mo = MultiObjectiveFleetProblem(problem_from_scenario(scenario, env))
    for seed in seeds:
        for arm, (algorithm, extra) in ARMS.items():
            t0 = time.perf_counter()
            r = pareto_fleet(
                scenario, env, algorithm=algorithm, seed=seed, params={**budget, **extra}
            )
            raw.append(
                {
                    "scene": name,
                    "seed": seed,
                    "arm": arm,
                    "nfev": r.front.nfev,
                    "solve_s": r.front.elapsed_s,
                    "total_s": time.perf_counter() - t0,
                    "F": r.front.F.tolist(),
                    "cv": r.front.cv.tolist(),
                    "feasible": r.feasible.tolist(),
                }
            )
            print(
                f"{name} seed {seed} {arm}: {len(r.plans)} points, {int(r.feasible.sum())} "
                f"feasible, {r.front.nfev} evaluations, {r.front.elapsed_s:.1f} s",
                file=sys.stderr,
                flush=True,
            )
            save()
        plan = plan_fleet(scenario, env, algorithm="imopso", seed=seed, params=budget)
        ev = mo.evaluate(plan.x[None, :])
        raw.append(
            {
                "scene": name,
                "seed": seed,
                "arm": "imopso (weighted sum)",
                "nfev": plan.optimization.nfev,
                "solve_s": plan.optimization.elapsed_s,
                "F": ev.F.tolist(),
                "cv": ev.cv.tolist(),
                "feasible": [bool(plan.feasible)],
            }
        )
        save()


def _mi(values) -> str:
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return "—"
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return f"{med:.4f} [{q1:.4f}, {q3:.4f}]"


def _feasible_front(rec) -> np.ndarray:
    F = np.asarray(rec["F"], dtype=float).reshape(-1, 3)
    return F[np.asarray(rec["feasible"], dtype=bool)]


def tables(raw: list) -> str:
    """The Markdown tables of the records."""
    lines = []
    for scene in dict.fromkeys(r["scene"] for r in raw):
        recs = [r for r in raw if r["scene"] == scene]
        fronts = [r for r in recs if r["arm"] in ARMS]
        # Every feasible front point of the scene, and the weighted-sum plans.
        union = np.concatenate([_feasible_front(r) for r in recs] + [np.zeros((0, 3))])
        seeds = sorted({r["seed"] for r in recs})
        lines.append(f"\n**{scene}** ({len(seeds)} seeds)\n")
        if union.shape[0] == 0:
            lines.append("no front point passes the validator in any run\n")
            continue
        ref, ideal = reference_point(union), union.min(axis=0)
        lines.append(
            f"reference point (length, energy, risk) = ({', '.join(f'{v:.4g}' for v in ref)}), "
            f"ideal = ({', '.join(f'{v:.4g}' for v in ideal)})\n"
        )
        planner_ok = sum(int(np.sum(np.asarray(r["cv"]) <= 0)) for r in fronts)
        rejected = sum(
            int(np.sum((np.asarray(r["cv"]) <= 0) & ~np.asarray(r["feasible"], dtype=bool)))
            for r in fronts
        )
        passed = sum(int(np.sum(r["feasible"])) for r in fronts)
        lines.append(
            f"front points the validator passes: {passed}; of the {planner_ok} the planner "
            f"counts feasible (V = 0), the validator rejects {rejected}\n"
        )
        hv: dict[str, dict[int, float]] = {}
        lines.append(
            "| planner | hypervolume, median [IQR] | feasible front size | evaluations | "
            "solve time [s] |"
        )
        lines.append("|---|---:|---:|---:|---:|")
        for arm in ARMS:
            rs = [r for r in fronts if r["arm"] == arm]
            if not rs:
                continue
            hv[arm] = {r["seed"]: hypervolume(_feasible_front(r), ref, ideal) for r in rs}
            sizes = [int(np.sum(r["feasible"])) for r in rs]
            lines.append(
                f"| {arm} | {_mi(list(hv[arm].values()))} | "
                f"{statistics.median(sizes):g} [{min(sizes)}–{max(sizes)}] | "
                f"{statistics.median(r['nfev'] for r in rs):g} | "
                f"{statistics.median(r['solve_s'] for r in rs):.1f} |"
            )
        lines.append("\nPaired Wilcoxon signed-rank test of MO-IMOPSO's hypervolume (per seed):\n")
        lines.append("| against | seeds | MO-IMOPSO higher | median difference | p (two-sided) |")
        lines.append("|---|---:|---:|---:|---:|")
        mine = hv.get("mo-imopso", {})
        for arm in ARMS:
            if arm == "mo-imopso" or arm not in hv:
                continue
            common = sorted(set(mine) & set(hv[arm]))
            d = np.array([mine[s] - hv[arm][s] for s in common])
            p = "—"
            if d.size and np.any(d != 0):
                p = f"{stats.wilcoxon(d).pvalue:.3g}"
            lines.append(
                f"| {arm} | {d.size} | {int((d > 0).sum())} | "
                f"{(np.median(d) if d.size else float('nan')):+.4f} | {p} |"
            )
        lines.append("\nThe weighted-sum IMOPSO plan of each seed against MO-IMOPSO's front:\n")
        lines.append(
            "| seed | its (length, energy, risk) | feasible | dominated by the front | "
            "dominates front points | hypervolume it adds |"
        )
        lines.append("|---:|---|---|---|---:|---:|")
        for seed in seeds:
            w = [r for r in recs if r["seed"] == seed and r["arm"] == "imopso (weighted sum)"]
            f = [r for r in fronts if r["seed"] == seed and r["arm"] == "mo-imopso"]
            if not w or not f:
                continue
            wF = np.asarray(w[0]["F"], dtype=float).reshape(-1, 3)
            front = _feasible_front(f[0])
            both = np.concatenate([front, wF])
            D = dominance_matrix(both)
            dominated = bool(D[: len(front), -1].any())
            dominates = int(D[-1, : len(front)].sum())
            gain = hypervolume(both, ref, ideal) - hypervolume(front, ref, ideal)
            lines.append(
                f"| {seed} | ({', '.join(f'{v:.4g}' for v in wF[0])}) | "
                f"{'yes' if w[0]['feasible'][0] else 'no'} | {'yes' if dominated else 'no'} | "
                f"{dominates} | {gain:.4f} |"
            )
    return "\n".join(lines)


def timing(runs: int) -> str:
    """Median wall time of ``auvfleet pareto`` and ``auvfleet plan`` on the default scene."""
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[1] / "src")
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    out: dict[str, list[float]] = {"plan": [], "pareto": []}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(runs):
            for command in ("plan", "pareto"):
                t0 = time.perf_counter()
                subprocess.run(
                    [
                        sys.executable,
                        "-m",
                        "auvfleet",
                        command,
                        "default",
                        "--no-figures",
                        "--out",
                        f"{tmp}/{command}{i}",
                    ],
                    env=env,
                    check=False,
                    capture_output=True,
                )
                out[command].append(time.perf_counter() - t0)
    plan, pareto = statistics.median(out["plan"]), statistics.median(out["pareto"])
    return (
        f"\n| command (default scene, paper's budget, --no-figures) | median wall time [s] "
        f"({runs} runs) |\n|---|---:|\n| auvfleet plan | {plan:.1f} |\n"
        f"| auvfleet pareto | {pareto:.1f} |\n\nratio pareto / plan = {pareto / plan:.2f}\n"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--scenes", default="default,stress,salish-sea")
    parser.add_argument("--particles", type=int, default=None)
    parser.add_argument("--iterations", type=int, default=None)
    parser.add_argument("--raw", default=None, help="JSON file of the runs (resumed if present)")
    parser.add_argument("--timing-runs", type=int, default=0)
    parser.add_argument("--tables-only", action="store_true", help="tables of --raw, no runs")
    args = parser.parse_args()
    budget = {k: v for k in ("particles", "iterations") if (v := getattr(args, k)) is not None}
    raw: list = []
    if args.raw and Path(args.raw).exists():
        raw = json.loads(Path(args.raw).read_text())

    def save() -> None:
        if args.raw:
            Path(args.raw).write_text(json.dumps(raw))

    if not args.tables_only:
        for scene in args.scenes.split(","):
            done = {r["seed"] for r in raw if r["scene"] == scene and r["arm"].startswith("imopso")}
            todo = [s for s in range(args.seeds) if s not in done]
            raw[:] = [r for r in raw if r["scene"] != scene or r["seed"] not in todo]
            run_scene(scene, todo, budget, raw, save)
    budget_text = " ".join(f"--{k} {v}" for k, v in budget.items())
    print(
        f"`python benchmarks/pareto.py --seeds {args.seeds} --scenes {args.scenes}"
        f"{' ' + budget_text if budget_text else ''}` — {time.strftime('%Y-%m-%d')}"
    )
    print(tables(raw))
    if args.timing_runs:
        print(timing(args.timing_runs))


if __name__ == "__main__":
    main()
