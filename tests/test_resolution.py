"""The planner's resolution at scale (issue 12, point 3): "auto" samples and margin."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.environment.build import build_environment
from auvfleet.planning.problem import fleet_settings, problem_from_scenario
from auvfleet.planning.resolution import path_resolution
from auvfleet.scenario.load import parse_scenario


def ramp_scene(tmp_path, planner: str, length: float = 2000.0):
    """``length`` m of 5 m terrain cells rising 1 m per 10 m eastwards (slope 0.1), one
    AUV along it."""
    x = np.arange(0.0, length + 1e-9, 5.0)
    y = np.arange(0.0, 200.0 + 1e-9, 5.0)
    gx, _ = np.meshgrid(x, y)
    np.save(tmp_path / "ramp.npy", 0.1 * gx * 40.0 / length)
    text = f"""
name = "ramp"
[domain]
x = [0.0, {length}]
y = [0.0, 200.0]
z = [0.0, 100.0]
[terrain]
resolution = 5.0
file = "ramp.npy"
[current]
mode = "frozen"
duration = 100.0
snapshot_dt = 10.0
grid = 32
margin = 10.0
[[current.layers]]
z = 50.0
background = [0.0, 0.0]
[[auvs]]
name = "long"
start = [20.0, 100.0, 60.0]
goal = [{length - 20.0}, 100.0, 80.0]
[planner]
{planner}
"""
    loaded = parse_scenario(text, base_dir=tmp_path)
    return loaded.scenario, build_environment(
        loaded.scenario, terrain_heights=loaded.terrain_heights
    )


def test_auto_samples_follow_the_route_and_the_terrain_cell(tmp_path):
    scenario, env = ramp_scene(tmp_path, 'samples = "auto"\naltitude_margin = "auto"')
    res = path_resolution(scenario, env)
    straight = float(np.linalg.norm(np.subtract(scenario.auvs[0].goal, scenario.auvs[0].start)))
    # A sample per 5 m cell along 1.5 × the straight line, not the paper's 200.
    assert res.samples == int(np.ceil(1.5 * straight / 5.0))
    # The seabed rises 0.1 × 2 m ... above both samples of a spacing: at least 0.5 m.
    spacing = 1.5 * straight / (res.samples - 1)
    assert res.altitude_margin == pytest.approx(max(0.5, 0.02 * 0.5 * spacing), rel=0.05)
    problem = problem_from_scenario(scenario, env)
    assert problem.model.n_samples == res.samples
    assert problem.settings.time_samples == res.samples


def test_numbers_are_used_as_given_and_auto_needs_the_environment(tmp_path):
    scenario, env = ramp_scene(tmp_path, "samples = 300\naltitude_margin = 2.5")
    res = path_resolution(scenario, env)
    assert (res.samples, res.altitude_margin, res.knots) == (300, 2.5, 10)
    auto, _ = ramp_scene(tmp_path, 'samples = "auto"')
    with pytest.raises(ValueError, match="auto"):
        fleet_settings(auto)
    # A short route keeps the paper's 200.
    short, env_short = ramp_scene(tmp_path, 'samples = "auto"', length=200.0)
    assert path_resolution(short, env_short).samples == 200
