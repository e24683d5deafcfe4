"""Shared fixtures: a small scenario that builds in milliseconds, and the command line
run in this process."""

from __future__ import annotations

import subprocess

import pytest

SMALL_SCENARIO = """\
name = "small"
description = "A small scene for tests"
seed = 7

[domain]
x = [0.0, 100.0]
y = [0.0, 80.0]
z = [0.0, 50.0]

[terrain]
resolution = 2.0

[terrain.procedural]
amplitude = 2.0
scale = 10.0
offset = 5.0
noise_std = 0.5
noise_length = 4.0
roughness_std = 0.2

[[seamounts]]
center = [30.0, 40.0]
height = 25.0
sigma = [8.0, 8.0]

[[cylinders]]
name = "sonar-1"
center = [60.0, 40.0]
radius = 8.0
height = 40.0

[[cuboids]]
name = "reef-1"
corner = [75.0, 10.0]
size = [10.0, 15.0]
height = 20.0

[dynamic]
radius = 3.0

[[dynamic.obstacles]]
name = "fish-1"
start = [50.0, 20.0, 30.0]
waypoints = [[50.0, 70.0, 30.0], [50.0, 20.0, 30.0]]

[current]
mode = "frozen"
duration = 100.0
snapshot_dt = 10.0
grid = 32
margin = 10.0

[[current.layers]]
z = 10.0
background = [0.1, 0.0]

[[current.layers]]
z = 40.0
background = [0.2, 0.05]

[[current.vortices]]
center = [40.0, 40.0]
circulation = 20.0
core_radius = 10.0

[[auvs]]
name = "a"
start = [5.0, 10.0, 30.0]
goal = [95.0, 70.0, 30.0]

[[auvs]]
name = "b"
start = [5.0, 30.0, 30.0]
goal = [95.0, 50.0, 30.0]
"""


@pytest.fixture(scope="session")
def small_scenario_text() -> str:
    """TOML text of the small test scenario, for module-scoped fixtures."""
    return SMALL_SCENARIO


@pytest.fixture
def small_text() -> str:
    """TOML text of the small test scenario."""
    return SMALL_SCENARIO


@pytest.fixture
def cli(capsys):
    """``cli(*args)`` runs ``auvfleet.cli.main(args)`` in this process and returns a
    :class:`subprocess.CompletedProcess` (``returncode``, ``stdout``, ``stderr``) like the
    subprocess helper ``test_cli.auvfleet``, without paying a new interpreter's imports and
    numba cache loads. argparse's ``SystemExit`` (exit 2 on a bad argument) is its exit
    status; any other exception propagates and fails the test with its traceback."""
    from auvfleet.cli import main

    def run(*args) -> subprocess.CompletedProcess:
        argv = [str(a) for a in args]
        capsys.readouterr()  # only this command's output
        try:
            code = main(argv)
        except SystemExit as exc:
            code = 0 if exc.code is None else exc.code
        out = capsys.readouterr()
        return subprocess.CompletedProcess(["auvfleet", *argv], code, out.out, out.err)

    return run


@pytest.fixture
def write_scenario(tmp_path):
    """Write scenario TOML text to a file in a temporary folder and return its path."""

    def write(text: str, name: str = "scenario.toml"):
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return write


@pytest.fixture
def terrain_scene(tmp_path):
    """A builder of scenes on a terrain grid of one's own: ``terrain_scene(heights,
    resolution, depth, auvs, planner="")`` saves ``heights`` (ny, nx) [m] as the terrain
    file, frames the domain on it (z up to ``depth``, the sea surface), adds a still
    frozen current, the ``[[auvs]]`` TOML ``auvs`` and an optional ``[planner]`` body, and
    returns ``(scenario, environment)``."""
    import numpy as np

    from auvfleet.environment.build import build_environment
    from auvfleet.scenario.load import parse_scenario

    def build(heights, resolution: float, depth: float, auvs: str, planner: str = ""):
        heights = np.asarray(heights, dtype=np.float64)
        np.save(tmp_path / "terrain.npy", heights)
        ny, nx = heights.shape
        text = f"""
name = "terrain-scene"
[domain]
x = [0.0, {(nx - 1) * resolution}]
y = [0.0, {(ny - 1) * resolution}]
z = [0.0, {depth}]
[terrain]
resolution = {resolution}
file = "terrain.npy"
[current]
mode = "frozen"
duration = 100.0
snapshot_dt = 10.0
grid = 32
margin = 10.0
[[current.layers]]
z = {0.5 * depth}
background = [0.0, 0.0]
{auvs}
{"[planner]" if planner else ""}
{planner}
"""
        loaded = parse_scenario(text, base_dir=tmp_path)
        env = build_environment(loaded.scenario, terrain_heights=loaded.terrain_heights)
        return loaded.scenario, env

    return build
