"""The planner's resolution at scale (issue 12, point 3): "auto" samples and margin."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.planning.problem import fleet_settings, problem_from_scenario
from auvfleet.planning.resolution import path_resolution


def ramp_scene(terrain_scene, planner: str, length: float = 2000.0):
    """``length`` m of 5 m terrain cells in swells 20 m high and 200 m long (steepest slope
    0.1·π), one AUV along them."""
    x = np.arange(0.0, length + 1e-9, 5.0)
    gx, _ = np.meshgrid(x, np.arange(0.0, 200.0 + 1e-9, 5.0))
    auvs = f"""
[[auvs]]
name = "long"
start = [20.0, 100.0, 60.0]
goal = [{length - 20.0}, 100.0, 80.0]
"""
    heights = 10.0 + 10.0 * np.sin(2.0 * np.pi * gx / 200.0)
    return terrain_scene(heights, 5.0, 100.0, auvs, planner)


def test_auto_samples_follow_the_route_and_the_terrain_cell(terrain_scene):
    scenario, env = ramp_scene(terrain_scene, 'samples = "auto"\naltitude_margin = "auto"')
    res = path_resolution(scenario, env)
    straight = float(np.linalg.norm(np.subtract(scenario.auvs[0].goal, scenario.auvs[0].start)))
    # A sample per 5 m cell along 1.5 × the straight line, not the paper's 200.
    assert res.samples == int(np.ceil(1.5 * straight / 5.0))
    # What the seabed can rise in half a spacing at its steepest (0.1·π), above 0.5 m here.
    spacing = 1.5 * straight / (res.samples - 1)
    assert res.altitude_margin == pytest.approx(0.1 * np.pi * 0.5 * spacing, rel=0.03)
    assert res.altitude_margin > 0.5
    problem = problem_from_scenario(scenario, env)
    assert problem.model.n_samples == res.samples
    assert problem.settings.time_samples == res.samples


def test_numbers_are_used_as_given_and_auto_needs_the_environment(terrain_scene):
    scenario, env = ramp_scene(terrain_scene, "samples = 300\naltitude_margin = 2.5")
    res = path_resolution(scenario, env)
    assert (res.samples, res.altitude_margin, res.knots) == (300, 2.5, 10)
    auto, _ = ramp_scene(terrain_scene, 'samples = "auto"')
    with pytest.raises(ValueError, match="auto"):
        fleet_settings(auto)
    # A short route keeps the paper's 200.
    short, env_short = ramp_scene(terrain_scene, 'samples = "auto"', length=200.0)
    assert path_resolution(short, env_short).samples == 200
