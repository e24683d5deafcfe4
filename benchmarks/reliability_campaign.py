"""A reliability campaign (issue 15, point 1): random missions planned, flown and judged.

Run:  python benchmarks/reliability_campaign.py --missions N [--seed S] [--workers W]
          [--dask-scheduler ADDRESS] [--out DIR] [--kinds seamounts,islands,canyon,real]
          [--auvs M] [--size METRES] [--max-current 0.5] [--particles P] [--iterations T]

Mission i is ``auvfleet scenario random --kind K --seed s`` with K = kinds[i mod 4] and
s = S + ⌊i / 4⌋ (the scenes of ``benchmarks/planning_campaign.py``), planned by IMOPSO at the
scene's own budget (the paper's 100 particles × 100 iterations) unless ``--particles`` /
``--iterations`` say otherwise, and flown by the mission loop exactly as ``auvfleet run
SCENE --seed s`` flies it; the independent validator judges every executed track. The
scenes have 2–10 AUVs (drawn unless ``--auvs``), moving obstacles crossing the AUVs'
straight lines, and a frozen layered current with vortices, scaled so that its speed stays
below ``--max-current`` (default 0.5) times the AUVs' cruise speed (``current_ratio`` in the
table: the current field's largest speed over the slowest AUV's cruise speed).

The tasks go through the reproduction's task store (``DIR/tasks/``, one checked JSON file
per mission): an interrupted campaign (Ctrl-C, SIGTERM, SIGKILL, a lost Dask worker)
resumes when the same command is run again, recomputing nothing that was stored.
Writes ``DIR/campaign_runs.csv`` (one row per mission, with the replay command of every
mission that is not ``ok``), ``DIR/campaign.csv`` (per kind and ``all``) and prints a
Markdown report (also ``DIR/campaign.md``).

Exit status: 0 when no mission had a collision, 3 when one had (or a task failed), 2 on
bad input or an output folder that cannot be written (full disk included), 130 when
interrupted (run again to resume).
"""

from __future__ import annotations

import argparse
import math
import shlex
import signal
import sys
import time
from pathlib import Path

from auvfleet.environment.random_scenes import KINDS
from auvfleet.io.atomic import write_text_atomic
from auvfleet.reproduce.campaign import (
    COLLISION_KINDS,
    MAX_CURRENT,
    campaign_specs,
    run_campaign,
)
from auvfleet.reproduce.engine import SchedulerError, SweepInterrupted

EXIT_OK, EXIT_BAD_INPUT, EXIT_NOT_SUCCESS, EXIT_INTERRUPTED = 0, 2, 3, 130


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--missions", type=int, required=True, help="number of missions (≥ 1)")
    p.add_argument("--seed", type=int, default=0, help="first scene seed (default 0)")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: cores)")
    p.add_argument("--dask-scheduler", default=None, help="run on this Dask scheduler")
    p.add_argument("--out", default="reliability-campaign", help="output folder")
    p.add_argument("--kinds", default=",".join(KINDS), help="scene kinds, taken in turn")
    p.add_argument("--auvs", type=int, default=None, help="fleet size of every scene (2–10)")
    p.add_argument("--size", type=float, default=None, help="side of every scene [m]")
    p.add_argument(
        "--max-current",
        type=float,
        default=MAX_CURRENT,
        help="cap on the current's speed, a fraction of the cruise speed (default 0.5)",
    )
    p.add_argument("--particles", type=int, default=None, help="IMOPSO particles")
    p.add_argument("--iterations", type=int, default=None, help="IMOPSO iterations")
    return p


def _fmt(x, digits: int = 2) -> str:
    if isinstance(x, float):
        return "—" if math.isnan(x) else f"{x:.{digits}f}"
    return str(x)


