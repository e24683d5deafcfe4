"""Fuzzed inputs (issue 15 point 3): every command that takes a scenario, ``--param`` and
the bathymetry / current files answer any perturbation of a valid input with exit 0 or a
one-line-per-problem exit 2 naming the field or file, never a traceback.

The strategies and the oracle are in ``fuzz_cases.py`` (shared with
``benchmarks/fuzz_inputs.py``, which runs 10,000 examples). CI's generated examples,
2,042 in all: 1,400 scenario files (each fed to validate, show, env, plan, run and
init-quality), 560 ``--param`` sets, 60 bathymetry / current files, 12 perturbed scenarios
built and planned and 10 ``--param`` sets planned when accepted; and the explicit
regressions.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings

from fuzz_cases import (
    SMALL_BASE,
    ParamCase,
    ScenarioCase,
    base_document,
    check_param_case,
    check_scenario_case,
    dump_toml,
    file_cases,
    file_scenario_case,
    param_cases,
    run_cli,
    scenario_cases,
)

settings.register_profile(
    "fuzz",
    deadline=None,
    derandomize=True,  # the same examples on every run: CI does not flake
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    database=None,
)
FUZZ = settings.get_profile("fuzz")


def _doc(base: str, **edits) -> bytes:
    data = base_document(base)
    for path, value in edits.items():
        section, key = path.split("__")
        data[section][key] = value
    return dump_toml(data).encode()


@pytest.mark.slow
@settings(FUZZ, max_examples=1400)
@given(case=scenario_cases())
# Found by the fuzzing: a terrain grid too big to allocate (a traceback from `validate`),
# a current grid too big (a traceback from `env`), a union's branch name in the message.
@example(ScenarioCase("small", _doc("small", terrain__resolution=0.002), ["resolution"]))
@example(ScenarioCase("small", _doc("small", current__grid=100000), ["grid"]))
@example(
    ScenarioCase("default", _doc("default", planner__samples=-3), ["samples"], "planner.samples")
)
@example(ScenarioCase("small", _doc("small", domain__x=[-1e300, 1e300]), ["domain.x"]))
def test_every_scenario_command_rejects_bad_scenarios_cleanly(case):
    with tempfile.TemporaryDirectory() as folder:
        check_scenario_case(case, Path(folder))


@pytest.mark.slow
@settings(FUZZ, max_examples=560)
@given(case=param_cases())
# Found by the fuzzing: GA's and BOA's "ga needs particles >= 2" named no field.
@example(case=ParamCase("ga", ["particles=1"]))
@example(case=ParamCase("boa", ["particles=1"]))
@example(case=ParamCase("pso", ["w=nan"]))
def test_every_param_value_is_checked_before_any_work(case, tmp_path_factory):
    scenario = tmp_path_factory.mktemp("scn") / "small.toml"
    scenario.write_text(SMALL_BASE)
    with tempfile.TemporaryDirectory() as folder:
        check_param_case(case, scenario, Path(folder))


@pytest.mark.slow
@settings(FUZZ, max_examples=60)
@given(case=file_cases())
def test_bad_bathymetry_and_current_files_name_the_file(case):
    with tempfile.TemporaryDirectory() as folder:
        scenario = file_scenario_case(case, Path(folder))
        code = check_scenario_case(scenario, Path(folder))
        # An empty, truncated or unreadable file is never accepted. (Garbage written over
        # the data bytes can read as plausible heights: NetCDF has no checksum to catch it.)
        if case.edit in ("empty", "tif_garbage") or (
            case.edit == "truncate" and case.fraction < 0.9
        ):
            assert code == 2


@pytest.mark.slow
@settings(FUZZ, max_examples=12, suppress_health_check=list(HealthCheck))
@given(case=scenario_cases(bases=("small",)).filter(lambda c: c.content is not None))
def test_valid_perturbations_build_and_plan(case):
    # The perturbations `validate` accepts must build (`env`) and plan on a tiny budget
    # (exit 0, or 3 for an infeasible plan) — never crash after the file was accepted.
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "scenario.toml"
        path.write_bytes(case.content)
        assume(run_cli("scenario", "validate", path).code == 0)
        check_scenario_case(case, Path(folder), heavy=True)


@pytest.mark.slow
@settings(FUZZ, max_examples=10, suppress_health_check=list(HealthCheck))
@given(case=param_cases())
def test_accepted_param_values_plan(case, tmp_path_factory):
    scenario = tmp_path_factory.mktemp("scn") / "small.toml"
    scenario.write_text(SMALL_BASE)
    with tempfile.TemporaryDirectory() as folder:
        assume(check_param_case(case, scenario, Path(folder)))
        out = run_cli(
            "plan", scenario, "--algorithm", case.algorithm, "--out", Path(folder) / "p",
            "--no-figures", "--particles", "2", "--iterations", "1",
            *[f"--param={item}" for item in case.items],
        )  # fmt: skip
        assert out.exception is None and "Traceback" not in out.stderr
        assert out.code in (0, 2, 3), out.stderr


def test_missing_scenario_file_is_exit_2_for_every_command(tmp_path):
    case = ScenarioCase("small", None, ["no file"])
    assert check_scenario_case(case, tmp_path) == 2


def test_huge_terrain_grid_is_rejected_by_name(cli, write_scenario, small_text):
    path = write_scenario(small_text.replace("resolution = 2.0", "resolution = 0.002"))
    result = cli("scenario", "validate", path)
    assert result.returncode == 2
    assert result.stderr.startswith("terrain.resolution: 0.002 m over the domain makes")
    assert len(result.stderr.splitlines()) == 1


def test_huge_current_grid_is_rejected_by_name(cli, write_scenario, small_text, tmp_path):
    path = write_scenario(small_text.replace("grid = 32", "grid = 100000"))
    result = cli("env", path, "--out", tmp_path / "out", "--no-figures")
    assert result.returncode == 2
    assert result.stderr.startswith("current: 11 snapshots")
    assert not (tmp_path / "out").exists()


def test_a_union_field_is_one_line_naming_the_field(cli, write_scenario, small_text):
    text = small_text.replace("seed = 7\n", "seed = 7\n[planner]\nsamples = -3\n")
    result = cli("scenario", "validate", write_scenario(text))
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        "planner.samples: must be >= 4 (got -3), or must be 'auto'"
    ]


def test_a_start_at_1e300_is_outside_without_an_overflow_warning(tmp_path):
    # Found by benchmarks/fuzz_inputs.py: numpy's RuntimeWarning on stderr from the
    # starts' separation check, beside the problem line.
    data = base_document("default")
    data["auvs"][1]["start"][2] = 1e300
    case = ScenarioCase("default", dump_toml(data).encode(), ["auvs[1].start[2] = 1e300"])
    assert check_scenario_case(case, tmp_path) == 2
    out = run_cli("scenario", "validate", tmp_path / "scenario.toml")
    assert out.stderr == "auvs[1].start: [15.0, 40.0, 1e+300] is outside the domain in z\n"


@pytest.mark.parametrize(("key", "value"), [("sigma", [1e-300, 8.0]), ("center", [1e300, 40.0])])
def test_extreme_seamounts_build_without_warnings_or_nan(tmp_path, key, value):
    # Found by the fuzzing: a needle seamount (sigma 1e-300 m) printed numpy's divide and
    # invalid-value warnings and put NaN at its centre; one at 1e300 m, an overflow warning.
    from auvfleet.environment.build import build_loaded
    from auvfleet.scenario.load import load_scenario

    data = base_document("small")
    data["seamounts"][0][key] = value
    path = tmp_path / "scenario.toml"
    path.write_bytes(dump_toml(data).encode())
    out = run_cli("scenario", "validate", path)
    assert (out.code, out.stderr) == (0, "")
    heights = build_loaded(load_scenario(str(path))).terrain.heights
    assert np.all(np.isfinite(heights))
    if key == "sigma":  # the needle keeps its height at its centre node (30, 40)
        assert heights.max() >= 25.0
