"""Faults survived by ``auvfleet reproduce`` (issue 15, point 4): a sweep killed with its
worker processes, a Dask worker killed mid-task, a full disk, an unwritable folder.

Each time: nothing stored is recomputed, nothing is lost, the final CSVs are byte-identical
to an uninterrupted run's, and a write that fails leaves no half-written file and ends with
exit 2 and a one-line message. (The single-process SIGKILL, SIGTERM and corrupt-file cases
are in test_reproduce.py; the campaign's in test_reliability_campaign.py.)
"""

from __future__ import annotations

import errno
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from auvfleet.cli import main
from auvfleet.reproduce.store import TaskStore

SEEDS = 2
BUDGET = ["--particles", "12", "--iterations", "6"]
COMPARISON_TASKS = (6 + 5) * SEEDS
COMPARISON_CSVS = (
    "comparison.csv",
    "comparison_equal_start.csv",
    "comparison_runs.csv",
    "comparison_curves.csv",
    "comparison_vs_pso.csv",
)
INIT_SEEDS = 3
INIT_CSVS = ("init.csv", "init_runs.csv")


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory, small_scenario_text) -> Path:
    path = tmp_path_factory.mktemp("scenario") / "small.toml"
    path.write_text(small_scenario_text)
    return path


def _argv(experiment: str, scenario_file: Path, out: Path, *extra: str) -> list[str]:
    seeds = SEEDS if experiment == "comparison" else INIT_SEEDS
    return [
        "reproduce", experiment, str(scenario_file), "--seeds", str(seeds), *BUDGET,
        "--no-figures", "--out", str(out), *extra,
    ]  # fmt: skip


@pytest.fixture(scope="module")
def comparison_ref(tmp_path_factory, scenario_file) -> Path:
    """An uninterrupted comparison sweep on one worker: the reference bytes."""
    out = tmp_path_factory.mktemp("comparison-ref")
    assert main(_argv("comparison", scenario_file, out, "--workers", "1")) == 0
    return out


@pytest.fixture(scope="module")
def init_ref(tmp_path_factory, scenario_file) -> Path:
    out = tmp_path_factory.mktemp("init-ref")
    assert main(_argv("init", scenario_file, out, "--workers", "1")) == 0
    return out


def _snapshot(tasks: Path) -> dict[str, tuple[int, bytes]]:
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in tasks.glob("*.json")}


def _same_csvs(a: Path, b: Path, names) -> None:
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def _no_partial_files(out: Path, *, killed: bool = False) -> None:
    """No temporary left anywhere under ``out``, and every task file whole.

    ``killed``: the writer was SIGKILLed, so a temporary it had not yet renamed may be
    left (no process is there to remove it); it must not pass for a task file, which
    the whole-file check below and the resume's counts show."""
    if not killed:
        assert not [p for p in out.rglob("*") if ".tmp-" in p.name]
    else:
        assert all(p.name.startswith(".") for p in out.rglob("*") if ".tmp-" in p.name)
    tasks = out / "tasks"
    if tasks.is_dir():
        for p in tasks.glob("*.json"):
            doc = p.read_text()
            assert doc.endswith("}\n"), p.name  # written whole
    for p in out.glob("*.csv"):
        assert p.read_text().endswith("\n"), p.name


# --- killed --------------------------------------------------------------------------


