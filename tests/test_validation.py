"""The independent path validator: planted violations of every kind, and a known-safe path."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from auvfleet.environment.build import build_environment
from auvfleet.scenario.load import parse_scenario
from auvfleet.validation import (
    KINDS,
    ValidationReport,
    Violation,
    dense_samples,
    ground_speed,
    path_spline,
    path_timing,
    validate_fleet,
    validate_trajectories,
)

# Open water: a nearly flat seabed (below z = 12 m), one short post, and a uniform
# background current in a single layer, so ground speeds can be computed by hand.
OPEN_WATER = """\
name = "open"
seed = 3

[domain]
x = [0.0, 200.0]
y = [0.0, 100.0]
z = [0.0, 50.0]

[terrain]
resolution = 2.0

[terrain.procedural]
amplitude = 1.0
scale = 10.0
offset = 5.0
noise_std = 0.3
noise_length = 4.0
roughness_std = 0.1

[[cylinders]]
name = "post"
center = [100.0, 50.0]
radius = 5.0
height = 20.0

[current]
mode = "frozen"
duration = 400.0
snapshot_dt = 10.0
grid = 32
margin = 10.0

[[current.layers]]
z = 25.0
background = [BG_U, 0.0]

[[auvs]]
name = "a"
start = [10.0, 10.0, 30.0]
goal = [190.0, 90.0, 30.0]
"""

BACKGROUND = 0.2  # [m/s] along +x


def open_water_env(background: float):
    text = OPEN_WATER.replace("BG_U", repr(background))
    return build_environment(parse_scenario(text).scenario)


@pytest.fixture(scope="module")
def small_env(small_scenario_text):
    return build_environment(parse_scenario(small_scenario_text).scenario)


@pytest.fixture(scope="module")
def open_env():
    return open_water_env(BACKGROUND)


def straight(a, b, knots: int = 4) -> np.ndarray:
    """Control points evenly spaced on a segment: the spline is that segment, uniform in u."""
    return np.linspace(np.asarray(a, float), np.asarray(b, float), knots + 2)


def of_kind(report: ValidationReport, kind: str) -> list[Violation]:
    return [v for v in report.violations if v.kind == kind]


# --- the path model ---------------------------------------------------------------------------


def test_spline_is_scipys_not_a_knot_spline_through_every_control_point():
    rng = np.random.default_rng(1)
    cp = rng.uniform([0, 0, 10], [100, 80, 40], size=(7, 3))
    spline = path_spline(cp)
    u_k = np.arange(7) / 6.0
    np.testing.assert_allclose(spline(u_k), cp, atol=1e-9)
    u = rng.uniform(0, 1, 50)
    reference = CubicSpline(u_k, cp, axis=0, bc_type="not-a-knot")
    np.testing.assert_allclose(spline(u), reference(u), atol=1e-12)


@pytest.mark.parametrize("max_spacing", [0.5, 0.2])
def test_dense_samples_never_exceed_the_spacing(max_spacing):
    rng = np.random.default_rng(2)
    cp = rng.uniform([0, 0, 10], [100, 80, 40], size=(12, 3))
    # Two knots almost on top of each other make the path race and crawl in u.
    cp[5] = cp[4] + 0.01
    u, pts = dense_samples(path_spline(cp), max_spacing)
    gaps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert gaps.max() <= max_spacing
    # Every control point is one of the samples, so a knot is checked exactly.
    assert np.all(np.isin(np.linspace(0.0, 1.0, 12), u))
    # Not wasteful: close to the fewest samples the length allows.
    assert pts.shape[0] <= 1.3 * gaps.sum() / max_spacing + 12 + 1


def test_ground_speed_by_hand():
    e = np.array([1.0, 0.0, 0.0])
    assert ground_speed([0.5, 0.0, 0.0], e, 1.5) == pytest.approx(2.0)  # following
    assert ground_speed([-0.5, 0.0, 0.0], e, 1.5) == pytest.approx(1.0)  # head-on
    assert ground_speed([0.0, 0.9, 0.0], e, 1.5) == pytest.approx(1.2)  # crab: sqrt(V² − c²)
    assert math.isnan(float(ground_speed([0.0, 2.0, 0.0], e, 1.5)))  # cross current > V
    assert ground_speed([-2.0, 0.0, 0.0], e, 1.5) < 0  # head-on and stronger than V


def test_timing_matches_a_sequential_forward_sweep(small_env):
    # The small scene's vortex drifts with the background, so the current depends on time.
    cp = np.array([[5, 10, 30], [30, 25, 28], [50, 45, 32], [75, 55, 30], [95, 70, 30]], float)
    _, pts = dense_samples(path_spline(cp), 0.5)
    timing = path_timing(small_env, pts, 1.5)
    assert timing.converged
    t = np.zeros(len(pts))
    for j in range(len(pts) - 1):  # the plain sweep, one segment at a time
        dp = pts[j + 1] - pts[j]
        ds = np.linalg.norm(dp)
        c = small_env.current(pts[j], t[j])
        t[j + 1] = t[j] + ds / float(ground_speed(c, dp / ds, 1.5))
    np.testing.assert_allclose(timing.t, t, rtol=1e-8, atol=1e-8)
    # The current does vary along the way in time: still-water timing differs noticeably.
    assert abs(t[-1] - np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)) / 1.5) > 1.0


# --- a known-safe path ----------------------------------------------------------------------


def test_safe_straight_path_passes_with_exact_metrics(open_env):
    start, goal = np.array([20.0, 20.0, 30.0]), np.array([180.0, 80.0, 30.0])
    report = validate_fleet(open_env, [straight(start, goal)], [1.5], ["a"], 5.0)
    assert report.feasible and report.violations == []
    length = float(np.linalg.norm(goal - start))
    e = (goal - start) / length
    along = BACKGROUND * e[0]
    v_g = along + math.sqrt(along**2 - BACKGROUND**2 + 1.5**2)
    stats = report.per_auv["a"]
    assert stats["length"] == pytest.approx(length, rel=1e-9)
    assert report.arrival_times["a"] == pytest.approx(length / v_g, rel=1e-9)
    assert stats["arrival_time"] == report.arrival_times["a"]
    # The path crosses (100, 50), right over the post (top z = 20): 10 m above its top.
    assert report.min_clearance == pytest.approx(10.0, abs=1e-9)
    fine = np.linspace(start, goal, 20001)
    true_min = float(open_env.altitude(fine).min())
    assert true_min - 1e-9 <= report.min_altitude <= true_min + 0.2
    assert report.min_separation == math.inf  # a single AUV
    assert report.sample_spacing <= 0.5
    assert "feasible" in report.summary()


# --- planted violations of every kind -----------------------------------------------------------


def test_path_through_a_cylinder_is_inside_solid_naming_it(small_env):
    # Straight through the centre of 'sonar-1' (centre (60, 40), radius 8, top z = 40).
    report = validate_fleet(small_env, [straight([45, 40, 30], [95, 40, 30])], [1.5], ["a"], 5.0)
    assert not report.feasible
    [v] = report.violations
    assert v.kind == "inside_solid" and v.auv == "a" and v.other is None
    assert "cylinder 'sonar-1'" in v.detail
    # Worst sample is next to the axis, nearly 8 m deep; the run is the 16 m chord.
    assert v.position[0] == pytest.approx(60.0, abs=0.5)
    assert report.min_clearance == pytest.approx(-8.0, abs=0.5)
    assert 16 / 0.5 <= v.count <= 16 / 0.4 + 2
    assert v.t == pytest.approx(report.arrival_times["a"] * 15 / 50, rel=0.1)


def test_runs_are_merged_one_violation_per_solid_crossed(small_env):
    # Through 'sonar-1' and then the cuboid 'reef-1' (x 75–85, y 10–25, top z = 20).
    report = validate_fleet(small_env, [straight([45, 45, 15], [95, 12, 15])], [1.5], ["a"], 5.0)
    hits = of_kind(report, "inside_solid")
    assert len(hits) == 2 and len(report.violations) == 2
    assert "cylinder 'sonar-1'" in hits[0].detail and "cuboid 'reef-1'" in hits[1].detail
    assert hits[0].t < hits[1].t
    assert all(v.count > 1 for v in hits)
    # Their counts add up to the samples with negative clearance.
    _, pts = dense_samples(path_spline(straight([45, 45, 15], [95, 12, 15])), 0.5)
    assert sum(v.count for v in hits) == int(np.sum(small_env.clearance(pts) < 0))


def test_knot_below_the_seabed(small_env):
    knot_xy = (50.0, 70.0)
    seabed = float(small_env.seabed(np.array(knot_xy)))
    knot = np.array([*knot_xy, seabed - 3.0])
    cp = np.array([[10, 70, 30], [30, 70, 30], knot, [70, 70, 30], [90, 70, 30]], float)
    report = validate_fleet(small_env, [cp], [1.5], ["a"], 5.0)
    [v] = of_kind(report, "below_seabed")
    assert np.linalg.norm(np.array(v.position) - knot) < 3.0
    assert report.min_altitude <= -3.0 + 1e-9
    assert "below the seabed" in v.detail and v.count > 1
    assert {w.kind for w in report.violations} == {"below_seabed"}


def test_knot_outside_the_box(small_env):
    knot = np.array([50.0, 70.0, 56.0])  # the surface is z = 50
    cp = np.array([[10, 70, 40], [30, 70, 40], knot, [70, 70, 40], [90, 70, 40]], float)
    report = validate_fleet(small_env, [cp], [1.5], ["a"], 5.0)
    [v] = of_kind(report, "outside_domain")
    assert np.linalg.norm(np.array(v.position) - knot) < 3.0
    assert v.position[2] >= 56.0 - 1e-9
    assert "z > z_max = 50 m" in v.detail and v.count > 1


def test_head_on_current_stronger_than_the_auv():
    env = open_water_env(-2.0)  # 2 m/s towards −x
    start, goal = [20.0, 20.0, 30.0], [180.0, 20.0, 30.0]
    report = validate_fleet(env, [straight(start, goal)], [1.5], ["a"], 5.0)
    [v] = report.violations
    assert v.kind == "current_infeasible" and v.count > 100
    assert "2.00 m/s" in v.detail
    assert report.arrival_times["a"] == math.inf
    # The same path the other way runs with the current, at 1.5 + 2 m/s over ground.
    back = validate_fleet(env, [straight(goal, start)], [1.5], ["a"], 5.0)
    assert back.feasible
    assert back.arrival_times["a"] == pytest.approx(160.0 / 3.5, rel=1e-9)


def test_two_auvs_crossing_at_the_same_time(open_env):
    # a runs along +x with the 0.2 m/s current: 1.3 + 0.2 = 1.5 m/s over ground.
    # b crosses it and crabs: sqrt(V² − 0.2²) = 1.5 m/s. Both reach (50, 50) at t = 20 s.
    v_b = math.hypot(1.5, BACKGROUND)
    paths = [straight([20, 50, 30], [80, 50, 30]), straight([50, 20, 30], [50, 80, 30])]
    report = validate_fleet(open_env, paths, [1.3, v_b], ["auv-1", "auv-2"], 5.0)
    [v] = report.violations
    assert v.kind == "separation" and (v.auv, v.other) == ("auv-1", "auv-2")
    assert v.t == pytest.approx(20.0, abs=0.05)
    np.testing.assert_allclose(v.position, [50, 50, 30], atol=0.1)
    assert report.min_separation < 0.1
    # Closer than 5 m while |1.5 t − 30| √2 < 5, about 4.7 s: the steps touching that window
    # are one violation.
    window = 10 / (1.5 * math.sqrt(2))
    assert window <= v.count * report.time_step <= window + 2 * report.time_step
    assert report.arrival_times["auv-1"] == pytest.approx(40.0, rel=1e-9)
    assert report.arrival_times["auv-2"] == pytest.approx(40.0, rel=1e-9)
    # The default step keeps every AUV within 0.5 m per step.
    assert report.time_step * 1.5 <= 0.5 + 1e-9


def test_dense_sampling_catches_what_the_planners_coarse_samples_miss(small_env):
    # Grazing 'sonar-1': 7.8 m from its axis, inside it over a 3.6 m chord only.
    cp = straight([5, 32.2, 30], [95, 32.2, 30])
    coarse = path_spline(cp)(np.linspace(0, 1, 20))  # the planner's S = 20 samples
    assert np.all(small_env.clearance(coarse) > 0)
    assert np.all(small_env.altitude(coarse) > 0) and np.all(small_env.in_domain(coarse))
    report = validate_fleet(small_env, [cp], [1.5], ["a"], 5.0)
    [v] = report.violations
    assert v.kind == "inside_solid" and "'sonar-1'" in v.detail
    assert v.position[0] == pytest.approx(60.0, abs=0.5)
    assert report.sample_spacing <= 0.5


def test_every_kind_is_reported_in_one_fleet(small_env):
    seabed = float(small_env.seabed(np.array([50.0, 70.0])))
    paths = [
        straight([45, 40, 30], [95, 40, 30]),  # through sonar-1
        np.array([[10, 70, 30], [50, 70, seabed - 2], [90, 70, 30]], float),
        np.array([[10, 60, 40], [50, 60, 55], [90, 60, 40]], float),
    ]
    report = validate_fleet(small_env, paths, [1.5, 1.5, 1.5], ["s", "b", "o"], 5.0)
    found = {(v.auv, v.kind) for v in report.violations}
    assert {("s", "inside_solid"), ("b", "below_seabed"), ("o", "outside_domain")} <= found
    assert [v.t for v in report.violations] == sorted(v.t for v in report.violations)
    text = report.summary()
    assert "INFEASIBLE" in text and "sonar-1" in text
    d = report.violations[0].to_dict()
    assert set(d) == {"auv", "kind", "t", "position", "detail", "other", "count"}
    assert all(type(x) is float for x in d["position"]) and type(d["t"]) is float
    assert set(report.counts()) <= set(KINDS)


# --- time-stamped tracks ----------------------------------------------------------------------


def test_trajectories_through_a_solid_and_meeting(small_env, open_env):
    # Two time stamps, both outside 'sonar-1'; the straight leg between them is not.
    t = np.array([0.0, 20.0])
    through = np.array([[45.0, 40.0, 30.0], [75.0, 40.0, 30.0]])
    assert np.all(small_env.clearance(through) > 0)
    report = validate_trajectories(small_env, [(t, through)], ["a"], 5.0)
    [v] = report.violations
    assert v.kind == "inside_solid" and "'sonar-1'" in v.detail
    assert v.t == pytest.approx(10.0, abs=0.5)  # the centre is half way, at t = 10 s
    assert report.sample_spacing <= 0.5
    assert report.arrival_times["a"] == 20.0
    assert report.per_auv["a"]["length"] == pytest.approx(30.0)

    # Two tracks through (50, 50, 30) at t = 20 s, logged every 10 s only.
    ts = np.arange(0.0, 41.0, 10.0)
    a = np.stack([20 + 1.5 * ts, np.full_like(ts, 50), np.full_like(ts, 30)], axis=1)
    b = np.stack([np.full_like(ts, 50), 20 + 1.5 * ts, np.full_like(ts, 30)], axis=1)
    met = validate_trajectories(open_env, [(ts, a), (ts, b)], ["a", "b"], 5.0)
    [v] = met.violations
    assert v.kind == "separation" and (v.auv, v.other) == ("a", "b")
    assert v.t == pytest.approx(20.0, abs=0.05)
    assert met.min_separation < 0.1


def test_bad_inputs_are_rejected(small_env):
    cp = straight([10, 10, 30], [90, 70, 30])
    with pytest.raises(ValueError, match="names"):
        validate_fleet(small_env, [cp, cp], [1.5, 1.5], ["a"], 5.0)
    with pytest.raises(ValueError, match="speeds"):
        validate_fleet(small_env, [cp], [0.0], ["a"], 5.0)
    with pytest.raises(ValueError, match=r"\(D\+2, 3\)"):
        validate_fleet(small_env, [cp[:, :2]], [1.5], ["a"], 5.0)
    with pytest.raises(ValueError, match="non-decreasing"):
        validate_trajectories(small_env, [(np.array([1.0, 0.0]), cp[:2])], ["a"], 5.0)
