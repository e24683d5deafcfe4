"""Scenario files: the built-in default loads, and every kind of bad input is reported.

Every bad-input case goes through the real CLI entry point and must give exit status 2
and a one-line message naming the field path and the problem.
"""

from __future__ import annotations

import itertools
import tomllib

import numpy as np
import pytest

from auvfleet.cli import main
from auvfleet.environment.build import build_loaded, check_loaded
from auvfleet.scenario import BUILTIN_SCENARIOS, ScenarioError, load_scenario
from auvfleet.scenario.load import parse_scenario


def run_validate(path, capsys) -> tuple[int, list[str]]:
    code = main(["scenario", "validate", str(path)])
    captured = capsys.readouterr()
    return code, [line for line in captured.err.splitlines() if line]


def test_default_scenario_loads_and_matches_spec():
    loaded = load_scenario("default")
    s = loaded.scenario
    assert loaded.source == "builtin:default"
    assert (s.domain.x, s.domain.y, s.domain.z) == ((0, 200), (0, 200), (0, 80))
    assert len(s.seamounts) == 5 and len(s.cylinders) == 2 and len(s.cuboids) == 2
    assert len(s.dynamic.obstacles) == 4 and len(s.auvs) == 3
    assert [layer.z for layer in s.current.layers] == [20, 45, 70]
    assert s.planner.particles == 100 and s.planner.knots == 10 and s.planner.samples == 200


def test_builtin_names_listed(capsys):
    assert main(["scenario", "list"]) == 0
    out = capsys.readouterr().out
    for name in BUILTIN_SCENARIOS:
        assert out.startswith(name) or f"\n{name}" in out


def test_builtin_scenarios_are_default_stress_and_salish_sea(capsys):
    assert BUILTIN_SCENARIOS == ("default", "stress", "salish-sea")
    assert main(["scenario", "list"]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines() if line]
    assert names == ["default", "stress", "salish-sea"]
    for name in ("stress", "salish-sea"):
        assert main(["scenario", "validate", name]) == 0
        assert capsys.readouterr().out.strip() == "ok"


def _segments_cross(p1, p2, q1, q2) -> bool:
    """Whether the xy segments p1–p2 and q1–q2 cross (properly, not just touch)."""

    def orient(a, b, c) -> float:
        return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))

    return (
        orient(p1, p2, q1) * orient(p1, p2, q2) < 0 and orient(q1, q2, p1) * orient(q1, q2, p2) < 0
    )


def test_stress_scenario_stresses_the_default():
    from auvfleet.environment.build import build_terrain

    loaded = load_scenario("stress")
    s, d = loaded.scenario, load_scenario("default").scenario
    assert loaded.source == "builtin:stress" and s.name == "stress"
    # The default's scene: the same box, seabed and solids; three AUVs.
    assert (s.domain, s.terrain, s.seamounts) == (d.domain, d.terrain, d.seamounts)
    assert (s.cylinders, s.cuboids, s.seed) == (d.cylinders, d.cuboids, d.seed)
    assert len(s.auvs) == 3

    # Currents twice the default's, layer by layer and vortex by vortex.
    assert len(s.current.layers) == len(d.current.layers)
    for mine, theirs in zip(s.current.layers, d.current.layers, strict=True):
        assert mine.z == theirs.z
        np.testing.assert_allclose(mine.background, 2.0 * np.asarray(theirs.background))
    assert len(s.current.vortices) == len(d.current.vortices)
    for mine, theirs in zip(s.current.vortices, d.current.vortices, strict=True):
        assert mine.circulation == pytest.approx(2.0 * theirs.circulation)
        assert (mine.center, mine.core_radius, mine.layers) == (
            theirs.center,
            theirs.core_radius,
            theirs.layers,
        )

    # At least ten moving obstacles, starting in the water and clear of the AUVs' starts,
    # each with a waypoint cycle crossing some AUV's straight route.
    obstacles = s.dynamic.obstacles
    assert len(obstacles) >= 10
    terrain = build_terrain(s)
    starts = np.array([a.start for a in s.auvs])
    routes = [(np.array(a.start[:2]), np.array(a.goal[:2])) for a in s.auvs]
    for o in obstacles:
        p = np.array(o.start)
        radius = o.radius or s.dynamic.radius
        assert p[2] > float(terrain.height(p)) + radius + s.dynamic.terrain_margin, o.name
        assert p[2] + radius <= s.domain.z[1], o.name
        assert np.min(np.linalg.norm(starts - p, axis=1)) >= 15.0, o.name
        cycle = np.array([o.start, *o.waypoints, o.waypoints[0]])[:, :2]
        assert any(
            _segments_cross(a, b, c, e) for a, b in routes for c, e in itertools.pairwise(cycle)
        ), f"{o.name}: its cycle crosses no AUV route"

    # Two AUVs whose straight start → goal segments cross in the xy plane.
    crossing = [
        (s.auvs[i].name, s.auvs[j].name)
        for i in range(3)
        for j in range(i)
        if _segments_cross(*routes[i], *routes[j])
    ]
    assert crossing, "no two AUV routes cross"


