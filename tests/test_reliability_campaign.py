"""The reliability campaign (issue 15, points 1, 4 and 6): random missions planned, flown and
judged through the reproduction's task store; no collision; every failure replayable; the
same bytes whatever the engine; a killed campaign resumes without recomputing.

The CI campaign is small and cheap: 2 AUVs per scene and IMOPSO at 20 particles × 10
iterations instead of the paper's 100 × 100 (the benchmark runs the paper's budget), so
some plans are infeasible and those missions are not flown, as ``auvfleet run`` does not
fly them; they are failures with a replay command like any other.
"""

from __future__ import annotations

import csv
import importlib.util
import json
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from auvfleet.cli import main as auvfleet_main
from auvfleet.environment.random_scenes import KINDS
from auvfleet.io.timings import deterministic_digest, without_timings
from auvfleet.reproduce.campaign import COLLISION_KINDS, campaign_specs, run_campaign

ROOT = Path(__file__).parents[1]
MISSIONS = 20
CHEAP = ["--auvs", "2", "--particles", "20", "--iterations", "10"]
SMALL = 3  # seamounts, islands, canyon: the first three missions of the CI campaign


def _driver():
    spec = importlib.util.spec_from_file_location(
        "reliability_campaign", ROOT / "benchmarks" / "reliability_campaign.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def _campaign(out: Path, missions: int, *extra: str) -> int:
    argv = ["--missions", str(missions), *CHEAP, "--out", str(out), *extra]
    return _driver().main(argv)


@pytest.fixture(scope="module")
def ci_campaign(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("campaign")
    assert _campaign(out, MISSIONS, "--workers", "2") == 0
    return out


@pytest.mark.slow
def test_ci_campaign_has_no_collision_and_every_failure_has_its_replay(ci_campaign):
    rows = _rows(ci_campaign / "campaign_runs.csv")
    assert len(rows) == MISSIONS
    assert [r["kind"] for r in rows] == [KINDS[i % 4] for i in range(MISSIONS)]
    assert [int(r["seed"]) for r in rows] == [i // 4 for i in range(MISSIONS)]
    assert sum(int(r["collisions"]) for r in rows) == 0
    for r in rows:
        assert sum(int(r[f"collisions_{k}"]) for k in COLLISION_KINDS) == int(r["collisions"])
        assert int(r["auvs"]) == 2
        # The campaign's scenes keep the current below half the cruise speed.
        assert float(r["current_ratio"]) <= 0.5
        assert int(r["moving_obstacles"]) >= 2
        if r["outcome"] == "ok":
            assert r["replay"] == "" and int(r["reached"]) == 2
            assert float(r["min_separation"]) >= float(r["d_safe"])
        else:
            assert r["replay"].startswith(f"auvfleet scenario random --seed {r['seed']} ")
            assert f"auvfleet run d/scenario.toml --seed {r['seed']} " in r["replay"]
        if r["flown"] == "true":
            assert r["result_json_sha256"] and r["trajectories_csv_sha256"]
    summary = {r["kind"]: r for r in _rows(ci_campaign / "campaign.csv")}
    assert list(summary) == [*KINDS, "all"]
    assert int(summary["all"]["missions"]) == MISSIONS
    assert int(summary["all"]["all_reached"]) == sum(r["outcome"] == "ok" for r in rows)
    assert int(summary["all"]["plan_feasible"]) >= MISSIONS // 2  # most plans fly
    md = (ci_campaign / "campaign.md").read_text()
    assert md.count("`auvfleet scenario random") == sum(r["outcome"] != "ok" for r in rows)


def _replay(command: str, where: Path) -> int:
    """Run a row's replay (``A && B``) in ``where`` through the CLI, in this process."""
    code = 0
    cwd = os.getcwd()
    os.chdir(where)
    try:
        for part in command.split(" && "):
            argv = shlex.split(part)
            assert argv[0] == "auvfleet"
            code = auvfleet_main(argv[1:])
            if part.startswith("auvfleet scenario"):
                assert code == 0
    finally:
        os.chdir(cwd)
    return code


@pytest.mark.slow
def test_a_replay_command_writes_the_campaigns_files_byte_for_byte(ci_campaign, tmp_path):
    rows = _rows(ci_campaign / "campaign_runs.csv")
    specs = campaign_specs(MISSIONS, auvs=2, particles=20, iterations=10)
    from auvfleet.reproduce.campaign import replay_command
    from auvfleet.reproduce.store import TaskStore

    store = TaskStore(ci_campaign / "tasks")
    flown = [i for i, r in enumerate(rows) if r["flown"] == "true"][:2]
    failed = [i for i, r in enumerate(rows) if r["outcome"] != "ok"][:1]
    for i in flown + failed:
        where = tmp_path / f"m{i}"
        where.mkdir()
        stored, _ = store.load(specs[i])
        code = _replay(replay_command(specs[i], stored.result), where)
        assert code == (0 if rows[i]["outcome"] == "ok" else 3)
        d = where / "d" / "run"
        assert deterministic_digest(d / "plan.json") == rows[i]["plan_json_sha256"]
        if rows[i]["flown"] == "true":
            assert deterministic_digest(d / "result.json") == rows[i]["result_json_sha256"]
            assert (
                deterministic_digest(d / "trajectories.csv") == rows[i]["trajectories_csv_sha256"]
            )


@pytest.mark.slow
def test_auvfleet_run_twice_gives_the_same_bytes_but_its_timings(ci_campaign, tmp_path):
    """Point 6 at the CLI: same scene and seed, the same plan.json, result.json (timing
    fields aside) and trajectories.csv."""
    rows = _rows(ci_campaign / "campaign_runs.csv")
    i = next(i for i, r in enumerate(rows) if r["kind"] == "islands" and r["flown"] == "true")
    scene, run = rows[i]["replay"] or "", ""
    if not scene:  # an ok row has no replay; make it as a failure's would be
        from auvfleet.reproduce.campaign import replay_command
        from auvfleet.reproduce.store import TaskStore

        spec = campaign_specs(MISSIONS, auvs=2, particles=20, iterations=10)[i]
        scene = replay_command(spec, TaskStore(ci_campaign / "tasks").load(spec)[0].result)
    scene, run = scene.split(" && ")
    assert _replay(scene, tmp_path) == 0
    outs = []
    for name in ("a", "b"):
        argv = shlex.split(run.replace("--out d/run", f"--out {name}"))
        cwd = os.getcwd()
        os.chdir(tmp_path)
        try:
            auvfleet_main(argv[1:])
        finally:
            os.chdir(cwd)
        outs.append(tmp_path / name)
    a, b = outs
    assert (a / "trajectories.csv").read_bytes() == (b / "trajectories.csv").read_bytes()
    for name in ("plan.json", "result.json"):
        da, db = (json.loads((x / name).read_text()) for x in (a, b))
        assert without_timings(da, name) == without_timings(db, name)
        # Only the timing fields differ in the text itself.
        ta = (a / name).read_text().splitlines()
        tb = (b / name).read_text().splitlines()
        differ = [x for x, y in zip(ta, tb, strict=True) if x != y]
        assert all(x.strip().startswith(('"elapsed_s"', '"wall_time"')) for x in differ)


@pytest.mark.slow
def test_one_and_two_workers_and_dask_give_the_same_bytes(ci_campaign, tmp_path):
    """Point 6 for the campaign's tasks: the first missions of the CI campaign (two
    workers) again on one worker and on a Dask LocalCluster: the same rows, file digests
    included."""
    distributed = pytest.importorskip("distributed")
    ref = (ci_campaign / "campaign_runs.csv").read_text().splitlines(keepends=True)
    assert _campaign(tmp_path / "one", SMALL, "--workers", "1") == 0
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        code = _campaign(tmp_path / "dask", SMALL, "--dask-scheduler", cluster.scheduler_address)
    assert code == 0
    for name in ("one", "dask"):
        got = (tmp_path / name / "campaign_runs.csv").read_text().splitlines(keepends=True)
        assert got == ref[: SMALL + 1], name
    # And the stored task results themselves, beyond what the table shows.
    for p in (tmp_path / "one" / "tasks").glob("*.json"):
        a = json.loads(p.read_text())
        b = json.loads((ci_campaign / "tasks" / p.name).read_text())
        assert a["result"] == b["result"] and a["checksum"] == b["checksum"]


def _snapshot(tasks: Path) -> dict[str, tuple[int, bytes]]:
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in tasks.glob("*.json")}


@pytest.mark.slow
def test_a_killed_campaign_resumes_without_recomputing(ci_campaign, tmp_path, capsys):
    """Point 4: SIGKILL to the whole campaign (driver and its worker processes) after its
    first stored mission; the rerun recomputes only what was not stored, rewrites no
    stored file and writes the same table as an uninterrupted campaign."""
    out = tmp_path / "killed"
    cmd = [sys.executable, str(ROOT / "benchmarks" / "reliability_campaign.py")]
    cmd += ["--missions", str(SMALL), *CHEAP, "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True
    )
    tasks = out / "tasks"
    end = time.monotonic() + 600
    while not (tasks.is_dir() and any(tasks.glob("*.json"))):
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() < end, "no mission finished in time"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # a killed machine: no handler runs anywhere
    proc.wait()
    before = _snapshot(tasks)
    assert 1 <= len(before) < SMALL
    capsys.readouterr()
    assert _campaign(out, SMALL, "--workers", "1") == 0
    printed = capsys.readouterr().out
    assert f"campaign: {SMALL - len(before)} missions computed, {len(before)} reused" in printed
    after = _snapshot(tasks)
    assert all(after[name] == before[name] for name in before)
    assert len(after) == SMALL
    ref = (ci_campaign / "campaign_runs.csv").read_text().splitlines(keepends=True)
    assert (out / "campaign_runs.csv").read_text().splitlines(keepends=True) == ref[: SMALL + 1]


@pytest.mark.slow
def test_corrupt_campaign_task_files_are_detected_and_redone(ci_campaign, tmp_path, capsys):
    out = tmp_path / "corrupt"
    (out / "tasks").mkdir(parents=True)
    specs = campaign_specs(SMALL, auvs=2, particles=20, iterations=10)
    from auvfleet.reproduce.store import TaskStore

    ref_store = TaskStore(ci_campaign / "tasks")
    for spec in specs:
        p = ref_store.path(spec)
        (out / "tasks" / p.name).write_bytes(p.read_bytes())
    files = [TaskStore(out / "tasks").path(s) for s in specs]
    text = files[1].read_text()
    files[1].write_text(text[: len(text) // 3])  # truncated
    files[2].write_bytes(os.urandom(200))  # garbage
    capsys.readouterr()
    assert _campaign(out, SMALL, "--workers", "1") == 0
    captured = capsys.readouterr()
    assert f"campaign: 2 missions computed, {SMALL - 2} reused" in captured.out
    assert captured.err.count("redone (corrupt task file)") == 2
    ref = (ci_campaign / "campaign_runs.csv").read_text().splitlines(keepends=True)
    assert (out / "campaign_runs.csv").read_text().splitlines(keepends=True) == ref[: SMALL + 1]


def test_campaign_specs_take_the_kinds_in_turn_and_name_their_scene():
    specs = campaign_specs(6, seed=10, auvs=3, particles=5)
    assert [dict(s.params)["scene_kind"] for s in specs] == [*KINDS, *KINDS[:2]]
    assert [s.seed for s in specs] == [10, 10, 10, 10, 11, 11]
    assert all(dict(s.params)["scene_max_current"] == 0.5 for s in specs)
    assert len({s.key for s in specs}) == 6
    # The first missions of a longer campaign are those of a shorter one.
    assert campaign_specs(3, seed=10, auvs=3, particles=5) == specs[:3]
    with pytest.raises(ValueError, match="missions"):
        campaign_specs(0)
    with pytest.raises(ValueError, match="kinds"):
        campaign_specs(2, kinds=["reef"])


def test_an_unwritable_campaign_folder_exits_2_with_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    code = _campaign(blocker / "out", 1)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and str(blocker) in err[0], err


@pytest.mark.slow  # a real scene, plan and perhaps mission: tens of seconds under load
def test_run_campaign_runs_a_campaign_task_in_process(tmp_path):
    """One real mission through run_campaign on this process (workers=1): the row holds
    the validator's verdict and what the seed determines."""
    (spec,) = campaign_specs(1, kinds=["canyon"], auvs=2, particles=8, iterations=3)
    outcome = run_campaign([spec], tmp_path, workers=1)
    assert not outcome.sweep.failed
    (row,) = outcome.rows
    assert row["kind"] == "canyon" and row["seed"] == 0
    assert row["outcome"] in ("ok", "unreached", "collision", "infeasible_plan")
    assert row["flown"] == row["plan_feasible"]
    if row["flown"]:
        assert row["collisions"] == 0
    again = run_campaign([spec], tmp_path, workers=1)
    assert again.sweep.reused == 1 and again.sweep.computed == 0
    assert again.rows == outcome.rows
