"""The command line: through its real entry point (a subprocess running ``auvfleet``) for a
few end-to-end runs, and in this process through ``auvfleet.cli.main`` (the ``cli``
fixture of conftest.py) for the rest, bad arguments above all, so that the inner loop
does not pay a new interpreter's imports and numba cache loads per case."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest


def auvfleet(*args, cwd=None) -> subprocess.CompletedProcess:
    """Run the installed console script if there is one, else ``python -m auvfleet``."""
    exe = shutil.which("auvfleet")
    cmd = [exe, *args] if exe else [sys.executable, "-m", "auvfleet", *args]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, timeout=300)


def test_scenario_default_prints_toml():
    res = auvfleet("scenario", "default")
    assert res.returncode == 0
    assert res.stdout.startswith("# auvfleet — the default scenario")
    assert 'name = "default"' in res.stdout


def test_validate_bad_file_exit_2_no_traceback(tmp_path, cli):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[domain]\nx = [0.0, 1.0\n', encoding="utf-8")
    res = cli("scenario", "validate", str(bad))
    assert res.returncode == 2
    assert res.stderr.strip() == "toml: syntax error at line 3 (end of file): Unclosed array"
    assert "Traceback" not in res.stderr
    missing = cli("scenario", "validate", str(tmp_path / "nowhere.toml"))
    assert missing.returncode == 2 and missing.stderr.startswith("FILE: no such file")


def test_unknown_command_exit_2(cli):
    res = cli("scenario", "frobnicate")
    assert res.returncode == 2
    assert "Traceback" not in res.stderr


def test_env_writes_figures_and_exports(tmp_path, small_scenario_text, cli):
    scen = tmp_path / "small.toml"
    scen.write_text(small_scenario_text, encoding="utf-8")
    out = tmp_path / "out"
    res = cli("env", str(scen), "--out", str(out))
    assert res.returncode == 0, res.stderr
    names = sorted(p.name for p in out.iterdir())
    files = ["currents.png", "environment.json", "environment.npz", "environment.png"]
    assert names == ["auvfleet.json", *files]
    manifest = json.loads((out / "auvfleet.json").read_text())
    assert manifest["command"] == "env" and manifest["files"] == files
    assert manifest["status"] == "ok" and manifest["scenario"] == str(scen)
    for png in ("currents.png", "environment.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    info = json.loads((out / "environment.json").read_text())
    assert info["domain"] == {"x": [0.0, 100.0], "y": [0.0, 80.0], "z": [0.0, 50.0]}
    assert info["cylinders"] == [
        {"name": "sonar-1", "center": [60.0, 40.0], "radius": 8.0, "height": 40.0}
    ]
    assert info["cuboids"] == [
        {"name": "reef-1", "corner": [75.0, 10.0], "size": [10.0, 15.0], "height": 20.0}
    ]
    dyn = info["dynamic_obstacles"]
    assert [d["name"] for d in dyn] == ["fish-1"] and dyn[0]["radius"] == 3.0
    assert dyn[0]["start"] == [50.0, 20.0, 30.0]
    cur = info["current"]
    assert cur["layers_z"] == [10.0, 40.0] and cur["snapshots"] == 11 and cur["dt"] == 10.0
    assert cur["max_speed"] > 0.2 and "grid" in cur
    assert 0 < info["global_density"] < 1 and info["seed"] == 7

    with np.load(out / "environment.npz") as npz:
        nx, ny = npz["terrain_x"].size, npz["terrain_y"].size
        assert (nx, ny) == (51, 41) and npz["terrain_z"].shape == (ny, nx)
        u, v = npz["current_u"], npz["current_v"]
        shape = (
            npz["current_t"].size,
            npz["current_layers_z"].size,
            npz["current_y"].size,
            npz["current_x"].size,
        )
        assert u.shape == v.shape == shape and shape[:2] == (11, 2)
        # The exported elevation carries the forced obstacle heights.
        ix = int(np.argmin(abs(npz["terrain_x"] - 60.0)))
        iy = int(np.argmin(abs(npz["terrain_y"] - 40.0)))
        assert npz["terrain_z"][iy, ix] == 40.0
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary left


def test_env_bad_scenario_writes_nothing(tmp_path, small_scenario_text, cli):
    scen = tmp_path / "bad.toml"
    scen.write_text(small_scenario_text.replace("radius = 8.0", "radius = -8.0"), "utf-8")
    out = tmp_path / "out"
    res = cli("env", str(scen), "--out", str(out))
    assert res.returncode == 2
    assert res.stderr.strip() == "cylinders[0].radius: must be > 0 (got -8.0)"
    assert not out.exists()


def test_bad_seed_exit_2(tmp_path, cli):
    res = cli("env", "--seed", "-3", "--out", str(tmp_path))
    assert res.returncode == 2 and "--seed" in res.stderr


@pytest.mark.slow
def test_run_default_plans_flies_and_leaves_its_files(tmp_path):
    out = tmp_path / "run"
    res = auvfleet("run", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr
    figures = ("plan_top.png", "plan_3d.png", "convergence.png", "mission_top.png")
    figures += ("mission_3d.png", "mission_timeline.png")
    figures += ("mission.html",)  # the viewer: tests/test_viewer*.py
    for name in (*figures, "plan.json", "paths.csv", "result.json", "environment.json"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    assert (out / "mission.html").stat().st_size <= 10_000_000  # small enough to send
    doc = json.loads((out / "result.json").read_text(), parse_constant=_no_constants)
    assert doc["plan"]["feasible"] is True
    mission = doc["mission"]
    for key in (
        "reached", "arrival_times", "collisions", "min_clearance", "min_altitude",
        "min_separation", "max_deviation", "mean_deviation", "energy", "energy_matrix",
        "replans", "recoveries", "steps", "sim_time", "wall_time",
    ):  # fmt: skip
        assert key in mission, key
    assert mission["collisions"] == [] and all(mission["reached"].values())
    assert mission["min_separation"] >= 5.0
    assert len(mission["energy_matrix"]) == 3
    traj = (out / "trajectories.csv").read_text().splitlines()
    assert traj[0] == "auv,t,x,y,z,heading,speed,heading_deg" and len(traj) > 100
    obs = (out / "obstacles.csv").read_text().splitlines()
    assert obs[0] == "obstacle,t,x,y,z"
    assert len(obs) - 1 == 4 * (mission["steps"] + 1)  # every obstacle at every step
    assert "mission        SUCCESS" in res.stdout


def _no_constants(name):
    raise ValueError(f"non-standard JSON constant {name}")


def test_plan_writes_files_and_judges_feasibility(tmp_path, small_scenario_text, cli):
    scen = tmp_path / "small.toml"
    scen.write_text(small_scenario_text, encoding="utf-8")
    out = tmp_path / "plan"
    res = cli(
        "plan",
        str(scen),
        "--algorithm",
        "pso",
        "--seed",
        "3",
        "--particles",
        "30",
        "--iterations",
        "30",
        "--param",
        "w=0.6",
        "--out",
        str(out),
    )
    assert res.returncode in (0, 3), res.stderr
    doc = json.loads((out / "plan.json").read_text())
    for key in (
        "scenario",
        "algorithm",
        "seed",
        "params",
        "feasible",
        "violations",
        "metrics",
        "per_auv",
        "history",
        "iterations",
        "evaluations",
        "elapsed_s",
        "paths",
    ):
        assert key in doc
    assert doc["algorithm"] == "pso" and doc["seed"] == 3 and doc["params"]["w"] == 0.6
    assert doc["evaluations"] == 30 * 31 + 1 and len(doc["history"]["best"]) == 31
    for key in (
        "path_length",
        "energy",
        "smoothness",
        "threat_penalty",
        "separation",
        "communication",
        "timeliness",
        "total_fitness",
        "min_clearance",
        "min_altitude",
        "min_separation",
        "arrival_times",
    ):
        assert key in doc["metrics"] and key in doc["per_auv"]["a"]
    # Exit status and the file agree with the validator's verdict; violations are listed.
    assert (res.returncode == 0) == doc["feasible"] == (doc["violations"] == [])
    if res.returncode == 3:
        assert "infeasible plan" in res.stderr
    for v in doc["violations"]:
        assert set(v) >= {"auv", "kind", "t", "position"}
    # paths.csv holds every sample of every path, in time order.
    rows = (out / "paths.csv").read_text().splitlines()
    assert rows[0] == "auv,index,t,x,y,z"
    assert len(rows) == 1 + 2 * 200
    a_times = [float(r.split(",")[2]) for r in rows[1:] if r.startswith("a,")]
    assert a_times == sorted(a_times) and a_times[0] == 0.0
    names = {p.name for p in out.iterdir()}
    assert {"plan_top.png", "plan_3d.png", "convergence.png"} <= names


@pytest.mark.slow
def test_plan_same_seed_same_plan(tmp_path, small_scenario_text, cli):
    scen = tmp_path / "small.toml"
    scen.write_text(small_scenario_text, encoding="utf-8")
    docs = []
    # Once in a new process, once in this one (which has planned before): the same plan.
    for run, command in (("one", auvfleet), ("two", cli)):
        command(
            "plan",
            str(scen),
            "--algorithm",
            "ga",
            "--seed",
            "5",
            "--particles",
            "20",
            "--iterations",
            "10",
            "--no-figures",
            "--out",
            str(tmp_path / run),
        )
        doc = json.loads((tmp_path / run / "plan.json").read_text())
        docs.append((doc["paths"], doc["metrics"], doc["history"]))
    assert docs[0] == docs[1]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--algorithm", "nope"], "--algorithm: unknown algorithm 'nope'"),
        (["--param", "bogus=1"], "--param bogus: unknown parameter 'bogus' for pso"),
        (["--param", "w=abc"], "--param w: parameter 'w': expected a number"),
        (["--param", "w"], "--param: expected KEY=VALUE"),
        # A key of any characters (a line separator among them) is quoted, on one line.
        (["--param", "pso.seeding\u00b9\u00ac\u2028x=1"], "--param: unknown parameter 'seeding"),
        (["--particles", "0"], "--particles"),
    ],
)
@pytest.mark.parametrize("command", ["plan", "run"])
def test_plan_bad_arguments_exit_2(tmp_path, args, message, small_scenario_text, cli, command):
    # The small scene rather than the default one: the arguments are checked the same
    # way for any scenario, and the small one builds in milliseconds.
    scen = tmp_path / "small.toml"
    scen.write_text(small_scenario_text, encoding="utf-8")
    res = cli(command, str(scen), "--algorithm", "pso", *args, "--out", str(tmp_path / "x"))
    assert res.returncode == 2
    assert message in res.stderr
    assert "Traceback" not in res.stderr
    assert message in res.stderr.splitlines()[-1]  # one line (splitlines: U+2028 too)
    # Checked before anything is written: no output folder is left behind.
    assert not (tmp_path / "x").exists()


def test_init_quality_writes_numbers_and_figure(tmp_path, small_scenario_text, cli):
    scen = tmp_path / "small.toml"
    scen.write_text(small_scenario_text, encoding="utf-8")
    out = tmp_path / "iq"
    res = cli("init-quality", str(scen), "--particles", "40", "--seeds", "2", "--out", str(out))
    assert res.returncode == 0, res.stderr
    doc = json.loads((out / "init_quality.json").read_text())
    methods = [row["method"] for row in doc["rows"]]
    assert methods == ["random", "chebyshev", "chebyshev+pre", "cpb"]
    by = {row["method"]: row for row in doc["rows"]}
    # The Chebyshev map piles particles near the bounds; uniform sampling does not.
    assert by["chebyshev"]["near_bound_coords"] > 2 * by["random"]["near_bound_coords"]
    csv_rows = (out / "init_quality.csv").read_text().splitlines()
    assert csv_rows[0].startswith("method,cd_xy") and len(csv_rows) == 5
    assert (out / "init_scatter.png").read_bytes()[:4] == b"\x89PNG"


def test_run_that_does_not_reach_its_goals_exits_3_with_the_reason(
    tmp_path, small_scenario_text, cli
):
    scen = tmp_path / "short.toml"
    # Planned without the flyability limits: the cramped small scene has no flyable plan
    # at this budget, and this test is about the mission's verdict.
    extra = "\n[mission]\nmax_duration = 5.0\n\n[planner]\nenforce_flyability = false\n"
    scen.write_text(small_scenario_text + extra, encoding="utf-8")
    out = tmp_path / "run"
    res = cli(
        "run", str(scen), "--particles", "20", "--iterations", "20", "--no-figures",
        "--out", str(out),
    )  # fmt: skip
    assert res.returncode == 3, res.stderr
    assert "unreached goal: a" in res.stderr and "Traceback" not in res.stderr
    assert not (out / "mission.html").exists()  # a figure: not with --no-figures
    doc = json.loads((out / "result.json").read_text())
    assert doc["mission"]["reached"] == {"a": False, "b": False}
    assert doc["mission"]["sim_time"] == pytest.approx(5.0)
