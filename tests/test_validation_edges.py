"""The validator at the edges of its checks (issue 15 point 5): a closest approach between
grid times located where it happens, AUVs at rest or in formation, a mission of a single
instant, the time grid's ends, and the exact numbers the report gives a user.

The scene is the DWA margin tests' flat open water: seabed at z = 2 m, the domain
[0, 120] × [0, 80] × [0, 50] m, no current and no solids.
"""

from __future__ import annotations

import dataclasses
import itertools
import warnings
from types import SimpleNamespace

import numpy as np
import pytest

import auvfleet.validation as validation
from auvfleet.environment.build import build_environment
from auvfleet.scenario.load import parse_scenario
from auvfleet.validation.envelope import climb_ratio
from auvfleet.validation.separation import time_grid
from test_dwa_margins import SCENE
from test_validation import OPEN_WATER, open_water_env, straight


@pytest.fixture(scope="module")
def flat_env():
    return build_environment(parse_scenario(SCENE).scenario)


def _separations(report):
    return [v for v in report.violations if v.kind == "separation"]


# --- separation -------------------------------------------------------------------------------


def test_a_pass_between_grid_times_is_located_at_the_closest_approach(flat_env):
    # Head-on at 10 m/s each, 0.5 m apart laterally: at the grid times 0, 1, 2, 3 s they are
    # 60, 20, 20, 60 m apart; they pass at t = 1.5 s, x = 55 m, inside the second step.
    t = np.array([0.0, 3.0])
    a = np.array([[40.0, 30.0, 25.0], [70.0, 30.0, 25.0]])
    b = np.array([[70.0, 30.5, 25.0], [40.0, 30.5, 25.0]])
    report = validation.validate_trajectories(
        flat_env, [(t, a), (t, b)], ["a", "b"], 5.0, time_step=1.0
    )
    assert report.min_separation == pytest.approx(0.5, abs=1e-9)
    (v,) = _separations(report)
    assert (v.auv, v.other, v.count) == ("a", "b", 1)
    assert v.t == pytest.approx(1.5, abs=1e-9)
    np.testing.assert_allclose(v.position, (55.0, 30.0, 25.0), atol=1e-9)
    assert v.detail == "0.50 m from b (d_safe 5 m)"


def test_a_slow_pass_is_found_exactly(flat_env):
    # Relative motion of 0.8 m over the one grid step (less than a metre): closest 0.5 m.
    t = np.array([0.0, 2.0])
    a = np.array([[40.0, 30.0, 25.0], [40.4, 30.0, 25.0]])
    b = np.array([[40.4, 30.5, 25.0], [40.0, 30.5, 25.0]])
    report = validation.validate_trajectories(
        flat_env, [(t, a), (t, b)], ["a", "b"], 5.0, time_step=2.0
    )
    assert report.min_separation == pytest.approx(0.5, abs=1e-12)
    (v,) = _separations(report)
    assert v.t == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(v.position, (40.2, 30.0, 25.0), atol=1e-12)


def test_auvs_in_formation_too_close_are_one_violation_over_the_whole_run(flat_env):
    # The same velocity 3 m apart: no relative motion in any step, 3 m all along.
    t = np.array([0.0, 10.0])
    a = np.array([[20.0, 30.0, 25.0], [40.0, 30.0, 25.0]])
    b = a + np.array([0.0, 3.0, 0.0])
    report = validation.validate_trajectories(
        flat_env, [(t, a), (t, b)], ["a", "b"], 5.0, time_step=1.0
    )
    assert report.min_separation == pytest.approx(3.0, abs=1e-12)
    (v,) = _separations(report)
    assert v.count == 10  # every one of the ten steps
    assert not report.feasible
    # Side by side at 6 m: clear.
    wide = validation.validate_trajectories(
        flat_env, [(t, a), (t, a + np.array([0.0, 6.0, 0.0]))], ["a", "b"], 5.0, time_step=1.0
    )
    assert wide.feasible and wide.min_separation == pytest.approx(6.0, abs=1e-12)


def test_auvs_at_rest_too_close_at_a_single_instant(flat_env):
    # One time stamp each: the common time grid is that one instant.
    t = np.array([5.0])
    a, b = np.array([[30.0, 30.0, 25.0]]), np.array([[30.0, 33.0, 25.0]])
    report = validation.validate_trajectories(flat_env, [(t, a), (t, b)], ["a", "b"], 5.0)
    assert report.min_separation == pytest.approx(3.0, abs=1e-12)
    (v,) = _separations(report)
    assert (v.t, v.position, v.count, v.other) == (5.0, (30.0, 30.0, 25.0), 1, "b")
    clear = validation.validate_trajectories(flat_env, [(t, a), (t, b + 3.0)], ["a", "b"], 5.0)
    assert clear.feasible


