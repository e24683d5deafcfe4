"""What a new user meets first (issue 14, "first-contact fixes"): the help text, checked
parameter ranges, output folders that never mix two runs, Ctrl-C without a traceback."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from auvfleet.cli.jit import COMPILING, announce_compilation
from auvfleet.cli.output import DEFAULT_FOLDERS, MANIFEST
from auvfleet.planning.optimizers import available, optimizer_parameters, parameter_ranges
from auvfleet.scenario.load import BUILTIN_SCENARIOS

SRC = Path(__file__).parents[1] / "src"
QUICK = ["--algorithm", "pso", "--particles", "6", "--iterations", "2", "--no-figures"]


@pytest.fixture
def scen(tmp_path, small_scenario_text) -> Path:
    path = tmp_path / "small.toml"
    path.write_text(small_scenario_text, encoding="utf-8")
    return path


def _manifest(folder: Path) -> dict:
    return json.loads((folder / MANIFEST).read_text())


# --- --help ---------------------------------------------------------------------------


def test_main_help_names_algorithms_scenarios_and_default_folders(cli):
    res = cli("--help")
    assert res.returncode == 0
    text = " ".join(res.stdout.split())  # argparse and textwrap fold lines
    assert f"algorithms (--algorithm, any case): {', '.join(available())}" in text
    assert f"built-in scenarios: {', '.join(BUILTIN_SCENARIOS)}" in text
    for command, folder in DEFAULT_FOLDERS.items():
        assert f"{command} {folder}/" in text
    assert "reproduce auvfleet-reproduction/" in text


@pytest.mark.parametrize("command", ["plan", "run"])
def test_command_help_lists_every_param_key_with_its_default_and_range(cli, command):
    res = cli(command, "--help")
    assert res.returncode == 0
    text = " ".join(res.stdout.split())
    for name in available():
        assert f" {name}: " in text
        ranges = parameter_ranges(name)
        for key, default in optimizer_parameters(name).items():
            if key in ("particles", "iterations"):  # their own options
                continue
            shown = str(default).lower() if isinstance(default, bool) else str(default)
            allowed = ranges[key]
            if allowed is None:
                assert f"{key}={shown}" in text
            elif allowed.choices:
                assert f"{key}={shown} {{{'|'.join(allowed.choices)}}}" in text
            else:
                assert f"{key}={shown} {allowed}" in text, key
    assert f"(default: {DEFAULT_FOLDERS[command]};" in text
    assert "a built-in scenario: " + ", ".join(BUILTIN_SCENARIOS) in text


def test_help_after_an_algorithm_lists_only_its_params(cli):
    text = cli("run", "--algorithm", "PSO", "--help").stdout
    assert "pso: w=0.7298 [0, 1]" in text
    assert "w_max" not in text and "imopso:" not in text


# --- parameter ranges and algorithm names -----------------------------------------------


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (
            ["--param", "w=1e9"],
            "--param w: parameter 'w': 1e+09 is outside the allowed range [0, 1]",
        ),
        (
            ["--algorithm", "IMOPSO", "--param", "w_max=-5"],
            "--param w_max: parameter 'w_max': -5 is outside the allowed range [0, 1]",
        ),
        (
            ["--algorithm", "Imopso", "--param", "IMOPSO.levy_beta=3"],
            "--param levy_beta: parameter 'levy_beta': 3 is outside the allowed range (0, 2]",
        ),
    ],
)
@pytest.mark.parametrize("command", ["plan", "run"])
def test_out_of_range_params_exit_2_with_one_line(cli, scen, tmp_path, command, args, line):
    out = tmp_path / "out"
    res = cli(command, scen, *args, "--out", out)
    assert res.returncode == 2
    assert res.stderr.strip() == line
    assert not out.exists()  # checked before anything is written


def test_scenario_file_params_are_checked_against_the_same_ranges(cli, tmp_path, scen):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        scen.read_text() + "\n[algorithms.pso]\nw = 1e9\n\n[algorithms.imopso]\nw_max = -5.0\n"
    )
    res = cli("scenario", "validate", bad)
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [
        "algorithms.pso.w: 1e+09 is outside the allowed range [0, 1]",
        "algorithms.imopso.w_max: -5 is outside the allowed range [0, 1]",
    ]


def test_algorithm_name_in_any_case_plans_with_that_algorithm(cli, scen, tmp_path):
    out = tmp_path / "p"
    res = cli("plan", scen, *QUICK[2:], "--algorithm", "PSO", "--out", out)
    assert res.returncode in (0, 3), res.stderr
    doc = json.loads((out / "plan.json").read_text())
    assert doc["algorithm"] == "pso" and doc["energy_unit"] == "a.u."
    (fitness,) = [ln for ln in res.stdout.splitlines() if ln.startswith("fitness")]
    assert f"energy {doc['metrics']['fitness_terms']['energy']:.1f}" in fitness
    assert "a.u." in fitness


# --- output folders ---------------------------------------------------------------------


def test_each_command_has_its_own_default_folder():
    from auvfleet.cli.parser import build_parser

    parser = build_parser()
    defaults = {cmd: parser.parse_args([cmd]).out for cmd in DEFAULT_FOLDERS}
    assert defaults == {
        "env": "auvfleet-env",
        "plan": "auvfleet-plan",
        "run": "auvfleet-out",
        "init-quality": "auvfleet-init-quality",
        "pareto": "auvfleet-pareto",
    }
    assert len(set(defaults.values())) == len(defaults)


def test_a_new_run_replaces_the_files_of_the_last_one(cli, scen, tmp_path):
    out = tmp_path / "shared"
    assert cli("env", scen, "--no-figures", "--out", out).returncode == 0
    env_doc = _manifest(out)
    assert env_doc["files"] == ["environment.json", "environment.npz"]
    mine = out / "notes.txt"  # not auvfleet's: left alone
    mine.write_text("mine")
    res = cli("plan", scen, *QUICK, "--seed", "4", "--out", out)
    assert res.returncode in (0, 3), res.stderr
    doc = _manifest(out)
    assert doc["command"] == "plan" and doc["seed"] == 4 and doc["algorithm"] == "pso"
    assert doc["status"] in ("ok", "not-success") and doc["exit_code"] == res.returncode
    assert "environment.json" not in doc["files"] and "plan.json" in doc["files"]
    present = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert present == sorted([*doc["files"], MANIFEST, "notes.txt"])
    assert not (out / "environment.npz").exists()


def test_export_adds_its_files_to_the_folders_manifest(cli, scen, tmp_path):
    out = tmp_path / "p"
    budget = ["--algorithm", "imopso", "--particles", "20", "--iterations", "10"]
    res = cli("plan", scen, *budget, "--no-figures", "--out", out)
    assert res.returncode == 0, res.stderr  # feasible: it has vehicle files
    vehicles = sorted(p.relative_to(out).as_posix() for p in (out / "vehicles").iterdir())
    assert vehicles == ["vehicles/a.bhv", "vehicles/b.bhv"]
    # As if the folder had been written without them: export adds them to the manifest.
    doc = _manifest(out)
    doc["files"] = [f for f in doc["files"] if f not in vehicles]
    (out / MANIFEST).write_text(json.dumps(doc))
    assert cli("export", out).returncode == 0
    assert set(vehicles) <= set(_manifest(out)["files"])
    # The next run in the folder removes them with the rest, the vehicles/ folder too.
    assert cli("env", scen, "--no-figures", "--out", out).returncode == 0
    assert not (out / "vehicles").exists() and not (out / "plan.json").exists()


def test_a_folder_of_another_command_without_manifest_is_refused(cli, scen, tmp_path):
    out = tmp_path / "old"
    out.mkdir()
    (out / "result.json").write_text("{}")
    (out / "trajectories.csv").write_text("auv,t\n")
    res = cli("plan", scen, *QUICK, "--out", out)
    assert res.returncode == 2
    line = res.stderr.strip()
    assert "\n" not in line and line.startswith("--out: ")
    assert "result.json, trajectories.csv of another auvfleet command" in line
    assert sorted(p.name for p in out.iterdir()) == ["result.json", "trajectories.csv"]


def test_a_failed_run_leaves_no_folder_behind(cli, scen, tmp_path, monkeypatch):
    import auvfleet.planning.plan as plan_module

    def broken(*args, **kwargs):
        raise RuntimeError("planner crashed")

    monkeypatch.setattr(plan_module, "plan_fleet", broken)
    out = tmp_path / "new" / "deeper"
    with pytest.raises(RuntimeError, match="planner crashed"):
        cli("plan", scen, *QUICK, "--out", out)
    assert not out.exists()
    # In a folder that was there before, the partial files are listed as a failed run's,
    # so that the next run removes them.
    existing = tmp_path / "existing"
    existing.mkdir()
    with pytest.raises(RuntimeError):
        cli("run", scen, *QUICK, "--out", existing)
    doc = _manifest(existing)
    assert doc["status"] == "failed" and "environment.json" in doc["files"]


# --- Ctrl-C ------------------------------------------------------------------------------


def _interrupt_run(args: list[str], out: Path) -> subprocess.CompletedProcess:
    """Start ``auvfleet run ARGS --out OUT``, send SIGINT once OUT exists (the command is
    past its checks and at work), return what it printed."""
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "auvfleet", "run", *args, "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        # A test run started in the background inherits SIGINT ignored (POSIX, without job
        # control), and Python then keeps it ignored: give the command the default a
        # user's terminal gives it.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 120
    while not (out / "environment.json").exists() and time.monotonic() < deadline:
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    time.sleep(0.3)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


@pytest.mark.slow  # a new interpreter, and a plan long enough to interrupt (~5 s)
def test_ctrl_c_prints_one_line_exits_130_and_leaves_no_partial_folder(scen, tmp_path):
    out = tmp_path / "interrupted"
    budget = ["--algorithm", "pso", "--particles", "400", "--iterations", "2000"]
    res = _interrupt_run([str(scen), *budget], out)
    assert res.returncode == 130, res.stderr
    assert "Traceback" not in res.stderr and "KeyboardInterrupt" not in res.stderr
    # "interrupted" starts on a line of its own (a blank one ends a progress line).
    lines = [ln for ln in res.stderr.strip().splitlines() if ln and ln != COMPILING]
    assert lines == ["interrupted"]
    assert not out.exists()  # made by this run, removed with its partial files


def _interrupt_in_a_callback() -> None:
    """SIGINT raised inside a ctypes callback, as in llvmlite's callbacks of numba's
    compiler: the KeyboardInterrupt is raised there and cannot leave the callback."""
    import ctypes

    ctypes.CFUNCTYPE(None)(lambda: signal.raise_signal(signal.SIGINT))()


def _main_under_a_terminals_sigint(argv: list[str]) -> tuple[int, float]:
    """``main(argv)`` with SIGINT as a user's terminal gives it (a suite started in the
    background inherits it ignored); its exit status and wall time [s]."""
    import auvfleet.cli.entry as entry

    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        started = time.monotonic()
        code = entry.main(argv)
        elapsed = time.monotonic() - started
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    finally:
        signal.signal(signal.SIGINT, inherited)
    return code, elapsed


def test_ctrl_c_inside_the_jit_compiler_is_still_one_line_and_130(monkeypatch, capsys, tmp_path):
    """The CI failure of 2026-12-16: SIGINT landed in llvmlite's ctypes callback while
    numba compiled a kernel. Python printed "Exception ignored ... KeyboardInterrupt" and
    numba then raised an unrelated RuntimeError, so the command ended with a traceback and
    exit 1. Here the same sequence, made deterministic: a signal raised inside a ctypes
    callback, then the RuntimeError a half-compiled kernel gives."""
    import auvfleet.cli.entry as entry

    def interrupted_while_compiling(args):
        _interrupt_in_a_callback()
        raise RuntimeError("no compiled object yet for <Library '_cubic_pieces'>")

    monkeypatch.setattr(entry, "cmd_env", interrupted_while_compiling)
    code, _ = _main_under_a_terminals_sigint(["env", "--out", str(tmp_path / "env")])
    err = capsys.readouterr().err
    assert code == 130
    assert err.split() == ["interrupted"], err


def test_ctrl_c_swallowed_by_the_jit_compiler_still_stops_the_command(
    monkeypatch, capsys, tmp_path
):
    """The CI failure of 2026-12-22: on a fresh clone SIGINT landed in a ctypes callback of
    the compiler, which then carried on compiling; the plan ran on for minutes and the user's
    Ctrl-C was lost. The interrupt that could not leave the callback is sent again, and the
    command stops within a moment, at 130, in one line."""
    import auvfleet.cli.entry as entry

    worked = []

    def compiler_that_carries_on(args):
        _interrupt_in_a_callback()
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline:  # the command's work, as if nothing happened
            worked.append(sum(range(1000)))
        return 0

    monkeypatch.setattr(entry, "cmd_env", compiler_that_carries_on)
    code, elapsed = _main_under_a_terminals_sigint(["env", "--out", str(tmp_path / "env")])
    err = capsys.readouterr().err
    assert code == 130
    assert err.split() == ["interrupted"], err
    assert worked and elapsed < 10.0  # stopped by the resent signal, not by the work's end


# --- the numba compilation note -----------------------------------------------------------


def test_the_first_compilation_is_announced_once(capsys, monkeypatch):
    """numba signals a real compilation (not a cache load): one line, at the first."""
    import numba

    import auvfleet.cli.jit as cli_jit

    monkeypatch.setattr(cli_jit, "_said", False)  # as in a new process
    announce_compilation()
    capsys.readouterr()

    @numba.njit  # never cached: compiled at its first call
    def add(a, b):
        return a + b

    @numba.njit
    def mul(a, b):
        return a * b

    assert add(1, 2) == 3 and mul(2, 3) == 6
    assert capsys.readouterr().err.count(COMPILING) == 1  # two kernels, one line
    add(3, 4)  # compiled already: nothing more
    assert COMPILING not in capsys.readouterr().err


@pytest.mark.slow  # compiles the environment's kernels in a cold cache (~20 s)
def test_a_cold_cache_says_it_is_compiling_and_a_warm_one_does_not(scen, tmp_path):
    env = {**os.environ, "PYTHONPATH": str(SRC), "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    cmd = [sys.executable, "-m", "auvfleet", "env", str(scen), "--no-figures", "--out"]
    cold = subprocess.run([*cmd, str(tmp_path / "a")], capture_output=True, text=True, env=env)
    assert cold.returncode == 0, cold.stderr
    assert cold.stderr.splitlines().count(COMPILING) == 1
    warm = subprocess.run([*cmd, str(tmp_path / "b")], capture_output=True, text=True, env=env)
    assert warm.returncode == 0, warm.stderr
    assert COMPILING not in warm.stderr


# --- the energy's unit ---------------------------------------------------------------------


def test_energy_carries_its_unit_in_result_json_and_on_the_console(tmp_path, capsys):
    from dataclasses import replace

    from auvfleet.cli.run import _print_mission_summary
    from auvfleet.io.mission_export import write_result_json
    from auvfleet.planning.objectives import ENERGY_UNIT
    from test_mission_export import _plan_doc, synthetic_result

    result = synthetic_result()
    doc = write_result_json(tmp_path / "result.json", _plan_doc(), result)
    back = json.loads((tmp_path / "result.json").read_text())
    assert back["mission"]["energy"] == 25.5 and back["mission"]["energy_unit"] == "a.u."
    assert ENERGY_UNIT == "a.u." and doc["mission"]["energy_unit"] == ENERGY_UNIT
    assert "not joules" in back["mission"]["energy_definition"]
    metrics = {**result.metrics, "min_obstacle_distance": 2.0}
    _print_mission_summary(replace(result, metrics=metrics), 1.0)
    (line,) = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("energy")]
    assert line.startswith("energy         25.5 a.u. (") and "not joules" in line
