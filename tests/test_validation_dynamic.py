"""The validator's check of executed tracks against moving obstacles (spheres)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvfleet.environment.build import build_environment
from auvfleet.scenario.load import parse_scenario
from auvfleet.validation import (
    KINDS,
    ObstacleTracks,
    ValidationReport,
    Violation,
    validate_trajectories,
)

# The AUV runs along y = 65, z = 30 through the small scene, clear of its solids, the
# seabed and the box: x = X0 + U t. A sphere crosses its path along +y at x = X_CROSS,
# DELTA seconds after the AUV passes there: y = Y + W (t − T_CROSS − DELTA).
X0, Y, Z = 5.0, 65.0, 30.0
U, W = 1.5, 2.0  # [m/s]
T_END = 60.0  # the AUV reaches x = 95
X_CROSS = 50.0
T_CROSS = (X_CROSS - X0) / U  # 30 s
RADIUS = 3.0


@pytest.fixture(scope="module")
def small_env(small_scenario_text):
    return build_environment(parse_scenario(small_scenario_text).scenario)


def auv_track(t_end: float = T_END, n: int = 13, speed: float = U):
    """The AUV's logged track, ``n`` time stamps on [0, t_end]."""
    t = np.linspace(0.0, t_end, n)
    return t, np.stack([X0 + speed * t, np.full_like(t, Y), np.full_like(t, Z)], axis=1)


def crossing(delta: float, t: np.ndarray, speed: float = W, x: float = X_CROSS):
    """Centres (T, 3) of a sphere crossing the AUV's path at x, delta s after the AUV."""
    t_at = (x - X0) / U + delta
    return np.stack([np.full_like(t, x), Y + speed * (t - t_at), np.full_like(t, Z)], axis=1)


def closest_approach(delta: float) -> tuple[float, float]:
    """Time and centre distance of the closest approach: the relative position is
    (U s, −W (s − delta)) with s = t − T_CROSS."""
    s = W**2 * delta / (U**2 + W**2)
    return T_CROSS + s, U * W * abs(delta) / math.hypot(U, W)


def of_kind(report: ValidationReport, kind: str) -> list[Violation]:
    return [v for v in report.violations if v.kind == kind]


def test_kinds_keep_their_order_and_add_dynamic_obstacle():
    assert KINDS[:6] == (
        "below_seabed",
        "inside_solid",
        "outside_domain",
        "current_infeasible",
        "separation",
        "dynamic_obstacle",
    )
    # The vehicle's envelope (issue 12) comes after: names are a public interface.
    assert KINDS[6:] == ("below_altitude_band", "turn_too_tight", "climb_too_steep")


def test_auv_crossing_a_moving_sphere_is_caught_at_the_encounter(small_env):
    t, p = auv_track()
    t_obs = np.arange(0.0, T_END + 1e-9, 2.0)
    delta = 2.0  # closest approach 2.4 m from the centre: 0.6 m inside
    t_min, d_min = closest_approach(delta)
    assert d_min < RADIUS
    centres = np.stack(
        [
            np.tile([50.0, 10.0, 30.0], (t_obs.size, 1)),  # 'eel' stays far from the path
            crossing(delta, t_obs),
        ],
        axis=1,
    )
    obstacles = ObstacleTracks(t_obs, centres, [2.0, RADIUS], ["eel", "fish"])
    plain = validate_trajectories(small_env, [(t, p)], ["a"], 5.0)
    assert plain.feasible and plain.min_obstacle_distance == math.inf
    report = validate_trajectories(small_env, [(t, p)], ["a"], 5.0, obstacles=obstacles)
    assert not report.feasible
    [v] = report.violations  # nothing else is wrong with this track
    assert v.kind == "dynamic_obstacle" and v.auv == "a" and v.other == "fish"
    assert "'fish'" in v.detail
    assert v.t == pytest.approx(t_min, abs=1e-6)
    np.testing.assert_allclose(v.position, [X0 + U * t_min, Y, Z], atol=1e-6)
    assert report.min_obstacle_distance == pytest.approx(d_min - RADIUS, abs=1e-6)
    # The distance is sqrt(d_min² + (U² + W²)(t − t_min)²): inside for a window of
    # 2 sqrt(R² − d_min²) / hypot(U, W), one run of the checked steps touching it (steps
    # of at most time_step; samples, stamps and grid times may interleave).
    window = 2 * math.sqrt(RADIUS**2 - d_min**2) / math.hypot(U, W)
    assert window / report.time_step <= v.count <= 2 * (window / report.time_step + 2)
    assert v.to_dict()["other"] == "fish"
    assert "moving-obstacle distance" in report.summary()
    # The same track as a plain (t, positions, radii, names) tuple gives the same report.
    as_tuple = (t_obs, centres, [2.0, RADIUS], ("eel", "fish"))
    again = validate_trajectories(small_env, [(t, p)], ["a"], 5.0, obstacles=as_tuple)
    assert again.violations == report.violations


def test_sphere_passing_later_is_clear_with_the_exact_least_distance(small_env):
    t, p = auv_track()
    t_obs = np.arange(0.0, T_END + 1e-9, 2.0)
    delta = 5.0  # closest approach 6 m from the centre: 3 m beyond the surface
    _, d_min = closest_approach(delta)
    assert d_min == pytest.approx(RADIUS + 3.0)
    obstacles = ObstacleTracks(t_obs, crossing(delta, t_obs)[:, None, :], [RADIUS], ["fish"])
    report = validate_trajectories(small_env, [(t, p)], ["a"], 5.0, obstacles=obstacles)
    assert report.feasible and of_kind(report, "dynamic_obstacle") == []
    # The closest approach within each step is exact for tracks linear between stamps.
    assert report.min_obstacle_distance == pytest.approx(d_min - RADIUS, abs=1e-6)


def test_fast_crossing_between_two_coarse_samples_is_caught(small_env):
    # The AUV is logged twice, 20 s apart; a fast sphere (100 m/s, radius 1 m) crosses its
    # path at t = 10.05 s, inside it for about 0.02 s only: between any two checked times.
    speed, t_cross, radius = 4.5, 10.05, 1.0
    t = np.array([0.0, 20.0])
    p = np.array([[X0, Y, Z], [X0 + speed * 20.0, Y, Z]])
    x = X0 + speed * t_cross
    t_obs = np.array([0.0, 20.0])
    centres = np.stack([np.full(2, x), Y + 100.0 * (t_obs - t_cross), np.full(2, Z)], axis=1)
    obstacles = ObstacleTracks(t_obs, centres[:, None, :], [radius], ["dart"])
    report = validate_trajectories(small_env, [(t, p)], ["a"], 5.0, obstacles=obstacles)
    # Sampled only at the densified track's times (0.5 m apart), it is never inside.
    ts = np.linspace(0.0, 20.0, 181)
    at_samples = np.hypot(speed * (ts - t_cross), 100.0 * (ts - t_cross))
    assert at_samples.min() > 4 * radius
    assert 2 * radius / math.hypot(speed, 100.0) < report.time_step
    [v] = report.violations
    assert v.kind == "dynamic_obstacle" and v.other == "dart" and v.auv == "a"
    assert v.t == pytest.approx(t_cross, abs=1e-6)
    np.testing.assert_allclose(v.position, [x, Y, Z], atol=1e-6)
    assert report.min_obstacle_distance == pytest.approx(-radius, abs=1e-6)


def test_obstacles_are_not_extrapolated_outside_their_time_span(small_env):
    t, p = auv_track()
    t_obs = np.array([0.0, 10.0, 20.0])
    # 'rock' sits at (80, 65, 30), where the AUV passes at t = 50 s; 'fish' would cross
    # its path at t = 30 s if its track went on. Both tracks stop at t = 20 s.
    rock = np.tile([X0 + U * 50.0, Y, Z], (t_obs.size, 1))
    centres = np.stack([rock, crossing(0.0, t_obs)], axis=1)
    early = ObstacleTracks(t_obs, centres, [RADIUS, RADIUS], ["rock", "fish"])
    report = validate_trajectories(small_env, [(t, p)], ["a"], 5.0, obstacles=early)
    assert report.feasible
    # Over [0, 20] s the fish comes closest at t = 20 s: 2.5 m/s × 10 s from the centre.
    assert report.min_obstacle_distance == pytest.approx(math.hypot(U, W) * 10 - RADIUS)
    # The same obstacles' track over [20, 60] s catches both.
    t_late = np.array([20.0, 40.0, 60.0])
    late = ObstacleTracks(
        t_late,
        np.stack([np.tile(rock[0], (3, 1)), crossing(0.0, t_late)], axis=1),
        [RADIUS, RADIUS],
        ["rock", "fish"],
    )
    caught = validate_trajectories(small_env, [(t, p)], ["a"], 5.0, obstacles=late)
    assert [(v.other, round(v.t, 6)) for v in caught.violations] == [
        ("fish", T_CROSS),
        ("rock", 50.0),
    ]
    # An obstacles' track that ends before the AUV's starts is never checked.
    before = ObstacleTracks(t_obs - 100.0, centres, [RADIUS, RADIUS], ["rock", "fish"])
    none = validate_trajectories(small_env, [(t, p)], ["a"], 5.0, obstacles=before)
    assert none.feasible and none.min_obstacle_distance == math.inf


def _good():
    t = np.array([0.0, 1.0, 2.0])
    return {"t": t, "positions": np.zeros((3, 2, 3)), "radii": [1.0, 2.0], "names": ["a", "b"]}


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("positions", np.zeros((3, 2, 2)), r"obstacles\.positions.*shape"),
        ("positions", np.zeros((4, 2, 3)), r"obstacles\.positions.*shape"),
        ("positions", np.full((3, 2, 3), np.nan), r"obstacles\.positions.*finite"),
        ("t", np.array([0.0, np.nan, 2.0]), r"obstacles\.t.*finite"),
        ("t", np.array([0.0, 2.0, 1.0]), r"obstacles\.t.*non-decreasing"),
        ("radii", [1.0, -2.0], r"obstacles\.radii.*positive"),
        ("radii", [1.0, 2.0, 3.0], r"obstacles\.radii.*shape"),
        ("names", ["a"], r"obstacles\.names.*N = 2"),
        ("names", ["a", "a"], r"obstacles\.names.*unique"),
    ],
)
def test_bad_obstacle_tracks_are_rejected_naming_the_field(small_env, field, value, match):
    args = _good() | {field: value}
    with pytest.raises(ValueError, match=match):
        ObstacleTracks(**args)
    # The same through validate_trajectories, given as a tuple.
    t, p = auv_track()
    as_tuple = (args["t"], args["positions"], args["radii"], args["names"])
    with pytest.raises(ValueError, match=match):
        validate_trajectories(small_env, [(t, p)], ["a"], 5.0, obstacles=as_tuple)


def test_obstacle_tracks_copy_their_inputs(small_env):
    args = _good()
    tracks = ObstacleTracks(**args)
    assert args["t"].flags.writeable  # the caller's array is left alone
    assert not tracks.positions.flags.writeable and tracks.names == ("a", "b")
    with pytest.raises(ValueError, match="obstacles must be"):
        validate_trajectories(small_env, [auv_track()], ["a"], 5.0, obstacles=object())