def test_the_time_grid_spans_the_mission_in_equal_steps():
    np.testing.assert_array_equal(time_grid(0.0, 10.0, 2.0), [0.0, 2.0, 4.0, 6.0, 8.0, 10.0])
    # A span that is not a whole number of steps: the last step goes past the end, once.
    np.testing.assert_array_equal(time_grid(1.0, 2.1, 0.5), [1.0, 1.5, 2.0, 2.5])
    np.testing.assert_array_equal(time_grid(3.0, 3.0, 1.0), [3.0])
    np.testing.assert_array_equal(time_grid(3.0, 9.0, np.inf), [3.0])


def test_auvs_exactly_d_safe_apart_are_not_too_close(flat_env):
    # "Closer than d_safe" is a violation; exactly d_safe is the limit itself.
    t = np.array([0.0, 10.0])
    a = np.array([[20.0, 30.0, 25.0], [40.0, 30.0, 25.0]])
    report = validation.validate_trajectories(
        flat_env, [(t, a), (t, a + np.array([0.0, 5.0, 0.0]))], ["a", "b"], 5.0, time_step=1.0
    )
    assert report.min_separation == 5.0
    assert report.feasible


# --- the seabed and the altitude band -------------------------------------------------------


def test_a_track_on_the_seabed_or_at_the_bands_floor_is_not_below_it(flat_env):
    # The seabed is at z = 2 m exactly; the band's floor is 3 − 0.5 = 2.5 m above it.
    band = validation.Envelope(altitude_min=3.0, altitude_tolerance=0.5)
    t = np.array([0.0, 10.0, 20.0])
    for z, below_band, below_seabed in ((4.5, False, False), (4.49, True, False),
                                        (2.0, True, False), (1.99, True, True)):  # fmt: skip
        track = np.array([[30.0, 30.0, 10.0], [40.0, 30.0, z], [50.0, 30.0, 10.0]])
        report = validation.validate_trajectories(
            flat_env, [(t, track)], ["a"], 5.0, envelopes=[band]
        )
        kinds = report.counts()
        assert ("below_altitude_band" in kinds) == below_band, z
        assert ("below_seabed" in kinds) == below_seabed, z
        assert report.min_altitude == pytest.approx(z - 2.0, abs=1e-12)


def test_two_dips_below_the_seabed_one_sample_apart_are_two_violations(flat_env):
    # Below at x = 40 and x = 40.4 m, 10 cm above in between (samples 0.28 m apart).
    t = np.arange(5.0)
    track = np.array([[30.0, 30.0, 10.0], [40.0, 30.0, 1.9], [40.2, 30.0, 2.1],
                      [40.4, 30.0, 1.9], [50.0, 30.0, 10.0]])  # fmt: skip
    report = validation.validate_trajectories(flat_env, [(t, track)], ["a"], 5.0)
    dips = [v for v in report.violations if v.kind == "below_seabed"]
    assert [(v.t, v.count) for v in dips] == [(1.0, 1), (3.0, 1)]


# --- what a violation tells the user ----------------------------------------------------------


def test_a_track_out_through_the_surface_is_located_at_its_highest_and_says_how_far(flat_env):
    t = np.array([0.0, 10.0, 20.0])
    track = np.array([[30.0, 30.0, 40.0], [40.0, 30.0, 53.0], [50.0, 30.0, 40.0]])
    report = validation.validate_trajectories(flat_env, [(t, track)], ["a"], 5.0)
    (v,) = report.violations
    assert v.kind == "outside_domain"
    assert (v.t, v.position) == (10.0, (40.0, 30.0, 53.0))
    assert v.detail == "outside the domain by 3.00 m (z > z_max = 50 m)"
    # Out past two walls at once: the distance to the box's corner edge.
    corner = np.array([[100.0, 60.0, 30.0], [123.0, 84.0, 30.0], [100.0, 60.0, 30.0]])
    (v,) = validation.validate_trajectories(flat_env, [(t, corner)], ["a"], 5.0).violations
    assert v.detail == "outside the domain by 5.00 m (x > x_max = 120 m, y > y_max = 80 m)"


def test_a_current_stronger_than_the_auv_says_how_much_of_it_is_against_the_path():
    env = open_water_env(-2.0)  # 2 m/s towards −x, the path along +x
    report = validation.validate_fleet(env, [straight([20, 20, 30], [180, 20, 30])], [1.5],
                                       ["a"], 5.0)  # fmt: skip
    v = report.violations[0]
    assert v.kind == "current_infeasible"
    assert v.detail == (
        "current 2.00 m/s (-2.00 m/s along the path) leaves no forward ground speed at "
        "cruise speed 1.5 m/s"
    )


def test_a_current_that_leaves_exactly_no_ground_speed_is_infeasible():
    # Head-on at the AUV's own speed: v_g = −1.5 + sqrt(1.5² − 1.5² + 1.5²) = 0.
    env = open_water_env(-1.5)
    path = straight([20, 20, 30], [180, 20, 30])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # and no numpy warning on the way (0 m/s is no error)
        (v,) = validation.validate_fleet(env, [path], [1.5], ["a"], 5.0).violations
    assert v.kind == "current_infeasible"
    assert validation.validate_fleet(env, [path], [1.51], ["a"], 5.0).feasible


def test_a_cross_current_stronger_than_the_auv_is_infeasible_and_a_slow_auv_is_not():
    # 1.6 m/s across a path of an AUV at 1.5 m/s: no heading holds the line.
    env = open_water_env(1.6)
    across = straight([60, 10, 30], [60, 90, 30])
    (v,) = validation.validate_fleet(env, [across], [1.5], ["a"], 5.0).violations
    assert v.kind == "current_infeasible"
    # In still water an AUV slower than 1 m/s is feasible, at its own speed.
    still = open_water_env(0.0)
    report = validation.validate_fleet(still, [across], [0.5], ["a"], 5.0)
    assert report.feasible
    assert report.arrival_times["a"] == pytest.approx(80.0 / 0.5, rel=1e-9)
    assert report.time_step == pytest.approx(0.5 / 0.5)  # 0.5 m per step at its speed


def test_an_auv_whose_goal_is_its_start_arrives_at_once():
    env = open_water_env(0.3)
    stay = np.tile([60.0, 40.0, 30.0], (3, 1))
    report = validation.validate_fleet(env, [stay], [1.5], ["a"], 5.0)
    assert report.feasible and report.arrival_times["a"] == 0.0


def _drifting(points, t):
    """A current of 0.4 m/s along +x that turns to +y over the first 100 s [m/s]."""
    turn = np.clip(np.asarray(t, dtype=np.float64) / 100.0, 0.0, 1.0)[..., None]
    return np.zeros(np.shape(points)) + 0.4 * np.concatenate(
        [1.0 - turn, turn, np.zeros_like(turn)], axis=-1
    )


def _line(length=100.0, n=201):
    """Samples of a straight path along +x at z = 30 m."""
    x = np.linspace(0.0, length, n)
    return np.stack([x, np.zeros(n), np.full(n, 30.0)], axis=1)


def test_the_timing_reports_the_current_met_at_each_segments_start_time():
    env = SimpleNamespace(current=_drifting)
    points = _line()
    timing = validation.path_timing(env, points, 1.5)
    assert timing.converged
    met = _drifting(points[:-1], timing.t[:-1])
    np.testing.assert_array_equal(timing.current, met)
    e = np.array([1.0, 0.0, 0.0])
    np.testing.assert_allclose(timing.margin, validation.ground_speed(met, e, 1.5), rtol=1e-12)
    np.testing.assert_allclose(np.diff(timing.t), 0.5 / timing.margin, rtol=1e-9)
    with pytest.raises(dataclasses.FrozenInstanceError):
        timing.t = timing.t[:1]  # a timing cannot be changed after the fact


def test_the_timing_warns_at_the_callers_line_when_its_sweep_does_not_converge(monkeypatch):
    env = SimpleNamespace(current=_drifting)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        timing = validation.path_timing(env, _line(), 1.5)
    assert timing.converged
    monkeypatch.setattr(validation.timing, "_MAX_TIMING_ITER", 1)
    with pytest.warns(RuntimeWarning, match="did not converge") as caught:
        timing = validation.path_timing(env, _line(), 1.5)
    assert not timing.converged
    assert caught[0].filename == __file__


def test_the_timing_of_a_single_point_and_of_no_points():
    env = SimpleNamespace(current=_drifting)
    timing = validation.path_timing(env, [[1.0, 2.0, 3.0]], 1.5)
    assert timing.t.shape == (1,) and timing.t[0] == 0.0
    assert timing.current.shape == (0, 3) and timing.margin.shape == (0,)
    assert timing.converged
    assert validation.path_timing(env, np.zeros((0, 3)), 1.5).t.shape == (0,)
    # Two samples are one segment; a repeated sample is a zero-length one, given +inf.
    still = SimpleNamespace(current=lambda p, t: np.zeros(np.shape(p)))
    timing = validation.path_timing(still, [[0.0, 0.0, 30.0], [3.0, 0.0, 30.0]], 1.5)
    np.testing.assert_allclose(timing.t, [0.0, 2.0], rtol=1e-12)
    timing = validation.path_timing(still, [[0, 0, 30], [3, 0, 30], [3, 0, 30], [6, 0, 30]], 1.5)
    np.testing.assert_allclose(timing.t, [0.0, 2.0, 2.0, 4.0], rtol=1e-12)
    np.testing.assert_array_equal(timing.margin, [1.5, np.inf, 1.5])