@pytest.mark.slow
def test_a_sweep_killed_with_its_workers_resumes_without_recomputing(
    comparison_ref, scenario_file, tmp_path, capsys
):
    """SIGKILL to the sweep's whole process group (the parent and its two spawned
    workers, as a machine that dies), after some tasks were stored."""
    cmd = [sys.executable, "-m", "auvfleet", *_argv("comparison", scenario_file, tmp_path)]
    proc = subprocess.Popen(
        [*cmd, "--workers", "2"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    tasks = tmp_path / "tasks"
    end = time.monotonic() + 300
    while not (tasks.is_dir() and len(list(tasks.glob("*.json"))) >= 3):
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() < end, "no task finished in time"
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = _snapshot(tasks)
    assert 3 <= len(before) < COMPARISON_TASKS
    _no_partial_files(tmp_path, killed=True)  # a temporary the kill left is ignored
    capsys.readouterr()
    assert main(_argv("comparison", scenario_file, tmp_path, "--workers", "2")) == 0
    out = capsys.readouterr().out
    assert f"{COMPARISON_TASKS - len(before)} tasks computed, {len(before)} reused" in out
    after = _snapshot(tasks)
    assert all(after[name] == before[name] for name in before)  # not rewritten
    assert len(after) == COMPARISON_TASKS
    _same_csvs(tmp_path, comparison_ref, COMPARISON_CSVS)


@pytest.mark.slow
def test_a_dask_worker_killed_mid_task_and_the_sweep_completes(
    comparison_ref, scenario_file, tmp_path
):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        address = cluster.scheduler_address
        cmd = [sys.executable, "-m", "auvfleet", *_argv("comparison", scenario_file, tmp_path)]
        proc = subprocess.Popen(
            [*cmd, "--dask-scheduler", address],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        # Wait until a worker is running one of the sweep's tasks, then kill that worker.
        killed = None
        end = time.monotonic() + 300
        while killed is None:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < end, "no task reached a worker in time"
            busy = {
                w: keys
                for w, keys in client.processing().items()
                if any(str(k).startswith("auvfleet-") for k in keys)
            }
            if busy:
                pids = client.run(os.getpid)
                victim = sorted(busy)[0]
                os.kill(pids[victim], signal.SIGKILL)
                killed = victim
            else:
                time.sleep(0.02)
        out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    # A failed task raises (ReproductionFailed, exit 3): a finished sweep names none.
    assert f"{COMPARISON_TASKS} tasks computed, 0 reused;" in out
    assert len(list((tmp_path / "tasks").glob("*.json"))) == COMPARISON_TASKS
    _same_csvs(tmp_path, comparison_ref, COMPARISON_CSVS)


# --- a full disk, an unwritable folder ----------------------------------------------


def _disk_fills(monkeypatch, *, after: int, where: str) -> list[str]:
    """Make the temporary file of the (after+1)-th atomic write whose target name matches
    ``where`` fail half-way with ENOSPC, as a disk that fills up would; returns the list
    of targets written before."""
    written: list[str] = []
    real = pathlib.Path.write_text

    def write_text(self, data, *args, **kwargs):
        if ".tmp-" in self.name and where in self.name:
            if len(written) >= after:
                real(self, data[: len(data) // 2], *args, **kwargs)
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self))
            written.append(self.name)
        return real(self, data, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "write_text", write_text)
    return written


def test_a_full_disk_while_storing_tasks_exits_2_and_loses_nothing(
    init_ref, scenario_file, tmp_path, monkeypatch, capsys
):
    written = _disk_fills(monkeypatch, after=1, where="init-")
    code = main(_argv("init", scenario_file, tmp_path, "--workers", "1"))
    err = capsys.readouterr().err
    assert code == 2
    assert "Traceback" not in err
    problem = [line for line in err.splitlines() if not line.startswith("tasks:")]
    assert len(problem) == 1 and "No space left on device" in problem[0], err
    assert "tasks" in problem[0]  # names the file it could not write
    assert len(written) == 1
    _no_partial_files(tmp_path)
    stored = list((tmp_path / "tasks").glob("*.json"))
    assert len(stored) == 1
    assert not list(tmp_path.glob("*.csv"))
    # The disk has room again: the sweep resumes from the stored task.
    monkeypatch.undo()
    code = main(_argv("init", scenario_file, tmp_path, "--workers", "1"))
    out = capsys.readouterr().out
    assert code == 0
    assert f"{INIT_SEEDS - 1} tasks computed, 1 reused" in out
    _same_csvs(tmp_path, init_ref, INIT_CSVS)


def test_a_full_disk_while_writing_a_table_keeps_the_old_one_whole(
    init_ref, scenario_file, tmp_path, monkeypatch, capsys
):
    shutil.copytree(init_ref / "tasks", tmp_path / "tasks")
    (tmp_path / "init_runs.csv").write_text("an,older,table\n")
    _disk_fills(monkeypatch, after=0, where="init_runs.csv")
    code = main(_argv("init", scenario_file, tmp_path, "--workers", "1"))
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith("cannot write ")
    assert (tmp_path / "init_runs.csv").read_text() == "an,older,table\n"  # untouched
    _no_partial_files(tmp_path)
    monkeypatch.undo()
    assert main(_argv("init", scenario_file, tmp_path, "--workers", "1")) == 0
    _same_csvs(tmp_path, init_ref, INIT_CSVS)


def test_an_unwritable_task_folder_exits_2_with_one_line(scenario_file, tmp_path, capsys):
    # Run as root, chmod would not stop the writes: a file where the folder must be does.
    (tmp_path / "tasks").write_text("in the way\n")
    code = main(_argv("init", scenario_file, tmp_path, "--workers", "1"))
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    problem = [line for line in err.splitlines() if not line.startswith("tasks:")]
    assert problem == [f"cannot write {tmp_path / 'tasks'}: not a directory"]
    assert (tmp_path / "tasks").read_text() == "in the way\n"
    assert not list(tmp_path.glob("*.csv"))


def test_an_output_folder_under_a_file_exits_2(scenario_file, tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    code = main(_argv("init", scenario_file, tmp_path / "file" / "out", "--workers", "1"))
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("--out: cannot create"), err


def test_task_store_save_leaves_no_file_when_the_disk_is_full(tmp_path, monkeypatch):
    from auvfleet.reproduce.tasks import TaskSpec

    store = TaskStore(tmp_path / "tasks")
    spec = TaskSpec.make("plan", "pso", 0, {"iterations": 5}, "abc")
    _disk_fills(monkeypatch, after=0, where="plan-")
    with pytest.raises(OSError) as exc:
        store.save(spec, {"x": 1.5}, 0.1)
    assert exc.value.errno == errno.ENOSPC
    assert list((tmp_path / "tasks").iterdir()) == []
    assert store.load(spec) == (None, None)