def test_printed_default_round_trips(capsys, write_scenario):
    assert main(["scenario", "default"]) == 0
    text = capsys.readouterr().out
    path = write_scenario(text, "mine.toml")
    code, err = run_validate(path, capsys)
    assert code == 0 and err == []
    assert load_scenario(path).scenario == load_scenario("default").scenario


def test_validate_ok_prints_ok(small_text, write_scenario, capsys):
    assert main(["scenario", "validate", str(write_scenario(small_text))]) == 0
    assert capsys.readouterr().out.strip() == "ok"


def test_show_summarises(capsys):
    assert main(["scenario", "show"]) == 0
    out = capsys.readouterr().out
    assert "sonar-1" in out and "auv-3" in out and "3 layers" in out


BAD_CASES = {
    "toml-syntax": (
        ("seed = 7", "seed = = 7"),
        "toml: syntax error at line 3",
    ),
    "unknown-key": (
        ("radius = 8.0", "radius = 8.0\nradus = 3.0"),
        "cylinders[0].radus: unknown key",
    ),
    "unknown-section": (
        ("[dynamic]", "[dynamics_extra]\nfoo = 1\n\n[dynamic]"),
        "dynamics_extra: unknown key",
    ),
    "wrong-type-string": (
        ("radius = 8.0", 'radius = "eight"'),
        "cylinders[0].radius: must be a valid number (got 'eight')",
    ),
    "wrong-type-bool": (
        ("seed = 7", "seed = true"),
        "seed: must be a valid integer (got True)",
    ),
    "wrong-vector-length": (
        ("start = [5.0, 10.0, 30.0]", "start = [5.0, 10.0]"),
        "auvs[0].start: must have 3 values",
    ),
    "too-long-vector": (
        ("center = [60.0, 40.0]", "center = [60.0, 40.0, 1.0]"),
        "cylinders[0].center: must have at most 2 values (got 3)",
    ),
    "missing-field": (
        ("goal = [95.0, 70.0, 30.0]\n", ""),
        "auvs[0].goal: missing required field",
    ),
    "nan": (
        ("height = 40.0", "height = nan"),
        "cylinders[0].height: must be a finite number (got nan)",
    ),
    "zero-radius": (
        ("radius = 8.0", "radius = 0.0"),
        "cylinders[0].radius: must be > 0 (got 0.0)",
    ),
    "negative-radius": (
        ("core_radius = 10.0", "core_radius = -2.0"),
        "current.vortices[0].core_radius: must be > 0 (got -2.0)",
    ),
    "negative-size": (
        ("size = [10.0, 15.0]", "size = [10.0, -15.0]"),
        "cuboids[0].size[1]: must be > 0 (got -15.0)",
    ),
    "zero-speed": (
        ("goal = [95.0, 50.0, 30.0]", "goal = [95.0, 50.0, 30.0]\nspeed = 0.0"),
        "auvs[1].speed: must be > 0 (got 0.0)",
    ),
    "zero-grid-spacing": (
        ("resolution = 2.0", "resolution = 0.0"),
        "terrain.resolution: must be > 0 (got 0.0)",
    ),
    "start-outside-domain": (
        ("start = [5.0, 10.0, 30.0]", "start = [-5.0, 10.0, 30.0]"),
        "auvs[0].start: [-5.0, 10.0, 30.0] is outside the domain in x",
    ),
    "goal-below-seabed": (
        ("goal = [95.0, 70.0, 30.0]", "goal = [95.0, 70.0, 0.5]"),
        "auvs[0].goal: below the seabed",
    ),
    "start-inside-cylinder": (
        ("start = [5.0, 30.0, 30.0]", "start = [60.0, 42.0, 30.0]"),
        "auvs[1].start: inside cylinder 'sonar-1'",
    ),
    "goal-inside-cuboid": (
        ("goal = [95.0, 50.0, 30.0]", "goal = [80.0, 20.0, 15.0]"),
        "auvs[1].goal: inside cuboid 'reef-1'",
    ),
    "auvs-too-close": (
        ("start = [5.0, 30.0, 30.0]", "start = [5.0, 13.0, 30.0]"),
        "auvs[1].start: 3.00 m from auvs[0] 'a', closer than safety.d_safe = 5 m",
    ),
}


