"""``auvfleet reproduce``: rerun the paper's experiments over seeds, with a progress line,
resumable after Ctrl-C or SIGTERM (see :mod:`auvfleet.reproduce`)."""

from __future__ import annotations

import sys

from auvfleet.cli.jit import announce_compilation
from auvfleet.cli.output import out_dir
from auvfleet.cli.progress import SweepProgress
from auvfleet.cli.scenario import load_checked
from auvfleet.cli.status import EXIT_INTERRUPTED, EXIT_NOT_SUCCESS, EXIT_OK, UsageError

__all__ = ["cmd_reproduce"]


def cmd_reproduce(args) -> int:
    """Rerun the paper's experiments over seeds (see :mod:`auvfleet.reproduce`)."""
    import shlex
    import signal

    from auvfleet.reproduce.engine import SchedulerError, SweepInterrupted
    from auvfleet.reproduce.run import ReproductionFailed, reproduce

    loaded = load_checked(args.scenario)
    out = out_dir(args.out)
    announce_compilation()
    command = shlex.join(["auvfleet", *args.argv])  # for the report's header
    # A SIGTERM (a scheduler's kill, a closed terminal) stops the sweep as Ctrl-C does:
    # every finished task is already stored, and the next run resumes from them.
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    bar = SweepProgress()
    try:
        outcome = reproduce(
            args.experiment,
            loaded,
            out,
            seeds=range(args.seeds),
            workers=args.workers,
            scheduler=args.dask_scheduler,
            particles=args.particles,
            iterations=args.iterations,
            figures=not args.no_figures,
            progress=bar,
            command=command,
        )
    except SchedulerError as exc:
        bar.close()
        raise UsageError(str(exc)) from None
    except ReproductionFailed as exc:
        bar.close()
        print(
            f"reproduce: {exc}; the finished tasks are stored in {out / 'tasks'}", file=sys.stderr
        )
        return EXIT_NOT_SUCCESS
    except SweepInterrupted as exc:
        bar.close()
        print(
            f"interrupted: {exc.stored} tasks stored in {out / 'tasks'}, {exc.remaining} "
            "not run; run the same command again to resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)
    bar.close()
    sweep = outcome.sweep
    for line in sweep.corrupt:
        print(f"redone (corrupt task file): {line}", file=sys.stderr)
    print(
        f"reproduce {args.experiment} — {loaded.scenario.name}, {args.seeds} seeds: "
        f"{sweep.computed} tasks computed, {sweep.reused} reused"
        + (f" ({sweep.derived} plans taken from the missions' results)" if sweep.derived else "")
        + "; "
        f"wall time {outcome.wall_s:.1f} s"
    )
    for section in outcome.sections:
        print(f"\n{section.title}")
        for finding in section.findings:
            print(f"  - {finding}")
    for path in outcome.written:
        print(f"wrote          {path}")
    if outcome.problems:
        for line in outcome.problems:
            print(line, file=sys.stderr)
        return EXIT_NOT_SUCCESS
    return EXIT_OK


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt
