"""The DWA holds the cruise speed instead of chattering (issue 14: the speed jumped between
1.5 and 1.75 m/s, with spikes to 2.0, every few seconds)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from auvfleet.mission.metrics import speed_changes
from auvfleet.mission.simulate import run_mission
from test_mission import PlannedPath, auv, build, open_water, straight_plan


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


def _profile_plan(scenario, start_x: float, end_x: float, slope: float, samples: int = 400):
    """Level, then up at ``slope`` (Δz/Δx) from ``start_x`` to ``end_x`` [m], then level."""
    a = scenario.auvs[0]
    s, g = np.array(a.start), np.array(a.goal)
    x = np.linspace(s[0], g[0], samples)
    z = s[2] + slope * (np.clip(x, start_x, end_x) - start_x)
    points = np.stack([x, np.full_like(x, s[1]), z], axis=-1)
    arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]
    return SimpleNamespace(paths=[PlannedPath(a.name, points[1:-1:20], points, arc / a.speed)])


def test_speed_holds_on_a_steep_climb_past_every_local_goal():
    """A climb a little steeper (0.4) than the vehicle follows at cruise (w_max/V = 0.33).

    The reference speed of the energy term was w_max·Δh/Δz to the local goal alone. The
    vehicle lags the path's depth on such a stretch, and Δh shrinks as it nears each
    segmentation point: it slowed to 1.0 m/s before every one and sped up after it (10
    changes of speed in 60 m). It now counts the reach beyond a goal the path goes on from,
    and keeps its speed with a bounded lag."""
    scenario, env = build(open_water(auv("a", (10.0, 40.0, 12.0), (110.0, 40.0, 36.0))))
    result = run_mission(scenario, env, _profile_plan(scenario, 30.0, 90.0, 0.4), seed=0)
    assert result.reached == {"a": True}
    cruise = scenario.auvs[0].speed
    active = result.trace.active[:, 0]
    v = result.trace.speeds[active, 0]
    far = np.linalg.norm(result.trace.positions[active, 0] - scenario.auvs[0].goal, axis=1)
    # After accelerating from rest, before the approach to the last local goal (where it
    # slows to arrive).
    under_way = v[8:][far[8:] > 2.0 * scenario.mission.segment_spacing]
    changes = int((np.abs(np.diff(under_way)) > 1e-9).sum())
    assert changes <= 2
    assert under_way.min() >= cruise - 1e-9
    assert result.metrics["max_deviation"] < 4.0


def test_speed_changes_counts_the_steps_and_those_undone_soon():
    """Up, down at the next step (undone), down again two steps later (not undone: the
    same way), up two steps after that (undone), then held: 4 changes, 2 undone within
    two steps; with ``within=1`` only the first is undone."""
    v = np.array([1.5, 1.5, 1.75, 1.5, 1.5, 1.25, 1.25, 1.5, 1.5, 1.5])
    assert speed_changes(v) == (4, 2)
    assert speed_changes(v, within=1) == (4, 1)
    assert speed_changes(np.full(6, 1.5)) == (0, 0)


@pytest.mark.parametrize("follower_speed", [1.6, 1.8])
def test_speed_is_steady_ahead_of_a_faster_auv_it_gives_way_to(follower_speed):
    """The default mission's auv-1 alternated 1.75 / 2.0 m/s for 6 s ahead of a faster AUV
    with priority (more route left) 8 m behind it: §5.4's cooperative window lets the
    yielding vehicle not close in on it, so it must keep above the other's speed.

    Two causes, one per case. At 1.6 m/s behind: the candidates' speeds were a_max·Δt =
    0.25 m/s apart and holding the speed was not one of them, so the vehicle went to 1.75
    (admissible), then towards 1.5 (admissible for one step at 1.75's distance), then back
    (61 changes of speed in 73 steps). At 1.8 m/s: the vehicle that had pulled away to the
    band's edge (2·d_safe) slowed to cruise outside it and sped up inside it (65 changes);
    the band now has a hysteresis. (The window kept where the target is held, the third
    cause, has its test in test_dwa_admissibility.py.)"""
    lead = auv("lead", (30.0, 40.0, 25.0), (110.0, 40.0, 25.0))
    follower = auv("follower", (21.0, 40.0, 25.0), (104.0, 44.0, 25.0))
    follower += f"speed = {follower_speed}\n"
    scenario, env = build(open_water(lead + follower, mission="max_departure_delay = 0.0"))
    result = run_mission(scenario, env, straight_plan(scenario), seed=0)
    assert result.reached == {"lead": True, "follower": True}
    assert result.collisions == []
    assert result.metrics["min_separation"] >= scenario.safety.d_safe
    active = result.trace.active[:, 0]
    v = result.trace.speeds[active, 0]
    far = np.linalg.norm(result.trace.positions[active, 0] - scenario.auvs[0].goal, axis=1)
    under_way = v[8:][far[8:] > 2.0 * scenario.mission.segment_spacing]
    # Before: 55–61 changes of speed in these ~55 steps, nearly all of them undone at the
    # next step. Now two: the follower's own speed wavers (it keeps its distance too), and
    # at 1.8 m/s the least speed that keeps the window can sit between the candidates'
    # 1.75 and 2.0, which it steps over and back once.
    changes, undone = speed_changes(under_way)
    assert changes <= 4
    assert undone <= 1