def test_an_infeasible_stretch_is_timed_at_the_still_water_speed():
    # 2 m/s head-on against 1.5 m/s: no headway; the samples still get times, at V.
    env = SimpleNamespace(current=lambda p, t: np.full(np.shape(p), (-2.0, 0.0, 0.0)))
    timing = validation.path_timing(env, _line(), 1.5)
    np.testing.assert_allclose(timing.margin, -0.5, rtol=1e-12)
    assert timing.t[-1] == pytest.approx(100.0 / 1.5, rel=1e-12)


@pytest.mark.parametrize(
    ("current", "v_g"),
    [((-1.0, 0.0), 0.5),  # head-on, weaker than the AUV
     ((0.5, 1.5), 0.5)],  # across at exactly V: all of it spent crabbing, drifting on at 0.5
)  # fmt: skip
def test_a_slow_ground_speed_is_feasible_and_timed_at_that_speed(current, v_g):
    u, v = current
    text = OPEN_WATER.replace("background = [BG_U, 0.0]", f"background = [{u}, {v}]")
    env = build_environment(parse_scenario(text).scenario)
    report = validation.validate_fleet(env, [straight([20, 20, 30], [180, 20, 30])], [1.5],
                                       ["a"], 5.0)  # fmt: skip
    assert report.feasible
    assert report.arrival_times["a"] == pytest.approx(160.0 / v_g, rel=1e-9)


