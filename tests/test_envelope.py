"""The vehicle's envelope (issue 12): a plan is feasible only within the altitude band's
lower edge, and what the vehicle cannot fly at cruise speed is measured and reported."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from auvfleet.environment.build import build_environment
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario.load import parse_scenario
from auvfleet.validation import Envelope, validate_fleet, validate_trajectories
from auvfleet.validation.envelope import (
    climb_ratio,
    flyable_summary,
    path_spline_turns,
    turn_radius,
)
from test_validation import of_kind, open_water_env, straight

BAND = Envelope(altitude_min=3.0, altitude_tolerance=0.5, turn_radius=3.0, climb=1.0 / 3.0)


@pytest.fixture(scope="module")
def env():
    return open_water_env(0.0)


def _grazing(env, altitude: float) -> np.ndarray:
    """Control points of a straight path at ``altitude`` above the seabed at its middle."""
    mid = np.array([60.0, 20.0, 0.0])
    z = float(env.seabed(mid[None, :2])[0]) + altitude
    return np.array(
        [
            [20.0, 20.0, z + 10.0],
            [40.0, 20.0, z + 4.0],
            [60.0, 20.0, z],
            [80.0, 20.0, z + 4.0],
            [100.0, 20.0, z + 10.0],
        ]
    )


def test_a_plan_grazing_the_seabed_at_half_a_metre_is_infeasible(env):
    cp = _grazing(env, 0.5)
    report = validate_fleet(env, [cp], [1.5], ["a"], 5.0, envelopes=[BAND])
    band = of_kind(report, "below_altitude_band")
    assert not report.feasible and len(band) == 1
    assert band[0].position[2] - float(env.seabed(np.array(band[0].position[:2])[None])[0]) < 2.5
    assert report.altitude_tolerance == 0.5 and "tolerance 0.5 m" in report.summary()
    # Inside the tolerance (2.6 m above, band from 3 m) it is feasible; without an
    # envelope the band is not checked at all.
    ok = validate_fleet(env, [_grazing(env, 2.6)], [1.5], ["a"], 5.0, envelopes=[BAND])
    assert not of_kind(ok, "below_altitude_band")
    assert not of_kind(validate_fleet(env, [cp], [1.5], ["a"], 5.0), "below_altitude_band")


def test_an_executed_track_below_the_band_is_a_violation(env):
    t = np.linspace(0.0, 60.0, 61)
    x = 20.0 + 1.5 * t
    floor = env.seabed(np.column_stack([x, np.full_like(x, 20.0)]))
    track = np.column_stack([x, np.full_like(x, 20.0), floor + np.where(t > 30, 1.0, 6.0)])
    report = validate_trajectories(env, [(t, track)], ["a"], 5.0, envelopes=[BAND])
    (v,) = of_kind(report, "below_altitude_band")
    assert v.t > 30.0 and "tolerance 0.5 m" in v.detail


def test_a_loop_tighter_than_the_turning_radius_is_reported(env):
    # A horizontal circle of radius 2 m (the vehicle turns at 3 m at cruise speed).
    a = np.linspace(0.0, 2.0 * np.pi, 13)
    cp = np.column_stack([100.0 + 2.0 * np.cos(a), 20.0 + 2.0 * np.sin(a), np.full(a.size, 30.0)])
    cp[0] += [0.0, -10.0, 0.0]  # come in from the south, leave to the south
    cp[-1] += [0.0, -10.0, 0.0]
    report = validate_fleet(env, [cp], [1.5], ["a"], 5.0, envelopes=[BAND])
    fly = report.flyable["a"]
    assert not fly["ok"] and fly["min_turn_radius"] < 3.0 and fly["turn_radius_limit"] == 3.0
    assert not of_kind(report, "turn_too_tight")  # reported, not counted: opt-in
    strict = validate_fleet(
        env, [cp], [1.5], ["a"], 5.0, envelopes=[BAND], unflyable_violations=True
    )
    assert of_kind(strict, "turn_too_tight") and not strict.feasible
    # The analytic radius of a circle through the knots is about its radius.
    spline_r = path_spline_turns(cp)
    assert 1.5 < np.median(spline_r[np.isfinite(spline_r)][50:-50]) < 2.5


def test_a_straight_climb_steeper_than_the_vehicle_can_is_reported(env):
    cp = straight([20.0, 50.0, 15.0], [60.0, 50.0, 45.0])  # |dz/ds| = 0.6
    report = validate_fleet(
        env, [cp], [1.5], ["a"], 5.0, envelopes=[BAND], unflyable_violations=True
    )
    fly = report.flyable["a"]
    assert fly["max_climb"] == pytest.approx(0.6, abs=1e-9) and not fly["ok"]
    assert math.isinf(fly["min_turn_radius"])
    (v,) = of_kind(report, "climb_too_steep")
    assert "0.600" in v.detail
    gentle = validate_fleet(
        env, [straight([20.0, 50.0, 25.0], [100.0, 50.0, 35.0])], [1.5], ["a"], 5.0,
        envelopes=[BAND], unflyable_violations=True,
    )  # fmt: skip
    assert gentle.feasible and gentle.flyable["a"]["ok"]


def test_the_altitude_floor_stays_at_or_above_the_seabed_and_the_defaults_check_nothing():
    assert BAND.altitude_floor == 2.5
    # A tolerance wider than the band's lower edge: the floor is the seabed, not below it.
    assert Envelope(altitude_min=1.0, altitude_tolerance=3.0).altitude_floor == 0.0
    # Without a band, a finite tolerance alone asks nothing of the altitude.
    assert Envelope(altitude_tolerance=0.5).altitude_floor == 0.0
    default = Envelope()
    assert default == Envelope(0.0, math.inf, 0.0, math.inf) and default.altitude_floor == 0.0


def test_an_auvs_envelope_starts_at_its_bands_lower_edge():
    auv = SimpleNamespace(altitude=(3.0, 15.0), turn_radius=4.0, climb_limit=0.3)
    assert Envelope.of_auv(auv, 0.5) == Envelope(3.0, 0.5, 4.0, 0.3)
    assert Envelope.of_auv(auv, 0.5).altitude_floor == 2.5


def test_flyable_up_to_and_including_the_limits():
    limits = Envelope(turn_radius=3.0, climb=0.5)
    at_limits = flyable_summary(np.array([5.0, 3.0, np.inf]), np.array([0.1, 0.5]), limits)
    assert at_limits == {
        "min_turn_radius": 3.0,
        "turn_radius_limit": 3.0,
        "max_climb": 0.5,
        "climb_limit": 0.5,
        "ok": True,
    }
    assert not flyable_summary(np.array([2.999]), np.array([0.0]), limits)["ok"]
    assert not flyable_summary(np.array([5.0]), np.array([0.501]), limits)["ok"]
    nothing = flyable_summary(np.zeros(0), np.zeros(0), limits)
    assert math.isinf(nothing["min_turn_radius"]) and nothing["max_climb"] == 0.0
    assert nothing["ok"]
    # The default envelope flies anything.
    assert flyable_summary(np.array([0.01]), np.array([1.0]), Envelope())["ok"]
    with pytest.raises(AttributeError):
        limits.climb = 1.0  # frozen: one AUV's limits cannot drift during a check


def test_turn_radius_and_climb_are_exact_on_a_helix():
    """A helix of radius 40 m rising 10 m per radian turns at 40 m and climbs at
    10 / hypot(40, 10) everywhere, whichever way its tangent points."""
    from scipy.interpolate import CubicSpline

    theta = np.linspace(0.0, 4.0 * np.pi, 97)
    helix = np.column_stack([40.0 * np.cos(theta), 40.0 * np.sin(theta), 10.0 * theta])
    spline = CubicSpline(theta, helix, axis=0)
    u = np.linspace(1.0, 4.0 * np.pi - 1.0, 200)
    np.testing.assert_allclose(turn_radius(spline, u), 40.0, rtol=2e-3)
    np.testing.assert_allclose(climb_ratio(spline, u), 10.0 / math.hypot(40.0, 10.0), rtol=2e-3)
    # The same helix traced slowly (|p'| = 0.04 m per unit of u): the same geometry.
    slow = CubicSpline(1000.0 * theta, helix, axis=0)
    np.testing.assert_allclose(turn_radius(slow, 1000.0 * u), 40.0, rtol=2e-3)
    climb = 10.0 / math.hypot(40.0, 10.0)
    np.testing.assert_allclose(climb_ratio(slow, 1000.0 * u), climb, rtol=2e-3)
    # A straight vertical climb has no horizontal turn, and climbs at 1.
    vertical = CubicSpline([0.0, 1.0], [[5.0, 5.0, 0.0], [5.0, 5.0, 9.0]], axis=0)
    assert np.isposinf(turn_radius(vertical, u / u.max())).all()
    np.testing.assert_allclose(climb_ratio(vertical, u / u.max()), 1.0)
    # A vehicle holding its position neither climbs nor turns.
    still = CubicSpline([0.0, 1.0], [[5.0, 5.0, 3.0], [5.0, 5.0, 3.0]], axis=0)
    np.testing.assert_array_equal(climb_ratio(still, u / u.max()), 0.0)
    assert np.isposinf(turn_radius(still, u / u.max())).all()


def test_path_spline_turns_covers_the_whole_path():
    # A quarter turn of radius 5 m, 90 m straight on, and another quarter turn.
    a = np.linspace(0.0, np.pi / 2.0, 5)
    first = np.column_stack([5.0 * np.sin(a), 5.0 - 5.0 * np.cos(a), np.zeros(a.size)])
    straight_on = np.column_stack([np.full(10, 5.0), np.linspace(15.0, 105.0, 10), np.zeros(10)])
    last = np.column_stack([10.0 - 5.0 * np.cos(a), 110.0 + 5.0 * np.sin(a), np.zeros(a.size)])
    cp = np.concatenate([first, straight_on, last])
    radius = path_spline_turns(cp, n=501)
    assert radius.shape == (501,) and path_spline_turns(cp).shape == (2001,)
    assert radius[:30].min() < 10.0  # the first turn
    assert radius[200:300].min() > 50.0  # the straight
    assert radius[-30:].min() < 10.0  # the last turn


HILL = """
name = "hill"
seed = 1

[domain]
x = [0.0, 200.0]
y = [0.0, 100.0]
z = [0.0, 60.0]

[terrain]
resolution = 2.0

[terrain.procedural]
amplitude = 0.5
scale = 10.0
offset = 4.0
noise_std = 0.1
noise_length = 4.0
roughness_std = 0.0

[[seamounts]]
center = [100.0, 50.0]
height = 25.0
sigma = [12.0, 30.0]

[current]
mode = "frozen"
duration = 300.0
snapshot_dt = 10.0
grid = 32
margin = 10.0

[[current.layers]]
z = 30.0
background = [0.0, 0.0]

[planner]
particles = 40
iterations = 40
ENFORCE

[[auvs]]
name = "a"
start = [10.0, 50.0, 20.0]
goal = [190.0, 50.0, 20.0]
"""


def test_the_planner_keeps_to_the_band_and_if_asked_to_the_turn_and_climb():
    # A ridge across the route: straight over it the path climbs 25 m within ~25 m, far
    # steeper than the vehicle's 1/3 at cruise speed.
    for enforce in (False, True):
        text = HILL.replace("ENFORCE", f"enforce_flyability = {str(enforce).lower()}")
        scenario = parse_scenario(text).scenario
        env = build_environment(scenario)
        plan = plan_fleet(scenario, env, algorithm="imopso", seed=0)
        assert plan.feasible, plan.validation.summary()
        assert plan.validation.min_altitude >= 3.0 - 0.5
        fly = plan.validation.flyable["a"]
        if enforce:
            assert fly["ok"], fly
            assert plan.metrics["flyable"]
