"""Run a sweep of tasks: in this process, in local worker processes, or on Dask.

:func:`run_sweep` first reads what the store already holds (a corrupt or partial file is
reported and its task run again), then runs only the missing tasks and stores each the
moment it finishes, so an interrupted sweep resumes where it stopped. Results depend on
the specs alone, never on the engine or the worker count: each task seeds its own
generators, and the summaries are built from the results in spec order, not in the order
the tasks happened to finish.
"""

from __future__ import annotations

import os
import signal
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from auvfleet.scenario.load import LoadedScenario

from .store import StoredTask, TaskStore
from .tasks import TaskSpec, execute

__all__ = ["SchedulerError", "SweepInterrupted", "SweepReport", "run_sweep"]

# A mission takes a few times longer than a planning run; starting the long tasks first
# keeps the workers busy to the end instead of leaving one long task alone at the tail.
_COST = {"campaign": 4.0, "mission": 4.0, "plan": 1.0, "init": 0.3}

Progress = Callable[[int, int, int], None]  # (done, failed, remaining)


class SchedulerError(RuntimeError):
    """The Dask scheduler given cannot be reached."""


class SweepInterrupted(KeyboardInterrupt):
    """The sweep was interrupted; every task finished before that is stored."""

    def __init__(self, stored: int, remaining: int) -> None:
        super().__init__(f"interrupted with {stored} tasks stored, {remaining} not run")
        self.stored = stored
        self.remaining = remaining


@dataclass
class SweepReport:
    """What a sweep did.

    Attributes
    ----------
    results : dict of TaskSpec to StoredTask
        Every task that has a result, stored earlier or now.
    reused : int
        Tasks found finished in the store (not recomputed).
    computed : int
        Tasks run by this sweep (``derived`` included).
    derived : int
        Planning tasks taken from a mission task's result rather than run again.
    failed : list of (TaskSpec, str)
        Tasks that raised, with the error; they have no file and run again next time.
    corrupt : list of str
        One line per unusable task file found (its task was run again).
    wall_s : float
        Wall time of the sweep [s].
    compute_s : float
        Sum of the computed tasks' own wall times [s].
    """

    results: dict[TaskSpec, StoredTask] = field(default_factory=dict)
    reused: int = 0
    computed: int = 0
    derived: int = 0
    failed: list[tuple[TaskSpec, str]] = field(default_factory=list)
    corrupt: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    compute_s: float = 0.0


def run_sweep(
    specs: Iterable[TaskSpec],
    loaded: LoadedScenario | None,
    store: TaskStore,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
) -> SweepReport:
    """Make sure every task of ``specs`` has a stored result.

    Parameters
    ----------
    specs : iterable of TaskSpec
        Duplicates are run once.
    loaded : LoadedScenario or None
        The scenario every spec names (by digest); None when every task brings its own
        (a reliability campaign's).
    store : TaskStore
        Where finished tasks are kept.
    workers : int, optional
        Local worker processes (default: the number of cores); 1 runs the tasks in this
        process. Ignored when ``scheduler`` is given.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:8786``) to run the tasks on.
    progress : callable, optional
        ``progress(done, failed, remaining)`` after the store is read and after every task.

    Raises
    ------
    SweepInterrupted
        On Ctrl-C (or SIGTERM turned into KeyboardInterrupt by the caller).
    SchedulerError
        When ``scheduler`` cannot be reached.
    """
    t0 = time.perf_counter()
    report = SweepReport()
    client = _connect(scheduler) if scheduler else None  # a bad address fails before work
    unique = list(dict.fromkeys(specs))
    pending: list[TaskSpec] = []
    for spec in unique:
        stored, why = store.load(spec)
        if stored is not None:
            report.results[spec] = stored
            report.reused += 1
        else:
            if why is not None:
                report.corrupt.append(why)
            pending.append(spec)
    # A planning run that is also the first half of a mission in this sweep is taken from
    # the mission's result instead of being run twice (same plan_fleet call, same summary).
    scheduled = set(pending)
    derived = [
        (spec, source)
        for spec in pending
        if (source := contained_in(spec)) is not None
        and (source in scheduled or source in report.results)
    ]
    skipped = {spec for spec, _ in derived}
    pending = [spec for spec in pending if spec not in skipped]
    pending.sort(key=lambda s: -_COST.get(s.kind, 1.0))

    def tick() -> None:
        if progress is not None:
            done = report.reused + report.computed
            progress(done, len(report.failed), len(unique) - done - len(report.failed))

    def finished(spec: TaskSpec, result: dict[str, Any], elapsed: float) -> None:
        store.save(spec, result, elapsed)
        report.results[spec] = StoredTask(spec, result, elapsed)
        report.computed += 1
        report.compute_s += elapsed
        tick()

    def failed(spec: TaskSpec, error: BaseException | str) -> None:
        text = error if isinstance(error, str) else f"{type(error).__name__}: {error}"
        report.failed.append((spec, text.splitlines()[0] if text else "failed"))
        tick()

    tick()
    n_workers = workers or os.cpu_count() or 1
    try:
        if pending:
            if client is not None:
                _run_dask(pending, loaded, client, finished, failed)
            elif n_workers <= 1 or len(pending) == 1:
                _run_here(pending, loaded, finished, failed)
            else:
                _run_pool(pending, loaded, n_workers, finished, failed)
        for spec, source in derived:
            if source in report.results:
                finished(spec, extract(spec, report.results[source].result), 0.0)
                report.derived += 1
            else:
                failed(spec, f"its mission task ({source.label}) failed")
    except KeyboardInterrupt:
        raise SweepInterrupted(
            report.reused + report.computed, len(unique) - report.reused - report.computed
        ) from None
    finally:
        if client is not None:
            client.close()
    report.wall_s = time.perf_counter() - t0
    return report