def test_ground_speed_of_many_tangents_at_once():
    e = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    c = np.array([[0.5, 1.5, 0.0], [0.5, 1.5, 0.0], [0.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    v_g = validation.ground_speed(c, e, np.array([1.5, 1.5, 0.5, 1.5]))
    # Across at exactly V: 0.5 on; with its 1.5 m/s: 1.5 + sqrt(1.5² − |c|² + 1.5²) = 1.5 + √2;
    # still water: V; across faster than V: no root.
    np.testing.assert_allclose(v_g[:3], [0.5, 1.5 + np.sqrt(2.0), 0.5], rtol=1e-12)
    assert np.isnan(v_g[3])


# --- the vehicle's envelope -------------------------------------------------------------------


def _s_climb():
    """Control points of a path that climbs 15 m over x = 40 … 60, steepest half way."""
    return np.array(
        [[20.0, 50.0, 20.0], [40.0, 50.0, 20.0], [50.0, 50.0, 27.5], [60.0, 50.0, 35.0],
         [80.0, 50.0, 35.0]]
    )  # fmt: skip


def test_a_path_exactly_at_the_envelopes_limits_is_flyable():
    env = open_water_env(0.0)
    cp = _s_climb()
    cp[2, 1] = 56.0  # and a turn
    measured = validation.validate_fleet(
        env, [cp], [1.5], ["a"], 5.0, envelopes=[validation.Envelope()]
    ).flyable["a"]
    limits = validation.Envelope(
        turn_radius=measured["min_turn_radius"], climb=measured["max_climb"]
    )
    report = validation.validate_fleet(
        env, [cp], [1.5], ["a"], 5.0, envelopes=[limits], unflyable_violations=True
    )
    assert report.feasible and report.flyable["a"]["ok"]
    tighter = validation.Envelope(
        turn_radius=measured["min_turn_radius"] * 1.001, climb=measured["max_climb"] * 0.999
    )
    report = validation.validate_fleet(
        env, [cp], [1.5], ["a"], 5.0, envelopes=[tighter], unflyable_violations=True
    )
    assert set(report.counts()) == {"turn_too_tight", "climb_too_steep"}


def test_a_climb_too_steep_is_located_at_its_steepest():
    env = open_water_env(0.0)
    spline = validation.path_spline(_s_climb())
    u, points = validation.dense_samples(spline, 0.5)
    climb = climb_ratio(spline, u)
    report = validation.validate_fleet(
        env, [_s_climb()], [1.5], ["a"], 5.0,
        envelopes=[validation.Envelope(climb=0.5)], unflyable_violations=True,
    )  # fmt: skip
    (v,) = report.violations
    assert v.kind == "climb_too_steep" and v.count == int(np.sum(climb > 0.5))
    np.testing.assert_array_equal(v.position, points[np.argmax(climb)])


# --- moving obstacles ---------------------------------------------------------------------------


def test_an_auv_holding_still_inside_a_sphere_holding_still_is_caught_all_along(flat_env):
    # Neither moves for 10 s, 2 m apart, radius 3 m: no relative motion in any step.
    t = np.array([0.0, 10.0])
    track = np.array([[20.0, 30.0, 25.0], [20.0, 30.0, 25.0]])
    beside = track + np.array([0.0, 2.0, 0.0])
    spheres = validation.ObstacleTracks(t, beside[:, None], [3.0], ["pod"])
    report = validation.validate_trajectories(
        flat_env, [(t, track)], ["a"], 5.0, time_step=1.0, obstacles=spheres
    )
    (v,) = report.violations
    assert (v.kind, v.other, v.t, v.position) == ("dynamic_obstacle", "pod", 0.0, (20, 30, 25))
    assert v.count == 10  # every step of the 1 s grid
    assert report.min_obstacle_distance == pytest.approx(-1.0, abs=1e-12)


def _static(point, t=(0.0, 10.0)):
    """A track holding still at ``point`` over the times ``t``."""
    t = np.asarray(t, dtype=np.float64)
    return t, np.tile(np.asarray(point, dtype=np.float64), (t.size, 1))


def _spheres(t, centres, radii, names):
    return validation.ObstacleTracks(np.asarray(t, float), np.asarray(centres, float), radii, names)


def test_an_auv_on_a_spheres_surface_is_not_inside_it(flat_env):
    t, track = _static([20.0, 30.0, 25.0])
    spheres = _spheres(t, (track + np.array([0.0, 3.0, 0.0]))[:, None], [3.0], ["pod"])
    report = validation.validate_trajectories(flat_env, [(t, track)], ["a"], 5.0, obstacles=spheres)
    assert report.feasible and report.min_obstacle_distance == 0.0


def test_an_auv_leaving_a_sphere_is_nearest_where_it_starts(flat_env):
    # Straight away from the centre, from 0.5 m outside the surface.
    t = np.array([0.0, 10.0])
    track = np.array([[20.0, 33.5, 25.0], [20.0, 43.5, 25.0]])
    spheres = _spheres(t, np.tile([20.0, 30.0, 25.0], (2, 1, 1)), [3.0], ["pod"])
    report = validation.validate_trajectories(flat_env, [(t, track)], ["a"], 5.0, obstacles=spheres)
    assert report.feasible
    assert report.min_obstacle_distance == pytest.approx(0.5, abs=1e-12)


@pytest.mark.parametrize("time_step", [3.0, 10.0])
def test_a_sphere_passing_an_auv_between_grid_times_says_where_both_were(flat_env, time_step):
    # The sphere runs along y = 32 m at 2 m/s past the AUV holding still at (30, 30, 25):
    # nearest at t = 5 s, inside a grid step ([3, 6] s, or the only one, [0, 10] s), 1 m
    # inside its surface.
    t, track = _static([30.0, 30.0, 25.0])
    spheres = _spheres(t, [[[20.0, 32.0, 25.0]], [[40.0, 32.0, 25.0]]], [3.0], ["pod"])
    report = validation.validate_trajectories(
        flat_env, [(t, track)], ["a"], 5.0, time_step=time_step, obstacles=spheres
    )
    (v,) = report.violations
    assert v.t == pytest.approx(5.0, abs=1e-12)
    assert v.position == (30.0, 30.0, 25.0)
    assert v.detail == (
        "inside moving obstacle 'pod' by 1.00 m (radius 3 m, centre at (30.0, 32.0, 25.0))"
    )
    assert report.min_obstacle_distance == pytest.approx(-1.0, abs=1e-12)


def test_every_auv_is_checked_even_after_one_outside_the_obstacles_time_span(flat_env):
    spheres = _spheres([20.0, 30.0], np.tile([50.0, 50.0, 25.0], (2, 1, 1)), [3.0], ["pod"])
    early = _static([50.0, 50.0, 25.0], (0.0, 10.0))  # would be inside, but before t = 20 s
    late = _static([50.0, 51.0, 25.0], (15.0, 25.0))
    report = validation.validate_trajectories(
        flat_env, [early, late], ["early", "late"], 0.5, obstacles=spheres
    )
    assert [(v.auv, v.kind) for v in report.violations] == [("late", "dynamic_obstacle")]


def test_no_moving_obstacles_check_nothing(flat_env):
    none = _spheres([0.0, 10.0], np.zeros((2, 0, 3)), np.zeros(0), ())
    report = validation.validate_trajectories(flat_env, [_static([20, 30, 25])], ["a"], 5.0,
                                              obstacles=none)  # fmt: skip
    assert report.feasible and report.min_obstacle_distance == np.inf


def test_an_auv_seen_at_a_single_instant_inside_a_sphere(flat_env):
    spheres = _spheres([0.0, 10.0], np.tile([20.0, 31.0, 25.0], (2, 1, 1)), [3.0], ["pod"])
    report = validation.validate_trajectories(
        flat_env, [_static([20.0, 30.0, 25.0], (5.0,))], ["a"], 5.0, obstacles=spheres
    )
    (v,) = report.violations
    assert (v.kind, v.t, v.count) == ("dynamic_obstacle", 5.0, 1)
    assert report.min_obstacle_distance == pytest.approx(-2.0, abs=1e-12)


@pytest.mark.parametrize("last", [False, True])
def test_a_jump_of_the_auvs_track_into_a_sphere_seen_at_that_instant_only(flat_env, last):
    # A position fix moves the AUV 1 m at t = 5 s, the one time the sphere was seen (and,
    # if ``last``, the track's last time): the jump is checked as swept, and ends 0.5 m inside.
    t = np.array([0.0, 5.0, 5.0, 10.0])
    track = np.array([[30.0, 20.0, 25.0], [30.0, 30.0, 25.0], [30.0, 31.0, 25.0],
                      [30.0, 20.0, 25.0]])  # fmt: skip
    if last:
        t, track = t[:3], track[:3]
    spheres = _spheres([5.0], [[[30.0, 33.0, 25.0]]], [2.5], ["pod"])
    report = validation.validate_trajectories(flat_env, [(t, track)], ["a"], 5.0, obstacles=spheres)
    (v,) = report.violations
    assert (v.kind, v.t, v.position) == ("dynamic_obstacle", 5.0, (30.0, 31.0, 25.0))
    assert v.count == 1  # the last half metre of the jump, swept once
    assert report.min_obstacle_distance == pytest.approx(-0.5, abs=1e-12)


def test_a_sphere_jumping_away_at_its_first_stamp_is_one_zero_length_step(flat_env):
    # Seen on the AUV at t = 0, then (same stamp) 10 m away, where it stays.
    t, track = _static([30.0, 30.0, 25.0])
    away = [30.0, 40.0, 25.0]
    spheres = _spheres([0.0, 0.0, 10.0], [[[30.0, 30.0, 25.0]], [away], [away]], [3.0], ["pod"])
    report = validation.validate_trajectories(
        flat_env, [(t, track)], ["a"], 5.0, time_step=1.0, obstacles=spheres
    )
    (v,) = report.violations
    assert (v.t, v.count) == (0.0, 1)
    assert report.min_obstacle_distance == pytest.approx(-3.0, abs=1e-12)


# --- the dense sampling -------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("length", "max_spacing"),
    [(90.0, None), (90.0, 0.5), (90.0, 0.2), (90.0, 1.3), (0.9, 0.1), (0.3, 0.5)],
)
def test_a_straight_path_is_sampled_in_equal_steps_just_inside_the_spacing(length, max_spacing):
    # Start and goal only (D = 0): the spline is the straight line, uniform in u. The
    # first pass places ceil(L / (0.9 s)) equal steps, and no refinement is needed.
    spline = validation.path_spline([[0.0, 0.0, 20.0], [length, 0.0, 20.0]])
    if max_spacing is None:
        u, points = validation.dense_samples(spline)
        max_spacing = 0.5  # the default
    else:
        u, points = validation.dense_samples(spline, max_spacing)
    n = int(np.ceil(length / (0.9 * max_spacing)))
    assert points.shape == (n + 1, 3) and u[0] == 0.0 and u[-1] == 1.0
    np.testing.assert_allclose(np.diff(points[:, 0]), length / n, rtol=1e-9)


@pytest.mark.parametrize("max_spacing", [0.3, 0.5, 1.0])
def test_a_bending_path_is_sampled_at_equal_arc_length_from_end_to_end(max_spacing):
    # Sharp bends in the first and the last spline interval, where an arc-length estimate
    # that skipped an end interval (or sampled it coarsely) would be short: the first pass
    # places ceil(L / (0.9 s)) steps of equal true arc length (to the 64-chord estimate's
    # accuracy) plus the three interior knots, and no refinement is needed.
    from scipy.integrate import quad

    spline = validation.path_spline(
        [[0, 0, 20], [4, 9, 20], [30, 10, 22], [60, -5, 20], [64, 4, 20]]
    )
    speed = spline.derivative()

    def arc(a: float, b: float) -> float:
        return quad(lambda v: np.linalg.norm(speed(v)), a, b, limit=200, epsabs=1e-12)[0]

    length = arc(0.0, 1.0)  # 92.73 m
    u, points = validation.dense_samples(spline, max_spacing)
    n = int(np.ceil(length / (0.9 * max_spacing)))
    assert points.shape == (n + 1 + 3, 3)
    at_knot = np.isin(u, spline.x)
    steps = np.array([arc(a, b) for a, b in itertools.pairwise(u)])
    between = steps[~(at_knot[:-1] | at_knot[1:])]
    np.testing.assert_allclose(between, length / n, rtol=0.01)


def test_the_refinement_splits_each_long_step_into_equal_pieces(monkeypatch):
    # A first pass 2.8 times too coarse: 65 steps of 90/65 = 1.38 m for 0.5 m, each split
    # into ceil(1.38 / 0.25) = 6 equal pieces (aimed at half the limit).
    monkeypatch.setattr(validation.sampling, "_FIRST_PASS_FRACTION", 2.8)
    spline = validation.path_spline([[0.0, 0.0, 20.0], [90.0, 0.0, 20.0]])
    _, points = validation.dense_samples(spline, 0.5)
    assert points.shape == (65 * 6 + 1, 3)
    np.testing.assert_allclose(np.diff(points[:, 0]), 90.0 / 390, rtol=1e-9)


def test_a_path_needs_a_start_and_a_goal():
    with pytest.raises(ValueError, match="at least 2 control points"):
        validation.path_spline([[0.0, 0.0, 20.0]])


@pytest.mark.parametrize("max_spacing", [0.0, -0.5, -1.0, np.inf, np.nan])
def test_a_spacing_that_is_not_a_positive_length_is_refused(max_spacing):
    spline = validation.path_spline([[0.0, 0.0, 20.0], [90.0, 0.0, 20.0]])
    with pytest.raises(ValueError, match="max_spacing must be positive"):
        validation.dense_samples(spline, max_spacing)


# --- the fleet's planned paths ----------------------------------------------------------------


def test_planned_paths_are_checked_from_the_start_of_the_mission():
    # Two AUVs leave 4 m apart at right angles: closer than d_safe only in the first second.
    env = open_water_env(0.0)
    paths = [straight([20, 20, 30], [180, 20, 30]), straight([20, 24, 30], [20, 90, 30])]
    report = validation.validate_fleet(env, paths, [1.5, 1.5], ["a", "b"], 5.0)
    (v,) = report.violations
    assert (v.kind, v.t, v.other) == ("separation", 0.0, "b")
    assert report.min_separation == pytest.approx(4.0, abs=1e-9)


def test_turns_between_grid_times_are_checked_where_they_happen(flat_env):
    # Grid times 0 and 10 s only. The sphere comes to the AUV and goes back between them
    # (its stamp at 5 s); then the AUV goes to a resting sphere and back (its sample at 5 s).
    # At both grid times each is where it started, 10 m off: only the turn meets.
    t3, t2 = np.array([0.0, 5.0, 10.0]), np.array([0.0, 10.0])
    far, near = [30.0, 40.0, 25.0], [30.0, 31.0, 25.0]
    auv = _static([30.0, 30.0, 25.0])
    there_and_back = _spheres(t3, [[far], [near], [far]], [2.0], ["pod"])
    report = validation.validate_trajectories(
        flat_env, [auv], ["a"], 5.0, time_step=10.0, obstacles=there_and_back
    )
    (v,) = report.violations
    assert v.t == 5.0 and report.min_obstacle_distance == pytest.approx(-1.0, abs=1e-12)
    resting = _spheres(t2, [[far], [far]], [2.0], ["pod"])
    visit = (t3, np.array([[30.0, 30.0, 25.0], [30.0, 39.0, 25.0], [30.0, 30.0, 25.0]]))
    report = validation.validate_trajectories(
        flat_env, [visit], ["a"], 5.0, time_step=10.0, obstacles=resting
    )
    (v,) = report.violations
    assert v.t == 5.0 and report.min_obstacle_distance == pytest.approx(-1.0, abs=1e-12)


def test_a_logged_track_is_checked_between_its_points_on_every_leg(small_env):
    # Three fixes; the second leg runs through 'sonar-1' (centre (60, 40), radius 8 m)
    # between fixes that are both clear of it.
    t = np.array([0.0, 10.0, 30.0])
    track = np.array([[45.0, 60.0, 30.0], [45.0, 40.0, 30.0], [75.0, 40.0, 30.0]])
    report = validation.validate_trajectories(small_env, [(t, track)], ["a"], 5.0)
    assert [v.kind for v in report.violations] == ["inside_solid"]
    assert report.sample_spacing <= 0.5


@pytest.fixture(scope="module")
def small_env(small_scenario_text):
    return build_environment(parse_scenario(small_scenario_text).scenario)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.inf, np.nan])