@pytest.mark.parametrize("case", list(BAD_CASES))
def test_bad_input_exit_2_with_message(case, small_text, write_scenario, capsys):
    (old, new), expected = BAD_CASES[case]
    assert old in small_text, "the test's replacement must apply"
    path = write_scenario(small_text.replace(old, new, 1))
    code, err = run_validate(path, capsys)
    assert code == 2
    assert any(line.startswith(expected) for line in err), err
    assert not any("Traceback" in line for line in err)


def test_infinite_number(small_text, write_scenario, capsys):
    path = write_scenario(small_text.replace('mode = "frozen"', 'mode = "frozen"\nviscosity = inf'))
    code, err = run_validate(path, capsys)
    assert code == 2
    assert "current.viscosity: must be a finite number (got inf)" in err


def test_several_problems_all_reported(small_text, write_scenario, capsys):
    text = (
        small_text.replace("radius = 8.0", "radius = -1.0")
        .replace("height = 20.0", "height = nan")
        .replace("resolution = 2.0", "resolution = 2.0\nfoo = 1")
    )
    code, err = run_validate(write_scenario(text), capsys)
    assert code == 2
    assert len(err) == 3
    assert any(e.startswith("cylinders[0].radius:") for e in err)
    assert any(e.startswith("cuboids[0].height:") for e in err)
    assert any(e.startswith("terrain.foo: unknown key") for e in err)


def test_several_placement_problems_all_reported(small_text, write_scenario, capsys):
    text = small_text.replace("start = [5.0, 10.0, 30.0]", "start = [5.0, 10.0, 90.0]").replace(
        "goal = [95.0, 50.0, 30.0]", "goal = [60.0, 40.0, 30.0]"
    )
    code, err = run_validate(write_scenario(text), capsys)
    assert code == 2
    assert err == [
        "auvs[0].start: [5.0, 10.0, 90.0] is outside the domain in z",
        "auvs[1].goal: inside cylinder 'sonar-1'",
    ]


def test_placement_is_checked_where_the_environment_is_built(small_text):
    # The loader sees the fields; the cylinder the start is in shows in the built scene.
    text = small_text.replace("start = [5.0, 30.0, 30.0]", "start = [60.0, 42.0, 30.0]")
    loaded = parse_scenario(text)
    expected = ["auvs[1].start: inside cylinder 'sonar-1'"]
    for check in (check_loaded, build_loaded):
        with pytest.raises(ScenarioError) as info:
            check(loaded)
        assert info.value.problems == expected


