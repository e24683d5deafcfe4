"""Random scenes (``auvfleet scenario random``): valid, deterministic and blocked, per kind."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from auvfleet.environment.build import build_loaded, build_obstacles, build_terrain, check_loaded
from auvfleet.environment.random_scenes import (
    KINDS,
    RandomScene,
    RandomSceneError,
    random_scenario,
    write_random_scenario,
)
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario.load import LoadedScenario, parse_scenario
from test_cli import auvfleet

SEEDS = range(200)


def _load(scene: RandomScene, folder) -> LoadedScenario:
    """Write the scene's files into ``folder``, parse it and check its scene: every check
    of ``auvfleet scenario validate`` (raises ScenarioError on a problem)."""
    for name, data in scene.files.items():
        (folder / name).write_bytes(data)
    loaded = parse_scenario(scene.text, source=scene.name, base_dir=folder)
    check_loaded(loaded)
    return loaded


def _unblocked(loaded: LoadedScenario) -> list[str]:
    """AUVs whose straight start–goal line stays above the seabed and outside every solid,
    sampled every quarter terrain cell on the terrain and solids the scenario builds."""
    s = loaded.scenario
    terrain = build_terrain(s, loaded.terrain_heights)
    solids = build_obstacles(s)
    free = []
    for auv in s.auvs:
        a, b = np.array(auv.start), np.array(auv.goal)
        n = math.ceil(np.linalg.norm(b - a) / (0.25 * s.terrain.resolution)) + 2
        pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        hit = np.any(terrain.height(pts) >= pts[:, 2])
        if len(solids):
            hit = hit or np.any(solids.clearance(pts) < 0.0)
        if not hit:
            free.append(auv.name)
    return free


def _check_kind(kind: str, loaded: LoadedScenario, scene: RandomScene) -> None:
    s = loaded.scenario
    surface = s.domain.z[1]
    if kind == "seamounts":
        assert s.terrain.procedural is not None and s.terrain.file is None
        assert s.seamounts and s.cylinders and s.cuboids
    else:
        assert scene.files and s.terrain.file in scene.files
        assert not s.seamounts and not s.cylinders and not s.cuboids
        heights = loaded.terrain_heights
        assert heights.shape[0] <= 250 and heights.shape[1] <= 250
        assert heights.max() <= surface
        if kind in ("islands", "real"):
            assert np.any(heights == surface), "no land"
            assert np.mean(heights < surface - 10.0) > 0.15, "too little water"
        # The grid the AUVs were placed on is the one the loader reads (real: resampled
        # by the generator itself, to within millimetres).
        assert np.abs(scene.heights - heights).max() <= (0.01 if kind == "real" else 0.0)
    if kind == "real":
        assert s.geo is not None and s.terrain.file == "terrain.nc"
        assert all(a.start_geo is not None and a.goal_geo is not None for a in s.auvs)
    else:
        assert s.geo is None
    # Off at every size: the communication term would swamp J (AUVs cross in all directions).
    assert s.planner.penalty.soft == 0.0


@pytest.mark.slow  # 200 seeds of a kind: 6–30 s each; the inner loop keeps the rest
@pytest.mark.parametrize("kind", KINDS)
def test_every_seed_is_valid_deterministic_and_blocked(kind, tmp_path):
    counts = set()
    for seed in SEEDS:
        scene = random_scenario(seed, kind)
        again = random_scenario(seed, kind)
        assert again.text == scene.text, seed
        assert dict(again.files) == dict(scene.files), seed
        loaded = _load(scene, tmp_path)
        s = loaded.scenario
        assert s.name == f"random-{kind}-{seed}" and s.seed == seed
        assert scene.command in scene.text
        assert len(s.description.splitlines()) == 1
        assert 2 <= len(s.auvs) <= 10 and len(s.auvs) == scene.auvs
        counts.add(len(s.auvs))
        assert _unblocked(loaded) == [], seed
        assert s.dynamic.obstacles, seed
        c = s.current
        assert c.mode == "frozen" and 2 <= len(c.layers) <= 3 and c.vortices
        speed = min(a.speed for a in s.auvs)
        assert all(math.hypot(*layer.background) <= 0.5 * speed + 1e-3 for layer in c.layers)
        for a, b in itertools.combinations(s.auvs, 2):
            assert np.linalg.norm(np.subtract(a.start, b.start)) >= 2 * s.safety.d_safe
        _check_kind(kind, loaded, scene)
    assert len(counts) > 5  # the drawn fleet sizes spread over 2–10


def test_same_scene_with_or_without_the_drawn_choices():
    for seed in range(6):
        drawn = random_scenario(seed)
        explicit = random_scenario(seed, drawn.kind, drawn.auvs, drawn.size)
        assert explicit.text == drawn.text and dict(explicit.files) == dict(drawn.files)
    assert len({random_scenario(seed).kind for seed in range(12)}) > 1
    assert random_scenario(4, "islands", 3).auvs == 3


@pytest.mark.parametrize(
    ("kind", "size"), [("seamounts", 100.0), ("canyon", 2000.0), ("real", 60_000.0)]
)
def test_other_sizes_scale_and_validate(kind, size, tmp_path):
    scene = random_scenario(5, kind, 10, size)
    s = _load(scene, tmp_path).scenario
    assert s.domain.x == (0.0, size) and len(s.auvs) == 10
    assert s.terrain.resolution == pytest.approx(size / 200, rel=0.01)
    assert s.planner.penalty.soft == 0.0
    # Lengths follow the size: larger than the default size's, or smaller.
    reference = _load(random_scenario(5, kind, 10), tmp_path).scenario
    for a, b in [
        (s.safety.d_safe, reference.safety.d_safe),
        (s.mission.segment_spacing, reference.mission.segment_spacing),
        (s.density_radius, reference.density_radius),
        (s.domain.z[1], reference.domain.z[1]),
    ]:
        assert (a > b) == (size > reference.domain.x[1])


@pytest.mark.parametrize(
    ("kwargs", "option"),
    [
        ({"seed": -1}, "seed"),
        ({"seed": 1, "kind": "lagoon"}, "kind"),
        ({"seed": 1, "auvs": 1}, "auvs"),
        ({"seed": 1, "auvs": 11}, "auvs"),
        ({"seed": 1, "size": 0.0}, "size"),
        ({"seed": 1, "size": float("nan")}, "size"),
        ({"seed": 1, "kind": "islands", "size": 50.0}, "size"),
        ({"seed": 1, "kind": "real", "size": 5000.0}, "size"),
    ],
)
def test_bad_arguments_name_the_option(kwargs, option):
    with pytest.raises(RandomSceneError) as info:
        random_scenario(**kwargs)
    assert info.value.option == option


def test_write_leaves_the_files_and_no_temporary(tmp_path):
    written = write_random_scenario(tmp_path / "out", 2, "canyon", 3)
    assert [p.name for p in written] == ["terrain.npy", "scenario.toml"]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["scenario.toml", "terrain.npy"]
    scene = random_scenario(2, "canyon", 3)
    assert (tmp_path / "out" / "scenario.toml").read_text("utf-8") == scene.text
    assert (tmp_path / "out" / "terrain.npy").read_bytes() == scene.files["terrain.npy"]


@pytest.mark.parametrize("kind", KINDS)
def test_a_scene_of_each_kind_builds_and_plans(kind, tmp_path):
    loaded = _load(random_scenario(1, kind, 2), tmp_path)
    env = build_loaded(loaded)
    result = plan_fleet(loaded.scenario, env, seed=0, params={"particles": 20, "iterations": 5})
    assert len(result.paths) == 2
    assert np.isfinite(result.metrics["path_length"])


def test_cli_random_then_validate(tmp_path, cli):
    out = tmp_path / "D"
    res = cli("scenario", "random", "--seed", "3", "--kind", "islands", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert f"wrote          {out / 'scenario.toml'}" in res.stdout
    assert sorted(p.name for p in out.iterdir()) == ["scenario.toml", "terrain.npy"]
    check = cli("scenario", "validate", str(out / "scenario.toml"))
    assert check.returncode == 0, check.stderr
    assert check.stdout.strip() == "ok"
    scene = random_scenario(3, "islands")
    assert (out / "scenario.toml").read_text("utf-8") == scene.text
    assert (out / "terrain.npy").read_bytes() == scene.files["terrain.npy"]


@pytest.mark.slow
def test_cli_real_netcdf_is_the_same_bytes_in_another_process(tmp_path):
    out = tmp_path / "R"
    res = auvfleet("scenario", "random", "--seed", "3", "--kind", "real", "--out", str(out))
    assert res.returncode == 0, res.stderr
    scene = random_scenario(3, "real")
    assert (out / "terrain.nc").read_bytes() == scene.files["terrain.nc"]
    assert (out / "scenario.toml").read_text("utf-8") == scene.text


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["--seed", "-1"], "--seed"),
        (["--seed", "1", "--kind", "lagoon"], "--kind"),
        (["--seed", "1", "--auvs", "11"], "--auvs"),
        (["--seed", "1", "--size", "0"], "--size"),
        (["--seed", "1", "--kind", "real", "--size", "3000"], "--size"),
    ],
)
def test_cli_bad_arguments_exit_2_naming_the_option(tmp_path, args, option, cli):
    out = tmp_path / "never"
    res = cli("scenario", "random", *args, "--out", str(out))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{option}: "), res.stderr
    assert not out.exists()
