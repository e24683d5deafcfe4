"""auvfleet reproduce: every experiment through the CLI on a small scene, resumption after
a kill, corrupt task files, and byte-identical CSV whatever the engine and worker count."""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from auvfleet.cli import main
from auvfleet.reproduce.stats import median_index, paired_wilcoxon
from auvfleet.reproduce.store import TaskStore
from auvfleet.reproduce.tasks import TaskSpec

SEEDS = 2
BUDGET = ["--particles", "12", "--iterations", "6"]
EXPERIMENTS = ("init", "ablation", "sensitivity", "comparison", "dynamic")
# The comparison's planning runs per seed: six planners as published, and the five
# baselines again from IMOPSO's channel-seeded start.
COMPARISON_TASKS = (6 + 5) * SEEDS
ALGORITHMS = ["ga", "boa", "gwo", "woa", "pso", "imopso"]


def _cli(capsys, *args) -> tuple[int, str, str]:
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def _read(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory, small_scenario_text) -> Path:
    path = tmp_path_factory.mktemp("scenario") / "small.toml"
    path.write_text(small_scenario_text)
    return path


# The four planning experiments take seconds at this budget; the dynamic one flies a
# mission per algorithm and seed (DWA steps), and `all` with figures flies the median
# ones again for their figures: tens of seconds on two quiet cores, minutes under load,
# so the tests that need the missions or the report of `all` are marked slow.
PLANNING_EXPERIMENTS = EXPERIMENTS[:-1]


@pytest.fixture(scope="module")
def swept(tmp_path_factory, scenario_file) -> Path:
    """The planning experiments, each on its own (one worker, no figures), in one folder:
    the reference tables and tasks of the tests below that need no mission."""
    out = tmp_path_factory.mktemp("swept")
    for name in PLANNING_EXPERIMENTS:
        assert _reproduce_alone(name, scenario_file, out) == 0, name
    return out


def _reproduce_alone(name: str, scenario_file, out: Path) -> int:
    """``auvfleet reproduce NAME`` on one worker without figures, into ``out``."""
    argv = ["reproduce", name, str(scenario_file), "--seeds", str(SEEDS), *BUDGET]
    return main([*argv, "--workers", "1", "--no-figures", "--out", str(out)])


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory, scenario_file, swept):
    """Each experiment on its own (one worker, no figures: the planning ones are those of
    ``swept``, copied), then `all` in the same folder, which must find every task stored
    and only draw the figures (two workers) and write the report."""
    out = tmp_path_factory.mktemp("reproduction")
    shutil.copytree(swept, out, dirs_exist_ok=True)
    logs = {}
    for name in EXPERIMENTS:
        if name not in PLANNING_EXPERIMENTS:
            assert _reproduce_alone(name, scenario_file, out) == 0, name
        logs[name] = sorted(p.name for p in out.glob("*.csv"))
    code = main(
        [
            "reproduce",
            "all",
            str(scenario_file),
            "--seeds",
            str(SEEDS),
            *BUDGET,
            "--workers",
            "2",  # the figures are drawn by two worker processes
            "--out",
            str(out),
        ]
    )
    return out, code, logs


@pytest.mark.slow
def test_all_reuses_every_stored_task_and_writes_the_report(reproduced, scenario_file):
    out, code, _ = reproduced
    assert code == 0
    for name in ("report.html", "report.md"):
        assert (out / name).stat().st_size > 0
    md = (out / "report.md").read_text()
    # The per-experiment runs computed everything; `all` recomputed nothing.
    assert "(0 computed now" in md
    assert f"Command: `auvfleet reproduce all {scenario_file}" in md  # as given, not pytest's
    for title in ("Initial swarm", "Dynamic parameters", "Parameter sensitivity", "Six global"):
        assert title in md
    # Readable without the paper: each experiment says what it asks and what it found.
    assert md.count("**What it asks.**") == len(EXPERIMENTS)
    assert md.count("**What it found.**") == len(EXPERIMENTS)


@pytest.mark.slow
def test_report_html_is_self_contained_with_every_figure(reproduced):
    out, _, _ = reproduced
    page = (out / "report.html").read_text()
    md = (out / "report.md").read_text()
    figures = [line for line in md.splitlines() if line.startswith("![")]
    assert len(figures) >= 3 + 2 + 1 + 13 + 13  # init, ablation, sensitivity, comparison, dynamic
    assert page.count("src='data:image/png;base64,") == len(figures)
    assert "src='figures/" not in page and "<link" not in page
    for line in figures:
        file = line.rsplit("(", 1)[1].rstrip(")")
        assert (out / file).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow  # the numbers of two experiments in the report of `all`
def test_tables_sit_beside_the_papers_numbers(reproduced):
    out, _, _ = reproduced
    md = (out / "report.md").read_text()
    assert "(463.8)" in md  # IMOPSO's path length in the paper's Table 3
    assert "(541.1)" in md  # Table 2, c1 = 2
    rows = {r["algorithm"]: r for r in _read(out / "comparison.csv")}
    assert float(rows["imopso"]["paper_total_fitness"]) == 387020.33
    assert rows["woa"]["paper_total_fitness"] == "nan"  # not in the paper


def test_the_equal_start_table_has_every_baseline_from_imopsos_swarm(swept):
    out = swept  # its report.md is the comparison's, the last experiment run there
    published = {r["algorithm"]: r for r in _read(out / "comparison.csv")}
    equal = {r["algorithm"]: r for r in _read(out / "comparison_equal_start.csv")}
    assert list(_read(out / "comparison.csv")[0]) == list(
        _read(out / "comparison_equal_start.csv")[0]
    )
    assert set(equal) == set(published)
    # IMOPSO's own start is the channel-seeded one: the same runs in both tables.
    assert equal["imopso"] == published["imopso"]
    # The baselines' runs differ from their published-start runs (another start).
    assert any(equal[a]["total_fitness_mean"] != published[a]["total_fitness_mean"] for a in equal)
    tasks = [json.loads(p.read_text()) for p in (out / "tasks").glob("plan-*.json")]
    seeded = {
        t["spec"]["algorithm"]
        for t in tasks
        if dict(t["spec"]["params"]).get("seeding") == "channels"
    }
    assert seeded == {"ga", "boa", "gwo", "woa", "pso"}
    assert "same start" in (out / "report.md").read_text("utf-8")


def test_comparison_table_summarises_its_runs(swept):
    out = swept
    runs = _read(out / "comparison_runs.csv")
    table = {r["algorithm"]: r for r in _read(out / "comparison.csv")}
    assert list(table) == ALGORITHMS
    by = {a: [r for r in runs if r["algorithm"] == a] for a in ALGORITHMS}
    ref = [float(r["total_fitness"]) for r in by["imopso"]]
    for a in ALGORITHMS:
        assert [int(r["seed"]) for r in by[a]] == list(range(SEEDS))
        for k in ("path_length", "energy", "smoothness", "threat_penalty", "total_fitness"):
            v = np.array([float(r[k]) for r in by[a]])
            assert float(table[a][f"{k}_mean"]) == pytest.approx(v.mean(), rel=1e-12)
            assert float(table[a][f"{k}_std"]) == pytest.approx(v.std(ddof=1), rel=1e-12)
        feasible = np.mean([r["feasible"] == "true" for r in by[a]])
        assert float(table[a]["feasible_share"]) == feasible
        if a != "imopso":
            j = [float(r["total_fitness"]) for r in by[a]]
            p = table[a]["p_wilcoxon_total_fitness_vs_imopso"]
            assert float(p) == pytest.approx(stats.wilcoxon(j, ref).pvalue)


def test_sensitivity_holds_each_coefficient_at_the_papers_values(swept):
    out = swept
    rows = _read(out / "sensitivity.csv")
    assert [(r["parameter"], float(r["value"])) for r in rows] == [
        ("c1", 1.0), ("c1", 2.0), ("c1", 3.0),
        ("levy_alpha", 0.01), ("levy_alpha", 0.1), ("levy_alpha", 1.0),
        ("w", 0.4), ("w", 0.6), ("w", 0.8),
    ]  # fmt: skip
    runs = _read(out / "sensitivity_runs.csv")
    assert len(runs) == 9 * SEEDS
    assert all(0 <= int(r["stop_iteration"]) <= 6 for r in runs)  # within T_max = 6
    # Different constants give different searches (the override reaches the optimizer).
    c1 = {r["value"]: r["path_length"] for r in runs if r["parameter"] == "c1" and r["seed"] == "0"}
    assert len(set(c1.values())) == 3


def test_convergence_bands_are_best_so_far(swept):
    out = swept
    for name, key in (("ablation_curves", "variant"), ("comparison_curves", "algorithm")):
        rows = _read(out / f"{name}.csv")
        for label in {r[key] for r in rows}:
            med = [float(r["median_best"]) for r in rows if r[key] == label]
            lo = [float(r["q25_best"]) for r in rows if r[key] == label]
            hi = [float(r["q75_best"]) for r in rows if r[key] == label]
            assert len(med) == 7  # iterations 0…6
            assert np.all(np.diff(med) <= 1e-9 * np.abs(med[:-1]))
            assert np.all(np.array(lo) <= np.array(med)) and np.all(np.array(med) <= hi)


@pytest.mark.slow
def test_tables_are_made_without_matplotlib(swept, scenario_file, tmp_path):
    """The tables are apart from the drawing: on the stored tasks, ``--no-figures`` makes
    every planning experiment's tables and report with matplotlib unimportable, and the
    same CSV byte for byte."""
    out = tmp_path / "out"
    shutil.copytree(swept / "tasks", out / "tasks")
    options = ["--seeds", str(SEEDS), *BUDGET, "--workers", "1", "--no-figures", "--out", str(out)]
    argv = [["reproduce", name, str(scenario_file), *options] for name in PLANNING_EXPERIMENTS]
    script = (
        "import sys\n"
        "sys.modules['matplotlib'] = None  # any import of it raises ImportError\n"
        "from auvfleet.cli import main\n"
        f"sys.exit(max(main(a) for a in {argv!r}))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    assert "(0 computed now" in (out / "report.md").read_text("utf-8")
    csvs = sorted(p.name for p in swept.glob("*.csv"))
    assert csvs == sorted(p.name for p in out.glob("*.csv"))
    for name in csvs:
        assert (out / name).read_bytes() == (swept / name).read_bytes(), name


@pytest.mark.slow
def test_dynamic_missions_never_count_a_collision_as_success(reproduced):
    out, _, _ = reproduced
    runs = _read(out / "dynamic_runs.csv")
    assert len(runs) == len(ALGORITHMS) * SEEDS
    for r in runs:
        if r["success"] == "true":
            assert int(r["collisions"]) == 0 and r["reached"] == r["fleet"]
    table = {r["algorithm"]: r for r in _read(out / "dynamic.csv")}
    for a in ALGORITHMS:
        mine = [r for r in runs if r["algorithm"] == a]
        assert int(table[a]["collisions_total"]) == sum(int(r["collisions"]) for r in mine)
        assert float(table[a]["success_share"]) == np.mean([r["success"] == "true" for r in mine])


def test_init_measures_are_those_of_imopsos_own_initial_swarms(swept, scenario_file):
    from auvfleet.environment.build import build_environment
    from auvfleet.planning.init_quality import METHODS, initial_populations, quality_measures
    from auvfleet.planning.problem import problem_from_scenario
    from auvfleet.scenario import load_scenario

    out = swept
    rows = {r["method"]: r for r in _read(out / "init.csv")}
    assert list(rows) == list(METHODS)
    runs = [r for r in _read(out / "init_runs.csv") if r["seed"] == "1"]
    scenario = load_scenario(scenario_file).scenario
    problem = problem_from_scenario(scenario, build_environment(scenario))
    # IMOPSO's own initialisation parameters (k_boundary 40, not init-quality's default).
    pops = initial_populations(
        problem, 12, np.random.default_rng(1), pre_iterations=50, n_base=2, k_boundary=40.0
    )
    for r in runs:
        expected = quality_measures(pops[r["method"]], problem.lower, problem.upper, n_auvs=2)
        for key in ("cd_xy", "near_bound_coords", "nn_cv"):
            assert float(r[key]) == expected[key], (r["method"], key)
    # Each table cell is the mean of its per-seed values.
    for m in METHODS:
        v = [float(r["cd_xy"]) for r in _read(out / "init_runs.csv") if r["method"] == m]
        assert float(rows[m]["cd_xy_mean"]) == pytest.approx(np.mean(v), rel=1e-12)


# --- engines and worker counts ----------------------------------------------------------


def _comparison(out: Path, scenario_file: Path, *extra: str) -> int:
    return main(
        [
            "reproduce",
            "comparison",
            str(scenario_file),
            "--seeds",
            str(SEEDS),
            *BUDGET,
            "--no-figures",
            "--out",
            str(out),
            *extra,
        ]
    )


CSVS = (
    "comparison.csv",
    "comparison_equal_start.csv",
    "comparison_runs.csv",
    "comparison_curves.csv",
    "comparison_vs_pso.csv",
)


@pytest.mark.slow
def test_two_workers_give_byte_identical_csv(swept, scenario_file, tmp_path):
    out = swept
    assert _comparison(tmp_path, scenario_file, "--workers", "2") == 0
    for name in CSVS:
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name


@pytest.mark.slow
def test_dask_local_cluster_gives_byte_identical_csv(swept, scenario_file, tmp_path):
    distributed = pytest.importorskip("distributed")
    out = swept
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        code = _comparison(tmp_path, scenario_file, "--dask-scheduler", cluster.scheduler_address)
    assert code == 0
    for name in CSVS:
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name


# --- interruption and corrupt files -----------------------------------------------------


def _start(scenario_file: Path, out: Path, workers: int) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "auvfleet", "reproduce", "comparison", str(scenario_file)]
    cmd += ["--seeds", str(SEEDS), *BUDGET, "--workers", str(workers), "--no-figures"]
    return subprocess.Popen(
        [*cmd, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _wait_for_tasks(proc: subprocess.Popen, tasks: Path, n: int, timeout: float = 120) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if tasks.is_dir() and len(list(tasks.glob("*.json"))) >= n:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.01)
    proc.kill()
    pytest.fail("no task finished in time")


def _snapshot(tasks: Path) -> dict[str, tuple[int, bytes]]:
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in tasks.glob("*.json")}


@pytest.mark.slow
def test_killed_sweep_resumes_without_recomputing(swept, scenario_file, tmp_path, capsys):
    ref = swept
    tasks = tmp_path / "tasks"
    proc = _start(scenario_file, tmp_path, workers=1)
    _wait_for_tasks(proc, tasks, 2)
    proc.kill()  # SIGKILL: no handler runs, only atomic writes protect the files
    proc.wait()
    before = _snapshot(tasks)
    assert 2 <= len(before) < COMPARISON_TASKS
    code, out, _ = _cli(
        capsys,
        "reproduce", "comparison", str(scenario_file), "--seeds", str(SEEDS), *BUDGET,
        "--workers", "1", "--no-figures", "--out", str(tmp_path),
    )  # fmt: skip
    assert code == 0
    assert f"{COMPARISON_TASKS - len(before)} tasks computed, {len(before)} reused" in out
    after = _snapshot(tasks)
    assert all(after[name] == before[name] for name in before)  # untouched, not rewritten
    assert len(after) == COMPARISON_TASKS
    for name in CSVS:
        assert (tmp_path / name).read_bytes() == (ref / name).read_bytes(), name


@pytest.mark.slow
def test_sigterm_stops_the_worker_pool_and_the_sweep_resumes(scenario_file, tmp_path, capsys):
    tasks = tmp_path / "tasks"
    proc = _start(scenario_file, tmp_path, workers=2)
    _wait_for_tasks(proc, tasks, 1)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "run the same command again to resume" in err
    stored = len(list(tasks.glob("*.json")))
    code, out, _ = _cli(
        capsys,
        "reproduce", "comparison", str(scenario_file), "--seeds", str(SEEDS), *BUDGET,
        "--workers", "1", "--no-figures", "--out", str(tmp_path),
    )  # fmt: skip
    assert code == 0 and f"{stored} reused" in out


def test_corrupt_and_partial_task_files_are_redone(swept, scenario_file, tmp_path, capsys):
    ref = swept
    shutil.copytree(ref / "tasks", tmp_path / "tasks")
    files = sorted((tmp_path / "tasks").glob("plan-g*.json"))  # GA and GWO runs
    text = files[0].read_text()
    files[0].write_text(text[: len(text) // 2])  # partial
    files[1].write_bytes(b"\x00" * 64)  # garbage
    doc = files[2].read_text()
    assert '"total_fitness": ' in doc
    files[2].write_text(doc.replace('"total_fitness": ', '"total_fitness": 1', 1))  # bit rot
    (tmp_path / "tasks" / f".{files[3].name}.tmp-999").write_text("{")  # a stray temporary
    code, out, err = _cli(
        capsys,
        "reproduce", "comparison", str(scenario_file), "--seeds", str(SEEDS), *BUDGET,
        "--workers", "1", "--no-figures", "--out", str(tmp_path),
    )  # fmt: skip
    assert code == 0
    assert "3 tasks computed" in out
    assert err.count("redone (corrupt task file)") == 3
    for name in CSVS:
        assert (tmp_path / name).read_bytes() == (ref / name).read_bytes(), name


def test_task_store_rejects_a_file_of_another_spec(tmp_path):
    store = TaskStore(tmp_path)
    a = TaskSpec.make("plan", "pso", 0, {"iterations": 5}, "abc")
    b = TaskSpec.make("plan", "pso", 1, {"iterations": 5}, "abc")
    store.save(a, {"x": 1.5}, 0.1)
    assert store.load(a)[0].result == {"x": 1.5}
    os.replace(store.path(a), store.path(b))
    stored, why = store.load(b)
    assert stored is None and "another task" in why
    assert store.load(a) == (None, None)  # missing: nothing to report


# --- bad input ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "needle"),
    [(["reproduce", "nope"], "invalid choice"), (["reproduce", "init", "--seeds", "0"], "--seeds")],
)
def test_bad_arguments_exit_2(args, needle, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main([*args, "--out", str(tmp_path)])
    assert exc.value.code == 2
    assert needle in capsys.readouterr().err


def test_unknown_scenario_exits_2(tmp_path, capsys):
    code, _, err = _cli(capsys, "reproduce", "init", "no-such.toml", "--out", str(tmp_path))
    assert code == 2 and "no-such.toml" in err
    assert not (tmp_path / "tasks").exists()


@pytest.mark.slow
def test_unreachable_dask_scheduler_is_a_one_line_error(scenario_file, tmp_path, capsys):
    code, _, err = _cli(
        capsys,
        "reproduce", "init", str(scenario_file), "--seeds", "1", "--out", str(tmp_path),
        "--dask-scheduler", "tcp://127.0.0.1:9",
    )  # fmt: skip
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("--dask-scheduler: cannot connect")


# --- statistics --------------------------------------------------------------------------


def test_paired_wilcoxon_matches_scipy_and_is_nan_for_identical_runs():
    rng = np.random.default_rng(3)
    x, y = rng.normal(size=12), rng.normal(size=12)
    assert paired_wilcoxon(x, y) == pytest.approx(stats.wilcoxon(x, y).pvalue)
    assert np.isnan(paired_wilcoxon(x, x))


def test_median_run_is_the_lower_median_with_seed_ties():
    assert median_index([5.0, 1.0, 3.0, 9.0], [0, 1, 2, 3]) == 2  # values 1,3,5,9 → 3
    assert median_index([2.0, 2.0, 2.0], [7, 3, 5]) == 2  # seeds 3,5,7 → 5


def test_a_failing_task_is_reported_not_stored_and_run_again(
    scenario_file, tmp_path, capsys, monkeypatch
):
    import auvfleet.reproduce.engine as engine

    real = engine.execute

    def flaky(spec, loaded):
        if spec.seed == 1:
            raise RuntimeError("disk on fire")
        return real(spec, loaded)

    args = ["reproduce", "init", str(scenario_file), "--seeds", "3", "--workers", "1"]
    args += ["--no-figures", "--out", str(tmp_path)]
    monkeypatch.setattr(engine, "execute", flaky)
    code, _, err = _cli(capsys, *args)
    monkeypatch.undo()
    assert code == 3
    lines = err.strip().splitlines()
    assert lines[-1].startswith("reproduce: 1 of 3 tasks failed: init imopso seed 1: ")
    assert "RuntimeError: disk on fire" in lines[-1]
    assert len(list((tmp_path / "tasks").glob("*.json"))) == 2
    assert not (tmp_path / "init.csv").exists()  # no table from a partial sweep
    code, out, _ = _cli(capsys, *args)
    assert code == 0 and "1 tasks computed, 2 reused" in out


def test_reproduce_raises_naming_the_failed_tasks_instead_of_an_empty_outcome(
    scenario_file, tmp_path, monkeypatch
):
    import auvfleet.reproduce.engine as engine
    from auvfleet.reproduce.run import ReproductionFailed, reproduce
    from auvfleet.scenario.load import load_scenario

    def broken(spec, loaded):
        raise OSError(f"no space left for seed {spec.seed}")

    monkeypatch.setattr(engine, "execute", broken)
    loaded = load_scenario(str(scenario_file))
    with pytest.raises(ReproductionFailed) as info:
        reproduce("init", loaded, tmp_path, seeds=range(5), workers=1, figures=False)
    exc = info.value
    assert [spec.seed for spec, _ in exc.failed] == [0, 1, 2, 3, 4]
    text = str(exc)
    assert "\n" not in text
    assert text.startswith("5 of 5 tasks failed: init imopso seed 0: OSError: no space left")
    assert text.endswith("; and 2 more")  # three named, the rest counted


@pytest.mark.slow  # spawns two worker processes that import auvfleet (~5 s)
def test_a_script_without_a_main_guard_gets_an_error_that_says_so(scenario_file, tmp_path):
    """The README's snippet pasted into a script without ``if __name__ == "__main__":``:
    the spawned workers re-run the script and the pool breaks. reproduce() must raise,
    saying why, not return an empty outcome."""
    script = tmp_path / "unguarded.py"
    script.write_text(
        "from pathlib import Path\n"
        "from auvfleet.scenario import load_scenario\n"
        "from auvfleet.reproduce.run import reproduce\n"
        f"loaded = load_scenario({str(scenario_file)!r})\n"
        f"outcome = reproduce('init', loaded, Path({str(tmp_path / 'out')!r}), "
        "seeds=range(2), workers=2, figures=False)\n"
        "print('returned', len(outcome.sections))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    proc = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, env=env, timeout=300
    )
    assert proc.returncode == 1 and "returned" not in proc.stdout
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("auvfleet.reproduce.run.ReproductionFailed: 2 of 2 tasks failed")
    assert 'if __name__ == "__main__":' in last


@pytest.mark.slow
def test_plans_taken_from_stored_missions_equal_planned_ones(
    reproduced, scenario_file, tmp_path, capsys
):
    """`all` takes the comparison's plans from the dynamic experiment's missions: those
    must be the very plans the comparison computes on its own."""
    ref, _, _ = reproduced
    (tmp_path / "tasks").mkdir()
    for path in (ref / "tasks").glob("mission-*.json"):
        shutil.copy(path, tmp_path / "tasks" / path.name)
    code, out, _ = _cli(
        capsys,
        "reproduce", "comparison", str(scenario_file), "--seeds", str(SEEDS), *BUDGET,
        "--workers", "1", "--no-figures", "--out", str(tmp_path),
    )  # fmt: skip
    assert code == 0 and f"{COMPARISON_TASKS} tasks computed" in out
    assert len(list((tmp_path / "tasks").glob("plan-*.json"))) == COMPARISON_TASKS
    for name in CSVS:
        assert (tmp_path / name).read_bytes() == (ref / name).read_bytes(), name