def test_spacings_and_time_steps_that_are_not_positive_lengths_are_refused(flat_env, bad):
    t, track = _static([20.0, 30.0, 25.0])
    with pytest.raises(ValueError, match="max_spacing must be positive"):
        validation.validate_trajectories(flat_env, [(t, track)], ["a"], 5.0, max_spacing=bad)
    with pytest.raises(ValueError, match="time_step must be positive"):
        validation.validate_trajectories(flat_env, [(t, track)], ["a"], 5.0, time_step=bad)


def test_no_trajectories_is_an_error_that_says_so(flat_env):
    with pytest.raises(ValueError, match="no trajectories to validate"):
        validation.validate_trajectories(flat_env, [], [], 5.0)


def test_the_validators_take_their_arguments_by_name_and_options_only_by_name(flat_env):
    cp = straight([20, 20, 30], [100, 20, 30])
    report = validation.validate_fleet(
        env=flat_env, control_points=[cp], speeds=[1.5], names=["a"], d_safe=5.0
    )
    assert report.feasible
    with pytest.raises(TypeError):
        validation.validate_fleet(flat_env, [cp], [1.5], ["a"], 5.0, 0.5)  # max_spacing


@pytest.mark.parametrize("d_safe", [-1.0, np.inf, np.nan])
def test_a_d_safe_that_is_not_a_distance_is_refused(flat_env, d_safe):
    with pytest.raises(ValueError, match="d_safe must be non-negative"):
        validation.validate_trajectories(flat_env, [_static([20, 30, 25])], ["a"], d_safe)


