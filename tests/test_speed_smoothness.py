"""The DWA holds the cruise speed instead of chattering (issue 14: the speed jumped between
1.5 and 1.75 m/s, with spikes to 2.0, every few seconds)."""

from __future__ import annotations

import numpy as np
import pytest

from auvfleet.mission.simulate import run_mission
from test_mission import auv, build, open_water, straight_plan


@pytest.mark.parametrize("background", [(0.0, 0.0), (0.0, 0.4)])
def test_speed_holds_the_cruise_speed_on_open_water(background):
    scenario, env = build(
        open_water(auv("a", (10.0, 20.0, 25.0), (110.0, 60.0, 25.0)), background=background)
    )
    result = run_mission(scenario, env, straight_plan(scenario), seed=0)
    assert result.reached == {"a": True}
    cruise = scenario.auvs[0].speed
    v = result.trace.speeds[result.trace.active[:, 0], 0]
    under_way = v[8:]  # after accelerating from rest (0.25 m/s per step)
    # Before the fix: 102 changes of speed in 128 steps, up to 2.0 m/s.
    changes = int((np.abs(np.diff(under_way)) > 1e-9).sum())
    assert changes <= 4
    assert under_way.max() <= cruise + 1e-9
    assert np.median(under_way) == pytest.approx(cruise)