def contained_in(spec: TaskSpec) -> TaskSpec | None:
    """The task whose result includes ``spec``'s: a plan's mission (same fields)."""
    if spec.kind == "plan":
        return replace(spec, kind="mission")
    return None


def extract(spec: TaskSpec, source_result: dict[str, Any]) -> dict[str, Any]:
    """``spec``'s result out of the result of :func:`contained_in` (``spec``)."""
    return {"plan": source_result["plan"]}


def _collect(future, spec: TaskSpec, finished, failed) -> None:
    """Hand a finished future's result (concurrent.futures or Dask) on, or its error."""
    try:
        result, elapsed = future.result()
    except Exception as exc:  # a task's failure is reported, the sweep goes on
        failed(spec, exc)
    else:
        finished(spec, result, elapsed)


def _run_here(pending: Sequence[TaskSpec], loaded, finished, failed) -> None:
    for spec in pending:
        try:
            result, elapsed = execute(spec, loaded)
        except Exception as exc:  # a task's failure is reported, the sweep goes on
            failed(spec, exc)
            continue
        finished(spec, result, elapsed)


# --- local worker processes -------------------------------------------------------------

_LOADED: LoadedScenario | None = None  # the scenario, in a worker process
_READY = False  # the worker was initialised (its scenario may be None: a campaign)


def _init_worker(loaded: LoadedScenario | None, threads: int) -> None:
    global _LOADED, _READY
    _LOADED = loaded
    _READY = True
    # Ctrl-C reaches the whole process group; the parent stops the workers itself.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import numba

    # Workers share the cores: one numba thread each when there are as many workers.
    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))


def _execute_in_worker(spec: TaskSpec) -> tuple[dict[str, Any], float]:
    assert _READY, "worker not initialised"
    return execute(spec, _LOADED)


def _run_pool(pending: Sequence[TaskSpec], loaded, workers: int, finished, failed) -> None:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    n = min(workers, len(pending))
    threads = max(1, (os.cpu_count() or 1) // n)
    # spawn, not fork: the parent may hold numba/OpenMP threads, which fork does not copy.
    pool = ProcessPoolExecutor(
        max_workers=n,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_init_worker,
        initargs=(loaded, threads),
    )
    try:
        futures = {pool.submit(_execute_in_worker, spec): spec for spec in pending}
        remaining = set(futures)
        while remaining:
            done, remaining = wait(remaining, return_when=FIRST_COMPLETED)
            for fut in done:
                _collect(fut, futures[fut], finished, failed)
    except BaseException:
        _stop_pool(pool)
        raise
    pool.shutdown(wait=True)


def _stop_pool(pool) -> None:
    """Cancel what has not started and end the workers now (their tasks are discarded)."""
    # Python 3.11 has no public way to end a pool's workers; shutdown() drops the table.
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)


# --- Dask distributed -------------------------------------------------------------------


def _connect(address: str):
    """A Dask client of the scheduler at ``address``, or a one-line SchedulerError."""
    try:
        from distributed import Client
    except ImportError as exc:  # declared as a dependency; a broken install says so
        raise SchedulerError(
            f"--dask-scheduler: dask.distributed is not installed ({exc})"
        ) from None
    try:
        return Client(address, timeout="5s")
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise SchedulerError(
            f"--dask-scheduler: cannot connect to {address!r} ({type(exc).__name__}: {exc})"
        ) from None


def _run_dask(pending: Sequence[TaskSpec], loaded, client, finished, failed) -> None:
    from distributed import as_completed

    # The scenario goes to every worker once, not with each task.
    scene = None if loaded is None else client.scatter(loaded, broadcast=True)
    futures = {
        client.submit(execute, spec, scene, key=f"auvfleet-{spec.key}"): spec for spec in pending
    }
    try:
        for fut in as_completed(futures):
            _collect(fut, futures[fut], finished, failed)
    except BaseException:
        client.cancel(list(futures))
        raise