def test_the_time_step_of_slow_tracks_keeps_them_within_the_spacing(flat_env):
    # 0.4 m/s: 0.5 m per step is a step of 1.25 s.
    t = np.array([0.0, 50.0])
    track = np.array([[20.0, 30.0, 25.0], [40.0, 30.0, 25.0]])
    report = validation.validate_trajectories(flat_env, [(t, track)], ["a"], 5.0)
    assert report.time_step == pytest.approx(1.25, rel=1e-12)


# --- the validators' arguments and tracks -----------------------------------------------------


def test_validate_trajectories_takes_its_scene_by_name_and_its_options_only_by_name(flat_env):
    t, track = _static([30.0, 30.0, 25.0])
    report = validation.validate_trajectories(
        env=flat_env, trajectories=[(t, track)], names=["a"], d_safe=5.0, max_spacing=0.5
    )
    assert report.feasible
    with pytest.raises(TypeError):
        validation.validate_trajectories(flat_env, [(t, track)], ["a"], 5.0, 0.5)


def test_a_safety_distance_of_zero_is_accepted():
    env = open_water_env(0.0)
    paths = [straight([20, 20, 30], [180, 20, 30]), straight([20, 40, 30], [180, 40, 30])]
    report = validation.validate_fleet(env, paths, [1.5, 1.5], ["a", "b"], 0.0)
    assert report.feasible and report.min_separation == pytest.approx(20.0)


def test_no_paths_to_validate_is_refused_by_name():
    with pytest.raises(ValueError, match="no paths to validate"):
        validation.validate_fleet(open_water_env(0.0), [], [], [], 5.0)


@pytest.mark.parametrize(
    ("t", "points", "message"),
    [
        ([0.0, 1.0], [[30.0, 30.0, 25.0], [31.0, 30.0, np.nan]], "must be finite"),
        ([0.0, 1.0], [[30.0, 30.0], [31.0, 30.0]], r"need t \(N,\) and positions \(N, 3\)"),
        ([], np.zeros((0, 3)), r"need t \(N,\) and positions \(N, 3\)"),
    ],
)
def test_a_logged_track_must_be_finite_three_dimensional_and_not_empty(
    flat_env, t, points, message
):
    with pytest.raises(ValueError, match=message):
        validation.validate_trajectories(flat_env, [(t, points)], ["a"], 5.0)


def test_an_approach_within_the_last_sample_interval_of_a_plan_is_seen():
    # a ends 0.1 m from b, which holds still at its start: closer than d_safe = 0.2 m only
    # in the last 0.1 m of a's 90 m, inside its last sample interval (0.45 m). a is slow
    # (0.5 m/s) and c, elsewhere, fast (1.5 m/s), so the time grid's step (1/3 s) is much
    # shorter than a's last interval (0.9 s): the grid must run to the last arrival itself.
    env = open_water_env(0.0)
    a = straight([10, 50, 30], [100, 50, 30])
    b = np.array([[100.1, 50.0, 30.0], [100.1, 50.0, 30.0]])
    c = straight([20, 80, 30], [30, 80, 30])
    report = validation.validate_fleet(env, [a, b, c], [0.5, 1.5, 1.5], ["a", "b", "c"], 0.2)
    assert report.time_step == pytest.approx(0.5 / 1.5)
    assert report.min_separation == pytest.approx(0.1, abs=1e-9)
    assert _separations(report)


def test_a_logged_track_keeps_its_own_steps_when_they_are_short_enough(flat_env):
    # Logged at 0.3 m steps, within max_spacing = 0.5 m: nothing is inserted.
    t = np.arange(11) * 0.2
    track = np.stack([30.0 + 1.5 * t, np.full(11, 30.0), np.full(11, 25.0)], axis=1)
    report = validation.validate_trajectories(flat_env, [(t, track)], ["a"], 5.0, max_spacing=0.5)
    assert report.sample_spacing == pytest.approx(0.3)


def test_tracks_logged_faster_than_once_a_second_are_compared_on_a_grid_as_fine(flat_env):
    # Logged every 0.5 s at 1.5 m/s; a and b meet head-on (1 m apart across) 10 s in.
    t = np.arange(41) * 0.5
    x = 30.0 + 1.5 * t
    a = np.stack([x, np.full(41, 30.0), np.full(41, 25.0)], axis=1)
    b = np.stack([x[::-1], np.full(41, 31.0), np.full(41, 25.0)], axis=1)
    report = validation.validate_trajectories(flat_env, [(t, a), (t, b)], ["a", "b"], 5.0)
    assert report.min_separation == pytest.approx(1.0, abs=1e-6)
    assert report.time_step == pytest.approx(0.5 / 1.5)  # max_spacing / the fastest AUV