def report(outcome, command: str, wall_s: float) -> str:
    """The Markdown report: the summary table, then every failure with its replay."""
    lines = [f"Command: `{command}`", ""]
    s = outcome.sweep
    lines.append(
        f"{len(outcome.rows)} missions: {s.computed} computed now, {s.reused} reused from the "
        f"task store; wall time {wall_s:.0f} s, compute time in tasks {s.compute_s:.0f} s"
    )
    lines.append("")
    cols = [
        ("kind", "kind"),
        ("missions", "missions"),
        ("plan_feasible", "feasible plans"),
        ("all_reached", "all reached"),
        ("reached_share_of_feasible", "reached / feasible"),
        ("unreached", "unreached (safe)"),
        ("collisions", "collisions"),
        ("min_separation", "least separation [m]"),
        ("min_clearance", "least clearance [m]"),
        ("min_altitude", "least altitude [m]"),
        ("min_obstacle_distance", "least to moving obst. [m]"),
        ("recoveries", "recoveries"),
        ("replans", "re-plans"),
        ("current_ratio_max", "current / speed, max"),
    ]
    lines.append("| " + " | ".join(h for _, h in cols) + " |")
    lines.append("|" + "---|" * len(cols))
    for row in outcome.summary:
        lines.append("| " + " | ".join(_fmt(row[k]) for k, _ in cols) + " |")
    by_kind = {k: sum(int(r[f"collisions_{k}"]) for r in outcome.rows) for k in COLLISION_KINDS}
    found = ", ".join(f"{v} {k}" for k, v in by_kind.items() if v) or "none"
    lines += ["", f"Collisions by kind (validator): {found}.", ""]
    failures = outcome.failures
    if failures:
        lines.append(f"Missions that are not `ok` ({len(failures)}), with their replay:")
        lines.append("")
        for r in failures:
            lines.append(
                f"- mission {r['mission']} ({r['kind']}, seed {r['seed']}, {r['auvs']} AUVs): "
                f"{r['outcome']}, reached {r['reached']}/{r['auvs']}, {r['collisions']} "
                f"collisions, least separation {_fmt(r['min_separation'])} m — "
                f"`{r['replay']}`"
            )
    else:
        lines.append("Every mission is `ok`.")
    return "\n".join(lines) + "\n"


def _progress(done: int, failed: int, remaining: int) -> None:
    print(f"missions: {done} done, {failed} failed, {remaining} remaining", file=sys.stderr)


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    argv = list(sys.argv[1:] if argv is None else argv)
    command = shlex.join(["python", "benchmarks/reliability_campaign.py", *argv])
    try:
        specs = campaign_specs(
            args.missions,
            seed=args.seed,
            kinds=[k.strip() for k in args.kinds.split(",") if k.strip()],
            auvs=args.auvs,
            size=args.size,
            max_current=args.max_current,
            particles=args.particles,
            iterations=args.iterations,
        )
    except ValueError as exc:
        print(f"--{exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    out = Path(args.out)
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    t0 = time.perf_counter()
    try:
        out.mkdir(parents=True, exist_ok=True)
        outcome = run_campaign(
            specs, out, workers=args.workers, scheduler=args.dask_scheduler, progress=_progress
        )
        if outcome.sweep.failed:
            for spec, why in outcome.sweep.failed:
                print(f"task failed: {spec.label}: {why}", file=sys.stderr)
            return EXIT_NOT_SUCCESS
        text = report(outcome, command, time.perf_counter() - t0)
        write_text_atomic(out / "campaign.md", text)
    except SchedulerError as exc:
        print(str(exc), file=sys.stderr)
        return EXIT_BAD_INPUT
    except SweepInterrupted as exc:
        print(
            f"interrupted: {exc.stored} missions stored in {out / 'tasks'}, {exc.remaining} "
            "not run; run the same command again to resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    except OSError as exc:  # an unwritable folder, a full disk: nothing half-written
        where = exc.filename or out
        print(f"--out: cannot write {where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        signal.signal(signal.SIGTERM, previous)
    for line in outcome.sweep.corrupt:
        print(f"redone (corrupt task file): {line}", file=sys.stderr)
    sys.stdout.write(text)
    print(f"campaign: {outcome.sweep.computed} missions computed, {outcome.sweep.reused} reused")
    for path in [*outcome.written, out / "campaign.md"]:
        print(f"wrote          {path}")
    collided = sum(int(r["collisions"]) for r in outcome.rows)
    return EXIT_NOT_SUCCESS if collided else EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