def test_a_misplaced_goal_is_exit_2_before_any_output(small_text, write_scenario, capsys):
    # Checked before the output folder opens: an earlier run's files there stay.
    path = write_scenario(
        small_text.replace("goal = [95.0, 70.0, 30.0]", "goal = [95.0, 70.0, 0.5]")
    )
    out = path.parent / "out"
    out.mkdir()
    manifest = '{"manifest_version": 1, "files": ["old.txt"]}\n'
    (out / "auvfleet.json").write_text(manifest)
    (out / "old.txt").write_text("an earlier run")
    for command in ("env", "plan", "run", "init-quality", "pareto"):
        assert main([command, str(path), "--out", str(out)]) == 2, command
        err = capsys.readouterr().err
        assert err.startswith("auvs[0].goal: below the seabed"), (command, err)
        assert (out / "auvfleet.json").read_text() == manifest, command
        assert (out / "old.txt").exists(), command


def _file_terrain(small_text: str, name: str) -> str:
    """The small scenario with its procedural terrain replaced by the height file ``name``."""
    start = small_text.index("[terrain.procedural]")
    end = small_text.index("[[seamounts]]")
    head = small_text[:start].replace("resolution = 2.0", f'resolution = 2.0\nfile = "{name}"')
    return head + small_text[end:]


def test_terrain_file_missing(small_text, write_scenario, capsys):
    code, err = run_validate(write_scenario(_file_terrain(small_text, "nowhere.npy")), capsys)
    assert code == 2
    assert len(err) == 1 and err[0].startswith("terrain.file: no such file")


def test_terrain_file_wrong_shape(small_text, write_scenario, capsys, tmp_path):
    np.save(tmp_path / "heights.npy", np.full((10, 12), 5.0))
    code, err = run_validate(write_scenario(_file_terrain(small_text, "heights.npy")), capsys)
    assert code == 2
    assert err == [
        "terrain.file: grid has shape (10, 12), expected (ny, nx) = (41, 51) for the domain "
        "at resolution 2.0 m"
    ]


@pytest.mark.parametrize("suffix", [".npy", ".csv"])
def test_terrain_file_used(small_text, write_scenario, tmp_path, suffix):
    heights = np.fromfunction(lambda iy, ix: 2.0 + 0.1 * ix + 0.05 * iy, (41, 51))
    if suffix == ".npy":
        np.save(tmp_path / "h.npy", heights)
    else:
        np.savetxt(tmp_path / "h.csv", heights, delimiter=",")
    loaded = load_scenario(write_scenario(_file_terrain(small_text, f"h{suffix}")))
    np.testing.assert_allclose(loaded.terrain_heights, heights)


def test_terrain_needs_exactly_one_source(small_text):
    text = small_text.replace("resolution = 2.0", 'resolution = 2.0\nfile = "h.npy"')
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text)
    assert info.value.problems == [
        "terrain: give exactly one of [terrain.procedural] or terrain.file"
    ]


def test_unknown_scenario_name(capsys):
    assert main(["scenario", "show", "no-such-scenario"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("scenario: no file 'no-such-scenario'")


def test_vortex_layer_index_checked(small_text):
    text = small_text.replace("core_radius = 10.0", "core_radius = 10.0\nlayers = [0, 5]")
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text)
    assert info.value.problems[0].startswith("current.vortices[0].layers[1]: layer 5")


def test_toml_is_plain_toml(small_text):
    # The format is plain TOML: any TOML reader sees the same structure.
    data = tomllib.loads(small_text)
    assert data["auvs"][1]["name"] == "b"


def test_algorithm_sections_are_checked(small_text, write_scenario, capsys):
    text = small_text + (
        '\n[planner]\nalgorithm = "nope"\n\n[algorithms.pso]\nw = 0.5\nbogus = 1\nc1 = "x"\n'
        "\n[algorithms.zzz]\na = 1\n"
    )
    code, err = run_validate(write_scenario(text), capsys)
    assert code == 2
    assert err[0].startswith("planner.algorithm: unknown algorithm 'nope'")
    assert "algorithms.pso.bogus: unknown parameter" in err
    assert "algorithms.pso.c1: expected a number, got 'x'" in err
    assert err[-1].startswith("algorithms.zzz: unknown algorithm")
