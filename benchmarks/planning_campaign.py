"""A planning campaign against OMPL (issue 12): every planner, random and built-in scenes.

Every planner on random scenes of every kind and on the built-in scenarios; each AUV's
path length against OMPL's BIT* and RRT* planning it alone.

Run:  python benchmarks/planning_campaign.py --scenes N [--seeds S] [--salish-seeds 10]
          [--workers 2] [--cache benchmarks/.campaign_cache] [--fresh-planners]
          [--ompl-time 5] [--algorithms imopso,pso,ga,gwo,woa,boa] [--budgets paper,4x]
          [--ompl-fresh] [--export-ompl FILE] [--out FILE]
Needs the bench extra (`pip install -e ".[bench]"`: the `ompl` wheel, 2.0 or later).

Prints a Markdown report (and writes it to ``--out``): per planner and budget the share
of validator-feasible plans; per AUV the planner's path length over OMPL's best (median,
90th percentile — the worst decile — and maximum); the scenes where each planner fails,
by seed; OMPL's own successes; the issue's targets, computed from the records.

Decisions:

- **Scenes.** Random scene i (0 ≤ i < N) is ``auvfleet scenario random --kind K --seed
  s`` with K = KINDS[i mod 4] (seamounts, islands, canyon, real) and s = ⌊i / 4⌋, named
  ``K-s``: the kinds take turns and each kind's scenes are its seeds 0, 1, 2, …, so the
  first N scenes of a longer campaign are the scenes of a shorter one. Then the built-in
  ``default``, ``stress`` and ``salish-sea``. Scenes are written into the cache folder and
  identified by a hash of their files (built-ins: of their TOML and data files); a
  record made on another version of a scene is recomputed.
- **Planners and budgets.** Every registered optimizer (or ``--algorithms``) with planner
  seeds 0 … S−1 per scene (``--seeds``, default 1) and 0 … K−1 on salish-sea
  (``--salish-seeds``, default 10, the target's). "Paper" is the scenario's own
  ``[planner]`` particles × iterations, which ``plan_fleet`` uses by default; IMOPSO also
  runs at "4× iterations": the same particles, four times the iterations (``--budgets
  paper`` leaves them out, to iterate on the paper's budget quickly). Only the
  validator's verdict (``PlanResult.feasible``) makes a plan feasible.
- **Length ratio.** Per AUV of a feasible plan: the validator's length of its spline
  (dense 0.5 m samples) over OMPL's best polyline for that AUV alone; AUVs of infeasible
  plans and AUVs without an OMPL solution are not in the ratios (the report counts them).
  Every (scene, seed, AUV) is one sample of the median and percentiles. Two more columns
  take OMPL's accepted paths after its own shortcutting (`PathSimplifier.simplifyMax`):
  the issue's targets use the plain best of BIT* and RRT*, the tighter one is shown
  beside it.
- **OMPL** (:mod:`ompl_peer`): each AUV alone, BIT* and RRT* with
  `PathLengthOptimizationObjective`, ``--ompl-time`` seconds each (default 5), on
  `RealVectorStateSpace(3)` over the domain box, with the validator's static constraints
  (in the box, altitude at least the envelope's floor, clearance to solids at least
  ``--ompl-clearance``, default 0 as the validator; the climb limit when the scenario
  enforces flyability). The shorter exact solution that our validator accepts is the
  reference. Seeded from the scene and AUV names. Being anytime planners on a wall-clock
  budget, their lengths depend a little on the machine and its load; ``--ompl-checks``
  stops them after a number of motion checks instead, which is reproducible.
- **Cache.** One JSON file per (scene, planner, budget, seed) under
  ``CACHE/planner/<scene>/`` and per (scene, AUV) under ``CACHE/ompl/<scene>/``, written
  atomically; what exists is reused (a record of a crash is retried), so an interrupted
  campaign resumes. A planner record carries a fingerprint of the auvfleet source it was
  made with: ``--fresh-planners`` recomputes the planner records made by other source
  than the current one and keeps OMPL's, which do not depend on our planner. A plan is a
  function of the source, the scene and the seed, so a record of the current source is
  already fresh, and an interrupted ``--fresh-planners`` run resumes too. Without the
  flag, old planner records are used and the report says how many there are. OMPL
  records are recomputed when their settings (time, clearance, climb, spacing, checks)
  change.
- **Shipped references.** OMPL's records of the last full campaign ship in
  ``benchmarks/data/ompl_references.json.gz`` (written by ``--export-ompl``): a record
  missing from the cache is taken from there when its scene's files and its settings are
  the same, so a campaign on a new machine spends its time on our planners (about half of
  the two cores' 2 h otherwise) and compares them with the same references; the report
  says how many came from there and when they were made. ``--ompl-fresh`` computes them on
  this machine instead.
- **Parallel.** ``--workers`` processes (spawned; default 2) run one record each at a
  time, longest kinds first; every record depends only on its own inputs, so the tables
  do not depend on the worker count (OMPL's time budget aside, see above). Each worker
  keeps the last two scenes' environments built, and its numba kernels get
  cores / workers threads (``NUMBA_NUM_THREADS`` unless set): oversubscribed OpenMP
  threads made plans several times slower, and plans do not depend on the thread count.
"""

from __future__ import annotations

import argparse
import collections
import concurrent.futures as cf
import gzip
import hashlib
import json
import math
import multiprocessing
import os
import shutil
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

import auvfleet
from auvfleet.environment.build import build_loaded
from auvfleet.environment.random_scenes import KINDS, write_random_scenario
from auvfleet.io.atomic import atomic_path, write_text_atomic
from auvfleet.planning.optimizers import available, equal_budget_params
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario import load_scenario
from auvfleet.scenario.load import BUILTIN_SCENARIOS, builtin_data_dir, builtin_scenario_text
from ompl_peer import PLANNERS, ompl_reference, seed_for

BUILTINS = ("default", "stress", "salish-sea")
GROUPS = (*KINDS, *BUILTINS)
FOUR_X = 4
BUDGETS = {"paper": "paper budget", "4x": f"{FOUR_X}× iterations"}
DEFAULT_CACHE = Path(__file__).resolve().parent / ".campaign_cache"
#: OMPL's reference paths of the last full campaign, shipped with the benchmark: a campaign
#: on a new machine reuses those whose scene and settings match (``--ompl-fresh`` does not).
SHIPPED_OMPL = Path(__file__).resolve().parent / "data" / "ompl_references.json.gz"


@dataclass(frozen=True)
class Scene:
    id: str
    group: str  # its kind, or the built-in's name
    scene_seed: int | None  # the random scene's seed
    source: str  # scenario.toml of a random scene, or a built-in's name
    digest: str
    auvs: tuple[str, ...]
    planner_seeds: tuple[int, ...]


# --- scenes ----------------------------------------------------------------------------------


def _digest_files(paths) -> str:
    h = hashlib.sha256()
    for p in sorted(paths, key=lambda p: p.name):
        h.update(p.name.encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def source_fingerprint() -> str:
    """A hash of every .py file of the installed auvfleet package."""
    root = Path(auvfleet.__file__).resolve().parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def random_scene_names(n: int) -> list[tuple[str, int]]:
    """(kind, scene seed) of random scenes 0 … n−1: the kinds in turn, seeds counting up."""
    return [(KINDS[i % len(KINDS)], i // len(KINDS)) for i in range(n)]


def prepare_scenes(n: int, seeds: int, salish_seeds: int, cache: Path) -> list[Scene]:
    """Write the random scenes into ``cache/scenes`` (replacing any other version) and
    describe every scene of the campaign."""
    root = cache / "scenes"
    root.mkdir(parents=True, exist_ok=True)
    scenes = []
    for kind, seed in random_scene_names(n):
        sid = f"{kind}-{seed}"
        target = root / sid
        with tempfile.TemporaryDirectory(dir=root, prefix=f".{sid}-") as tmp:
            fresh = Path(tmp) / "scene"
            write_random_scenario(fresh, seed=seed, kind=kind)
            digest = _digest_files(fresh.iterdir())
            if not target.is_dir() or _digest_files(target.iterdir()) != digest:
                if target.exists():
                    shutil.rmtree(target)
                os.replace(fresh, target)
        source = target / "scenario.toml"
        auvs = tuple(a.name for a in load_scenario(source, check=False).scenario.auvs)
        scenes.append(Scene(sid, kind, seed, str(source), digest, auvs, tuple(range(seeds))))
    data = builtin_data_dir()
    for name in BUILTINS:
        assert name in BUILTIN_SCENARIOS
        h = hashlib.sha256(builtin_scenario_text(name).encode())
        h.update(_digest_files(p for p in data.iterdir() if p.name.startswith(f"{name}-")).encode())
        auvs = tuple(a.name for a in load_scenario(name, check=False).scenario.auvs)
        count = salish_seeds if name == "salish-sea" else seeds
        scenes.append(Scene(name, name, None, name, h.hexdigest()[:16], auvs, tuple(range(count))))
    return scenes


# --- records ---------------------------------------------------------------------------------


def _clean(obj):
    """JSON-ready: numpy scalars to Python, non-finite floats to None."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _read(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text("utf-8"))
    except (OSError, ValueError):
        return None


def planner_path(cache: Path, scene: Scene, algorithm: str, budget: str, seed: int) -> Path:
    return cache / "planner" / scene.id / f"{algorithm}-{budget}-seed{seed}.json"


def ompl_path(cache: Path, scene: Scene, auv: str) -> Path:
    return cache / "ompl" / scene.id / f"{auv}.json"


def read_shipped(path: Path | None) -> dict[tuple[str, str], dict]:
    """The OMPL records of a ``--export-ompl`` file, by (scene, AUV); {} if there is none."""
    if path is None or not path.is_file():
        return {}
    with gzip.open(path, "rt", encoding="utf-8") as f:
        records = json.load(f)
    return {(r["scene"], r["auv"]): r for r in records}


def export_ompl(path: Path, records: list[dict]) -> None:
    """Write ``records`` (sorted by scene and AUV) as gzipped JSON, atomically; the gzip
    header carries no time stamp, so the same records give the same bytes."""
    records = sorted(records, key=lambda r: (r["scene"], r["auv"]))
    data = json.dumps(records, separators=(",", ":")).encode("utf-8") + b"\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        tmp.write_bytes(gzip.compress(data, mtime=0))


def ompl_settings(args) -> dict[str, Any]:
    return {
        "time_s": float(args.ompl_time),
        "clearance": float(args.ompl_clearance),
        "climb": not args.ompl_no_climb,
        "spacing": None if args.ompl_spacing is None else float(args.ompl_spacing),
        "max_checks": args.ompl_checks,
    }


# --- work (in the worker processes) ---------------------------------------------------------

_BUILT: dict[tuple[str, str], tuple[Any, Any]] = {}


def _environment(scene: dict):
    """The scene's scenario and environment, built once per worker (the last two kept)."""
    key = (scene["id"], scene["digest"])
    if key not in _BUILT:
        while len(_BUILT) >= 2:
            _BUILT.pop(next(iter(_BUILT)))
        loaded = load_scenario(scene["source"])
        _BUILT[key] = (loaded.scenario, build_loaded(loaded))
    return _BUILT[key]


def _planner_record(job: dict) -> dict[str, Any]:
    scenario, env = _environment(job["scene"])
    # Every planner spends its whole budget (no stop at convergence).
    params = equal_budget_params(job["algorithm"])
    if job["budget"] == "4x":
        params["iterations"] = FOUR_X * scenario.planner.iterations
    plan = plan_fleet(scenario, env, algorithm=job["algorithm"], seed=job["seed"], params=params)
    by_auv: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    for v in plan.violations:
        by_auv[v.auv][v.kind] += 1
    return {
        "feasible": bool(plan.feasible),
        "violations": plan.validation.counts(),
        "particles": int(plan.params["particles"]),
        "iterations": int(plan.params["iterations"]),
        "elapsed_s": float(plan.optimization.elapsed_s),
        "per_auv": {
            name: {
                "length": float(plan.validation.per_auv[name]["length"]),
                "planner_length": float(plan.per_auv[name]["path_length"]),
                "min_clearance": float(plan.validation.per_auv[name]["min_clearance"]),
                "min_altitude": float(plan.validation.per_auv[name]["min_altitude"]),
                "violations": dict(by_auv.get(name, {})),
            }
            for name in plan.per_auv
        },
    }


def _ompl_record(job: dict) -> dict[str, Any]:
    scenario, env = _environment(job["scene"])
    names = [a.name for a in scenario.auvs]
    s = job["settings"]
    ref = ompl_reference(
        scenario,
        env,
        names.index(job["auv"]),
        time_s=s["time_s"],
        seed=seed_for(job["scene"]["id"], job["auv"]),
        clearance=s["clearance"],
        climb=s["climb"],
        spacing=s["spacing"],
        max_checks=s["max_checks"],
    )
    return {"ompl_version": metadata.version("ompl"), **ref}


def run_job(job: dict) -> dict[str, Any]:
    """Compute one record and write it atomically; return a line of progress."""
    t0 = time.perf_counter()
    head = {"scene": job["scene"]["id"], "scene_digest": job["scene"]["digest"]}
    try:
        if job["type"] == "planner":
            head |= {k: job[k] for k in ("algorithm", "budget", "seed", "fingerprint")}
            body = _planner_record(job)
        else:
            head |= {"auv": job["auv"], "settings": job["settings"]}
            body = _ompl_record(job)
    except Exception as exc:  # a crash is reported as such, not as a missing record
        body = {"error": f"{type(exc).__name__}: {exc}"}
    record = _clean({**head, **body, "wall_s": time.perf_counter() - t0})
    record["made"] = time.strftime("%Y-%m-%d %H:%M:%S")
    path = Path(job["path"])
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(record, indent=1) + "\n")
    return record


def _progress(record: dict) -> str:
    if "algorithm" in record:
        what = f"{record['algorithm']} {record['budget']} seed {record['seed']}"
    else:
        what = f"OMPL {record.get('auv', '')}"
    if "error" in record:
        verdict = f"ERROR {record['error']}"
    elif "algorithm" in record:
        verdict = "feasible" if record["feasible"] else "INFEASIBLE"
    elif record["best"]:
        verdict = f"{record['best']} {record['best_length']:.1f} m"
    else:
        verdict = "no OMPL path"
    return f"{record['scene']}: {what}: {verdict} ({record['wall_s']:.1f} s)"


# --- the campaign -----------------------------------------------------------------------------


def _ompl_ok(rec: dict | None, scene: Scene, settings: dict) -> bool:
    return (
        rec is not None
        and "error" not in rec
        and rec.get("scene_digest") == scene.digest
        and rec.get("settings") == settings
    )


def plan_work(args, scenes: list[Scene], cache: Path, fingerprint: str, shipped=None):
    """Every record of the campaign: (path, job or None when the cached record stands).

    An OMPL record missing from the cache is taken from ``shipped`` (:func:`read_shipped`)
    when that one is of the same scene and settings, and written into the cache; returns
    also how many were."""
    settings = ompl_settings(args)
    shipped = shipped or {}
    ompl, planner = [], []
    n_shipped = 0
    for scene in scenes:
        sd = asdict(scene)
        for auv in scene.auvs:
            path = ompl_path(cache, scene, auv)
            rec = _read(path)
            ok = _ompl_ok(rec, scene, settings)
            if not ok and _ompl_ok(shipped.get((scene.id, auv)), scene, settings):
                path.parent.mkdir(parents=True, exist_ok=True)
                write_text_atomic(path, json.dumps(shipped[(scene.id, auv)], indent=1) + "\n")
                ok = True
                n_shipped += 1
            job = {"type": "ompl", "scene": sd, "auv": auv, "settings": settings}
            ompl.append((path, None if ok else job | {"path": str(path)}))
        for algorithm in args.algorithms:
            for budget in args.budgets if algorithm == "imopso" else ("paper",):
                for seed in scene.planner_seeds:
                    path = planner_path(cache, scene, algorithm, budget, seed)
                    rec = _read(path)
                    ok = (
                        rec is not None
                        and "error" not in rec
                        and rec.get("scene_digest") == scene.digest
                        and not (args.fresh_planners and rec.get("fingerprint") != fingerprint)
                    )
                    job = {
                        "type": "planner",
                        "scene": sd,
                        "algorithm": algorithm,
                        "budget": budget,
                        "seed": seed,
                        "fingerprint": fingerprint,
                        "path": str(path),
                    }
                    planner.append((path, None if ok else job))
    return ompl, planner, n_shipped


def run_all(jobs: list[dict], workers: int) -> None:
    n = len(jobs)
    if n == 0:
        return
    if workers <= 1:
        for k, job in enumerate(jobs, 1):
            print(f"[{k}/{n}] {_progress(run_job(job))}", file=sys.stderr, flush=True)
        return
    # Each worker's numba kernels get an equal share of the cores (plans do not depend on
    # the thread count; oversubscribed OpenMP threads made runs several times slower).
    threads = max(1, (os.cpu_count() or 1) // workers)
    os.environ.setdefault("NUMBA_NUM_THREADS", str(threads))
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures = [pool.submit(run_job, job) for job in jobs]
        try:
            for k, fut in enumerate(cf.as_completed(futures), 1):
                print(f"[{k}/{n}] {_progress(fut.result())}", file=sys.stderr, flush=True)
        except KeyboardInterrupt:
            pool.shutdown(wait=False, cancel_futures=True)
            raise


# --- the report -----------------------------------------------------------------------------


def _share(runs: list[dict]) -> str:
    if not runs:
        return "—"
    k = sum(bool(r.get("feasible")) for r in runs)
    return f"{k}/{len(runs)} ({100.0 * k / len(runs):.0f} %)"


def _kinds(counts: dict) -> str:
    return ", ".join(f"{k} {n}" for k, n in sorted(counts.items())) or "no violation listed"


def _seeds(n: int) -> str:
    return "0" if n == 1 else f"0–{n - 1}"


def _fmt(x: float | None, digits: int = 3) -> str:
    return "—" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def build_report(args, scenes, ompl_recs, planner_recs, run_info) -> str:
    by_scene = {s.id: s for s in scenes}
    ref: dict[tuple[str, str], tuple[float, float]] = {}
    for rec in ompl_recs:
        if rec.get("best_length"):
            short = rec.get("shortcut_length") or rec["best_length"]
            ref[(rec["scene"], rec["auv"])] = (float(rec["best_length"]), float(short))
    configs = [
        (a, b) for a in args.algorithms for b in ("paper", "4x") if b == "paper" or a == "imopso"
    ]
    runs: dict[tuple[str, str], list[dict]] = {c: [] for c in configs}
    for rec in planner_recs:
        runs[(rec["algorithm"], rec["budget"])].append(rec)
    budgets = sorted({(r["particles"], r["iterations"]) for r in planner_recs if "particles" in r})

    out = []
    cmd = "python benchmarks/planning_campaign.py " + " ".join(sys.argv[1:])
    out.append("# Planning campaign against OMPL\n")
    out.append(f"`{cmd.strip()}` — {time.strftime('%Y-%m-%d')}\n")
    n_random = sum(s.group in KINDS for s in scenes)
    seeds = len(next((s.planner_seeds for s in scenes if s.group != "salish-sea"), ()))
    salish = len(by_scene["salish-sea"].planner_seeds) if "salish-sea" in by_scene else 0
    out.append(
        f"Scenes: {n_random} random (scene i: kind {'/'.join(KINDS)}[i mod 4], scene seed "
        f"⌊i/4⌋), `default`, `stress`, `salish-sea`. Planner seeds {_seeds(seeds)} per scene, "
        f"{_seeds(salish)} on salish-sea. Budgets: *paper* = the scenario's `[planner]` "
        f"particles × iterations; *{FOUR_X}× iterations* = the same particles, {FOUR_X} × the "
        "iterations (IMOPSO only). Particles × iterations run: "
        + ", ".join(f"{p} × {i}" for p, i in budgets)
        + ".\n"
    )
    st = ompl_settings(args)
    how = (
        f"{st['time_s']:g} s each"
        if st["max_checks"] is None
        else f"{st['max_checks']} motion checks each"
    )
    out.append(
        f"OMPL {_ompl_version(ompl_recs)}: BIT* and RRT* (path length objective, {how}) per "
        "AUV alone in the domain box, with the validator's static constraints: altitude ≥ the "
        "envelope floor (band's lower edge − tolerance), clearance to solids ≥ "
        f"{st['clearance']:g} m, "
        + ("the climb limit where flyability is enforced" if st["climb"] else "no climb limit")
        + "; no separation, moving obstacles or current. Reference = the shorter exact "
        "solution our validator accepts.\n"
    )

    # Feasible shares.
    out.append("## Validator-feasible plans\n")
    head = ["planner", "budget", "random scenes", *KINDS, "salish-sea seeds", "default", "stress"]
    out.append("| " + " | ".join(head) + " |")
    out.append("|---|---|" + "---:|" * (len(head) - 2))
    for alg, budget in configs:
        rs = runs[(alg, budget)]
        group = collections.defaultdict(list)
        for r in rs:
            group[by_scene[r["scene"]].group].append(r)
        random_runs = [r for g in KINDS for r in group[g]]
        cells = [_share(random_runs), *(_share(group[g]) for g in KINDS)]
        cells += [_share(group["salish-sea"]), _share(group["default"]), _share(group["stress"])]
        out.append(f"| {alg} | {BUDGETS[budget]} | " + " | ".join(cells) + " |")
    errors = [r for r in planner_recs if "error" in r]
    if errors:
        out.append(f"\n{len(errors)} planner runs crashed (counted infeasible): ")
        out.append(
            "; ".join(
                f"{r['scene']} {r['algorithm']} seed {r['seed']}: {r['error']}" for r in errors
            )
        )
    out.append("")

    # Length ratios: (group, over OMPL's best, over its best after shortcutting).
    ratios: dict[tuple[str, str], list[tuple[str, float, float]]] = {c: [] for c in configs}
    unmatched: dict[tuple[str, str], int] = collections.Counter()
    for c in configs:
        for r in runs[c]:
            if not r.get("feasible"):
                continue
            for name, a in r["per_auv"].items():
                best = ref.get((r["scene"], name))
                if best is None:
                    unmatched[c] += 1
                else:
                    group = by_scene[r["scene"]].group
                    ratios[c].append((group, a["length"] / best[0], a["length"] / best[1]))
    out.append("## Path length per AUV over OMPL's best\n")
    out.append(
        "Feasible plans only; planner length = the validator's length of the AUV's spline, "
        "OMPL's = its polyline's; each (scene, seed, AUV) one sample over the whole campaign. "
        "The last two columns take OMPL's paths after its own shortcutting "
        "(`PathSimplifier.simplifyMax`), a tighter reference than the issue's.\n"
    )
    out.append(
        "| planner | budget | AUVs | median | 90th percentile (worst decile) | max | min "
        "| AUVs of feasible plans without an OMPL path | median, shortcut OMPL "
        "| 90th pct, shortcut OMPL |"
    )
    out.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    stats = {}
    for c in configs:
        v = np.array([x[1] for x in ratios[c]])
        w = np.array([x[2] for x in ratios[c]])
        if v.size:
            med, p90 = np.percentile(v, [50, 90])
            stats[c] = (float(med), float(p90))
            cells = [str(v.size), _fmt(med), _fmt(p90), _fmt(v.max()), _fmt(v.min())]
            tail = [_fmt(float(x)) for x in np.percentile(w, [50, 90])]
        else:
            cells, tail = ["0", "—", "—", "—", "—"], ["—", "—"]
        cells += [str(unmatched[c]), *tail]
        out.append(f"| {c[0]} | {BUDGETS[c[1]]} | " + " | ".join(cells) + " |")
    out.append("\nMedian ratio by scene group (AUVs in brackets):\n")
    out.append("| planner | budget | " + " | ".join(GROUPS) + " |")
    out.append("|---|---|" + "---:|" * len(GROUPS))
    for c in configs:
        cells = []
        for g in GROUPS:
            v = [x[1] for x in ratios[c] if x[0] == g]
            cells.append(f"{np.median(v):.3f} ({len(v)})" if v else "—")
        out.append(f"| {c[0]} | {BUDGETS[c[1]]} | " + " | ".join(cells) + " |")
    out.append("")

    # Failures.
    out.append("## Where each planner fails\n")
    order = {s.id: k for k, s in enumerate(scenes)}
    for c in configs:
        failed = sorted(
            (r for r in runs[c] if not r.get("feasible")),
            key=lambda r: (order[r["scene"]], r["seed"]),
        )
        if not failed:
            out.append(f"- **{c[0]}, {BUDGETS[c[1]]}**: none of {len(runs[c])} runs.")
            continue
        per_scene = collections.defaultdict(list)
        for r in failed:
            what = r["error"] if "error" in r else _kinds(r["violations"])
            per_scene[r["scene"]].append(f"seed {r['seed']}: {what}")
        items = "; ".join(f"{sid} ({', '.join(v)})" for sid, v in per_scene.items())
        n_runs = f"{len(failed)} of {len(runs[c])} runs"
        out.append(f"- **{c[0]}, {BUDGETS[c[1]]}** ({n_runs}): {items}.")
    out.append("")

    # OMPL itself.
    out.append("## OMPL\n")
    out.extend(_ompl_section(ompl_recs))
    out.append("")

    # Targets.
    out.append("## Targets (IMOPSO, paper budget)\n")
    key = ("imopso", "paper")
    out.extend(_targets(runs.get(key, []), by_scene, stats.get(key)))
    out.append("")

    # Cost.
    out.append("## Cost\n")
    out.extend(_cost(args, scenes, ompl_recs, planner_recs, run_info))
    return "\n".join(out) + "\n"


def _ompl_version(recs) -> str:
    versions = sorted({r.get("ompl_version") for r in recs if r.get("ompl_version")})
    return ", ".join(versions) or "(no records)"


def _ompl_section(recs: list[dict]) -> list[str]:
    lines = []
    n = len(recs)
    errors = [r for r in recs if "error" in r]
    ok = [r for r in recs if "error" not in r]
    exact = {p: sum(bool(r["runs"][p]["exact"]) for r in ok) for p in PLANNERS}
    rejected = {
        p: [r for r in ok if r["runs"][p]["exact"] and not r["runs"][p]["check"]["feasible"]]
        for p in PLANNERS
    }
    best = collections.Counter(r["best"] for r in ok if r["best"])
    lines.append(
        f"- {n} AUVs planned alone; an exact solution from BIT* for {exact['bitstar']}, from "
        f"RRT* for {exact['rrtstar']}; a reference (exact and accepted by our validator) for "
        f"{sum(best.values())} (BIT* shorter {best['bitstar']}, RRT* shorter {best['rrtstar']})."
    )
    for p in PLANNERS:
        if rejected[p]:
            items = "; ".join(
                f"{r['scene']} {r['auv']} ({_kinds(r['runs'][p]['check']['violations'])})"
                for r in rejected[p]
            )
            lines.append(f"- Exact {p} paths our validator rejects: {items}.")
    short_bad = [
        f"{r['scene']} {r['auv']} {p}"
        for r in ok
        for p in PLANNERS
        if "shortcut_check" in r["runs"][p] and not r["runs"][p]["shortcut_check"]["feasible"]
    ]
    if short_bad:
        lines.append(f"- Shortcut paths our validator rejects: {'; '.join(short_bad)}.")
    gain = [1.0 - r["shortcut_length"] / r["best_length"] for r in ok if r["best"]]
    if gain:
        lines.append(
            f"- Shortcutting shortens the reference by {100 * np.median(gain):.2f} % (median), "
            f"{100 * np.max(gain):.2f} % at most."
        )
    none = [r for r in ok if not r["best"]]
    if none:
        items = "; ".join(
            f"{r['scene']} {r['auv']}"
            + ("" if all(r["ends_ok"]) else " (start or goal itself unsafe)")
            for r in none
        )
        lines.append(f"- No reference: {items}.")
    if errors:
        items = "; ".join(f"{r['scene']} {r['auv']}: {r['error']}" for r in errors)
        lines.append(f"- Crashed: {items}.")
    detour = [r["best_length"] / r["straight"] for r in ok if r["best"] and r["straight"] > 0]
    if detour:
        lines.append(
            f"- OMPL's best over the straight start–goal line: median {np.median(detour):.3f}, "
            f"max {np.max(detour):.3f}."
        )
    for p in PLANNERS:
        m = [r["runs"][p]["motions_checked"] for r in ok]
        e = [r["runs"][p]["elapsed_s"] for r in ok]
        if m:
            lines.append(
                f"- {p}: median {np.median(m):,.0f} motions checked per run, median run "
                f"{np.median(e):.2f} s."
            )
    return lines


def _targets(runs: list[dict], by_scene: dict, stats) -> list[str]:
    def mark(ok: bool) -> str:
        return "met" if ok else "NOT met"

    lines = []
    rnd = [r for r in runs if by_scene[r["scene"]].group in KINDS]
    scenes = {r["scene"] for r in rnd}
    if rnd:
        share = sum(bool(r.get("feasible")) for r in rnd) / len(rnd)
        note = "" if len(scenes) >= 100 else f" — on {len(scenes)} scenes, not the target's 100"
        lines.append(
            f"- Feasible on ≥ 95 % of random scenes: {100 * share:.1f} % of {len(rnd)} runs "
            f"→ {mark(share >= 0.95)}{note}."
        )
    sal = [r for r in runs if r["scene"] == "salish-sea"]
    if sal:
        k = sum(bool(r.get("feasible")) for r in sal)
        note = "" if len(sal) >= 10 else f" — {len(sal)} seeds, not the target's 10"
        lines.append(
            f"- Feasible on every salish-sea seed: {k}/{len(sal)} → {mark(k == len(sal))}{note}."
        )
    if stats:
        med, p90 = stats
        lines.append(f"- Median length ratio ≤ 1.05: {med:.3f} → {mark(med <= 1.05)}.")
        lines.append(
            f"- Worst-decile (90th percentile) ratio ≤ 1.10: {p90:.3f} → {mark(p90 <= 1.10)}."
        )
    else:
        lines.append("- Length ratios: no feasible IMOPSO plan with an OMPL reference.")
    return lines


def _cost(args, scenes, ompl_recs, planner_recs, run_info) -> list[str]:
    lines = [
        f"- This run: {run_info['computed']} records computed, {run_info['reused']} reused "
        f"from `{run_info['cache']}`, {run_info['wall_s']:.0f} s wall with {args.workers} "
        "workers."
    ]
    if run_info.get("shipped"):
        made = sorted(r.get("made", "")[:10] for r in ompl_recs if r.get("made"))
        lines.append(
            f"- Of OMPL's records, {run_info['shipped']} came from "
            f"`benchmarks/data/{SHIPPED_OMPL.name}` (made {made[0]} … {made[-1]}; "
            "`--ompl-fresh` computes them on this machine instead)."
        )
    p_cpu = sum(r.get("wall_s", 0.0) for r in planner_recs)
    o_cpu = sum(r.get("wall_s", 0.0) for r in ompl_recs)
    lines.append(
        f"- In the records: {len(planner_recs)} planner runs, {p_cpu:.0f} s; "
        f"{len(ompl_recs)} OMPL AUVs, {o_cpu:.0f} s (each job's own wall time)."
    )
    # Cost per scene: OMPL's, and the planners' per planner seed; scaled to the target's
    # campaign (100 random scenes, 10 salish-sea seeds) at this run's seeds per scene.
    ompl_cost = collections.defaultdict(float)
    seed_cost = collections.defaultdict(float)
    for r in ompl_recs:
        ompl_cost[r["scene"]] += r.get("wall_s", 0.0)
    for r in planner_recs:
        seed_cost[r["scene"]] += r.get("wall_s", 0.0)
    for sc in scenes:
        seed_cost[sc.id] /= max(len(sc.planner_seeds), 1)
    rnd = [ompl_cost[sc.id] + args.seeds * seed_cost[sc.id] for sc in scenes if sc.group in KINDS]
    if rnd:
        fixed = sum(
            ompl_cost[sc.id] + seed_cost[sc.id] * (10 if sc.group == "salish-sea" else args.seeds)
            for sc in scenes
            if sc.group not in KINDS
        )
        work = float(np.mean(rnd)) * 100 + fixed
        lines.append(
            f"- A random scene costs {np.mean(rnd):.0f} s of work here on average (OMPL and "
            f"{args.seeds} planner seed(s)); `--scenes 100 --seeds {args.seeds} "
            f"--salish-seeds 10` from an empty cache: about {work / 3600:.1f} h of work, "
            f"{work / 3600 / max(args.workers, 1):.1f} h wall with {args.workers} workers."
        )
    stale = sum(r.get("fingerprint") != run_info["fingerprint"] for r in planner_recs)
    if stale:
        lines.append(
            f"- {stale} planner records were made by other auvfleet source than the current "
            f"one ({run_info['fingerprint']}); `--fresh-planners` recomputes them."
        )
    else:
        lines.append(
            f"- Every planner record is of the current auvfleet source ({run_info['fingerprint']})."
        )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, required=True, help="random scenes (all kinds)")
    parser.add_argument("--seeds", type=int, default=1, help="planner seeds per scene")
    parser.add_argument("--salish-seeds", type=int, default=10, help="planner seeds, salish-sea")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--cache", type=Path, default=DEFAULT_CACHE)
    parser.add_argument("--fresh-planners", action="store_true")
    parser.add_argument("--algorithms", default=None, help="comma-separated; default: all")
    parser.add_argument(
        "--budgets", default="paper,4x", help="IMOPSO's budgets, comma-separated: paper, 4x"
    )
    parser.add_argument("--ompl-time", type=float, default=5.0, help="seconds per OMPL planner")
    parser.add_argument("--ompl-checks", type=int, default=None, help="motion checks instead")
    parser.add_argument("--ompl-clearance", type=float, default=0.0, help="[m] to solids")
    parser.add_argument("--ompl-no-climb", action="store_true", help="no climb limit for OMPL")
    parser.add_argument(
        "--ompl-spacing", type=float, default=None, help="[m] first clearance sample spacing"
    )
    parser.add_argument(
        "--ompl-fresh",
        action="store_true",
        help=f"compute OMPL's references here, not from {SHIPPED_OMPL.name}",
    )
    parser.add_argument(
        "--export-ompl", type=Path, default=None, help="write OMPL's records here (.json.gz)"
    )
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    registered = available()
    if args.algorithms is None:
        args.algorithms = ["imopso", *(a for a in registered if a != "imopso")]
    else:
        args.algorithms = [a.strip() for a in args.algorithms.split(",") if a.strip()]
        unknown = set(args.algorithms) - set(registered)
        if unknown:
            parser.error(f"unknown algorithms {sorted(unknown)} (registered: {registered})")
    args.budgets = tuple(b.strip() for b in args.budgets.split(",") if b.strip())
    if not args.budgets or set(args.budgets) - set(BUDGETS):
        parser.error(f"--budgets: some of {', '.join(BUDGETS)}")
    if args.scenes < 0 or args.seeds < 1 or args.salish_seeds < 1:
        parser.error("--scenes must be ≥ 0, --seeds and --salish-seeds ≥ 1")

    t0 = time.perf_counter()
    cache = args.cache.resolve()
    fingerprint = source_fingerprint()
    scenes = prepare_scenes(args.scenes, args.seeds, args.salish_seeds, cache)
    shipped = {} if args.ompl_fresh else read_shipped(SHIPPED_OMPL)
    ompl, planner, n_shipped = plan_work(args, scenes, cache, fingerprint, shipped)
    # The long OMPL jobs first, then the planners, heaviest budget first: fewer idle workers
    # at the end.
    jobs = [j for _, j in ompl if j] + sorted(
        (j for _, j in planner if j), key=lambda j: j["budget"] != "4x"
    )
    print(
        f"{len(scenes)} scenes, {len(ompl) + len(planner)} records, {len(jobs)} to compute "
        f"with {args.workers} workers",
        file=sys.stderr,
        flush=True,
    )
    run_all(jobs, args.workers)
    ompl_recs = [r for r in (_read(p) for p, _ in ompl) if r]
    planner_recs = [r for r in (_read(p) for p, _ in planner) if r]
    run_info = {
        "computed": len(jobs),
        "reused": len(ompl) + len(planner) - len(jobs),
        "cache": os.path.relpath(cache),
        "wall_s": time.perf_counter() - t0,
        "fingerprint": fingerprint,
        "shipped": n_shipped,
    }
    if args.export_ompl is not None:
        export_ompl(args.export_ompl, [r for r in ompl_recs if "error" not in r])
    text = build_report(args, scenes, ompl_recs, planner_recs, run_info)
    print(text, end="")
    if args.out is not None:
        write_text_atomic(args.out, text)


if __name__ == "__main__":
    main()
