"""The fleet mission: the local planner keeps AUVs safe and on course (issue 5).

Scenes are small open-water boxes written here, so each mission runs in about a second;
paths are given as straight lines where the test needs to know exactly what the global
plan asks for, and planned by the global planner where it needs a real plan.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from statsmodels.tsa.arima.model import ARIMA

from auvfleet.environment.build import build_environment
from auvfleet.mission import dwa
from auvfleet.mission._kernels import rollout_kernel
from auvfleet.mission.simulate import run_mission
from auvfleet.mission.smoothing import smooth_fleet
from auvfleet.mission.tracking import ObstacleTracker
from auvfleet.mission.vehicle import VehicleLimits, VehicleState, advance
from auvfleet.planning.plan import PlannedPath, plan_fleet
from auvfleet.scenario import load_scenario
from auvfleet.scenario.load import parse_scenario


def open_water(
    auvs: str,
    *,
    extra: str = "",
    background=(0.0, 0.0),
    mission: str = "",
    mode: str = "frozen",
) -> str:
    """TOML of a 120 × 80 × 50 m box over a nearly flat seabed, without solids."""
    bx, by = background
    return f"""
name = "open-water"
seed = 3

[domain]
x = [0.0, 120.0]
y = [0.0, 80.0]
z = [0.0, 50.0]

[terrain]
resolution = 2.0

[terrain.procedural]
amplitude = 0.5
scale = 10.0
offset = 4.0
noise_std = 0.1
noise_length = 4.0
roughness_std = 0.0

[current]
mode = "{mode}"
duration = 300.0
snapshot_dt = 10.0
grid = 32
margin = 10.0

[[current.layers]]
z = 10.0
background = [{bx}, {by}]

[[current.layers]]
z = 40.0
background = [{bx}, {by}]

[mission]
dt = 0.5
max_duration = 250.0
{mission}

{extra}

{auvs}
"""


def auv(name: str, start, goal) -> str:
    return f"""
[[auvs]]
name = "{name}"
start = [{start[0]}, {start[1]}, {start[2]}]
goal = [{goal[0]}, {goal[1]}, {goal[2]}]
"""


def straight_plan(scenario, samples: int = 200):
    """A global plan of straight lines at cruise speed (what run_mission reads of a plan)."""
    paths = []
    for a in scenario.auvs:
        s, g = np.array(a.start), np.array(a.goal)
        f = np.linspace(0.0, 1.0, samples)[:, None]
        points = s + f * (g - s)
        t = f[:, 0] * np.linalg.norm(g - s) / a.speed
        paths.append(PlannedPath(a.name, points[1:-1:20], points, t))
    return SimpleNamespace(paths=paths)


def build(text: str):
    scenario = parse_scenario(text).scenario
    return scenario, build_environment(scenario)


def closest_approach(t_a, p_a, t_b, p_b) -> float:
    """Least distance of two tracks at equal times, on a fine common grid."""
    grid = np.arange(max(t_a[0], t_b[0]), min(t_a[-1], t_b[-1]), 0.05)
    qa = np.stack([np.interp(grid, t_a, p_a[:, c]) for c in range(3)], axis=-1)
    qb = np.stack([np.interp(grid, t_b, p_b[:, c]) for c in range(3)], axis=-1)
    return float(np.min(np.linalg.norm(qa - qb, axis=-1)))


def test_head_on_moving_obstacle_is_avoided():
    extra = """
[dynamic]
radius = 3.0
accel_noise_var = [0.01, 0.01, 0.0]

[[dynamic.obstacles]]
name = "head-on"
start = [80.0, 40.0, 25.0]
velocity = [-1.0, 0.0, 0.0]
waypoints = [[2.0, 40.0, 25.0]]
"""
    scenario, env = build(
        open_water(auv("a", (10.0, 40.0, 25.0), (110.0, 40.0, 25.0)), extra=extra)
    )
    plan = straight_plan(scenario)
    result = run_mission(scenario, env, plan, seed=1)
    tr = result.trace
    # Had the AUV flown its straight path on schedule, the obstacle would have hit it.
    nominal = closest_approach(
        plan.paths[0].t, plan.paths[0].points, tr.t, tr.obstacle_positions[:, 0]
    )
    assert nominal < 3.0
    assert result.collisions == []
    assert result.reached == {"a": True}
    gap = np.linalg.norm(
        result.executed_paths[0] - tr.obstacle_positions[: len(result.executed_times[0]), 0], axis=1
    )
    assert gap.min() > 3.0 + 1.0  # outside the sphere with room to spare
    assert result.metrics["min_obstacle_distance"] > 1.0


def test_auv_facing_a_wall_goes_round_it():
    # A wall from the seabed to within a metre of the surface, across the straight line;
    # the AUV starts 10 m in front of it, facing it, with its goal right behind it.
    extra = """
[[cuboids]]
name = "wall"
corner = [55.0, 12.0]
size = [4.0, 56.0]
height = 49.0
"""
    scenario, env = build(
        open_water(auv("a", (45.0, 40.0, 25.0), (100.0, 40.0, 25.0)), extra=extra)
    )
    plan = plan_fleet(
        scenario, env, algorithm="imopso", seed=0, params={"particles": 40, "iterations": 40}
    )
    assert plan.feasible
    result = run_mission(scenario, env, plan, seed=0, initial_headings=[0.0])
    assert result.reached == {"a": True}
    assert result.collisions == []
    assert result.metrics["min_clearance"] > 0.5


def test_crossing_auvs_keep_d_safe_without_timing_help():
    # Two straight paths that cross at their midpoints at the same time, and no departure
    # delay allowed: the local planners alone must keep them apart.
    text = open_water(
        auv("a", (10.0, 10.0, 25.0), (110.0, 70.0, 25.0))
        + auv("b", (10.0, 70.0, 25.0), (110.0, 10.0, 25.0)),
        mission="max_departure_delay = 0.0",
    )
    scenario, env = build(text)
    plan = straight_plan(scenario)
    pa, pb = plan.paths
    assert closest_approach(pa.t, pa.points, pb.t, pb.points) < 1.0
    result = run_mission(scenario, env, plan, seed=0)
    assert result.metrics["departure_delays"] == {"a": 0.0, "b": 0.0}
    assert result.collisions == []
    assert all(result.reached.values())
    assert result.metrics["min_separation"] >= scenario.safety.d_safe
    # Judged on the executed tracks themselves, not on the simulator's own record.
    ta, tb = result.executed_times
    qa, qb = result.executed_paths
    assert closest_approach(ta, qa, tb, qb) >= scenario.safety.d_safe - 0.05


def test_cross_current_does_not_push_the_auv_off_its_path():
    scenario, env = build(
        open_water(auv("a", (10.0, 20.0, 25.0), (110.0, 20.0, 25.0)), background=(0.0, 0.6))
    )
    result = run_mission(scenario, env, straight_plan(scenario), seed=0)
    assert result.reached == {"a": True}
    assert result.collisions == []
    # 0.6 m/s across a 1.5 m/s vehicle: uncorrected, it would drift ~40 m north.
    assert result.metrics["max_deviation"] < 5.0
    end = result.executed_paths[0][-1]
    assert np.linalg.norm(end - np.array([110.0, 20.0, 25.0])) <= scenario.mission.goal_tolerance


def test_recovery_brakes_and_climbs_when_nothing_is_admissible():
    scenario, env = build(open_water(auv("a", (10.0, 40.0, 25.0), (110.0, 40.0, 25.0))))
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    state = VehicleState(np.array([40.0, 40.0, 25.0]), 0.0, speed=1.5)
    cfg = dwa.DWAConfig()
    # Predicted obstacles fill everything the vehicle can reach within the horizon.
    g = np.arange(-16.0, 17.0, 4.0)
    cloud = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3) + state.position
    n = cloud.shape[0]
    hazards = dwa.Hazards(
        positions=np.broadcast_to(cloud, (cfg.horizon, n, 3)).copy(),
        std=np.zeros((cfg.horizon, n)),
        radii=np.full(n, 3.0),
        now=cloud + 100.0,  # far away now: no "not worse than now" allowance
    )
    decision = dwa.dwa_step(
        env,
        0.0,
        state,
        limits,
        np.array([110.0, 40.0, 25.0]),
        hazards,
        [],
        cfg,
        dwa.Safety(5.0, 3.0, 0.5),
        dt=0.5,
        progress=0.3,
    )
    assert decision.recovery
    assert decision.admissible == 0
    v, _, w = decision.control
    assert v == pytest.approx(1.5 - limits.max_accel * 0.5)  # braking at the limit
    assert w == pytest.approx(limits.max_vertical_accel * 0.5)  # and starting to climb


@pytest.mark.filterwarnings("ignore:Provided `endog` series has been differenced")
def test_tracker_forecast_matches_statsmodels_on_the_observed_series():
    extra = """
[dynamic]
radius = 3.0

[[dynamic.obstacles]]
name = "fish"
start = [40.0, 40.0, 25.0]
velocity = [0.5, 0.2, 0.0]
waypoints = [[100.0, 60.0, 25.0], [40.0, 20.0, 25.0]]
"""
    _, env = build(open_water(auv("a", (10.0, 40.0, 25.0), (110.0, 40.0, 25.0)), extra=extra))
    dyn = env.dynamic
    tracker = ObstacleTracker(dyn, 0.5, 10, alpha=1.0, refit_every=1, history=60)
    rng = np.random.default_rng(4)
    state = dyn.initial_state()
    for _ in range(45):
        tracker.observe(state, [[40.0, 40.0, 25.0]], [200.0], rng)
        hazards = tracker.predict(state)
        state = dyn.step(state, 0.5, rng)
    observed = tracker.observed_velocities[:, 0, 0]  # the x velocity the fleet saw
    # The tracker fits gap-free windows by Hannan–Rissanen, as statsmodels does here.
    fit = ARIMA(observed[-60:], order=(1, 1, 0), trend="n").fit(method="hannan_rissanen")
    expected_v = fit.forecast(10)
    # Positions integrate the forecast velocities (trapezoid) from the last observation.
    v_prev = np.concatenate([[observed[-1]], expected_v[:-1]])
    expected_x = tracker.observed_positions[-1, 0, 0] + 0.5 * np.cumsum(v_prev + expected_v) * 0.5
    np.testing.assert_allclose(hazards.positions[:, 0, 0], expected_x, rtol=0, atol=1e-6)


def test_smoothed_paths_respect_the_jerk_limit():
    _, env = build(open_water(auv("a", (10.0, 40.0, 25.0), (110.0, 40.0, 25.0))))
    # A zig-zag at 1.5 m/s: its corners have a jerk far above the limit.
    x = np.linspace(10.0, 110.0, 120)
    y = 40.0 + 6.0 * np.sign(np.sin(x / 8.0)) * np.minimum(1.0, np.abs(np.sin(x / 8.0)) * 4)
    points = np.stack([x, y, np.full_like(x, 25.0)], axis=1)
    t = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]) / 1.5
    limit = 0.5
    fleet = smooth_fleet(env, [t], [points], jerk_limit=limit, d_safe=5.0, eta=0.5)
    assert fleet.jerk_ok and fleet.geometry_ok
    q = fleet.trajectories[0]
    # Jerk by finite differences of the trajectory itself, inside the time span.
    h = 0.05
    tt = np.arange(fleet.t[0][0] + 2 * h, fleet.t[0][-1] - 3 * h, h)
    jerk = (q(tt + 2 * h) - 3 * q(tt + h) + 3 * q(tt) - q(tt - h)) / h**3
    assert np.max(np.linalg.norm(jerk, axis=-1)) <= limit * 1.02
    # The zig-zag as planned is far above it (the check is not vacuous).
    raw = CubicSpline(t, points).derivative(3)(0.5 * (t[1:] + t[:-1]))
    assert np.max(np.linalg.norm(raw, axis=-1)) > 5 * limit
    np.testing.assert_allclose(q(fleet.t[0][[0, -1]]), points[[0, -1]], atol=0.5)


def test_rollouts_move_exactly_as_the_simulator_moves_the_vehicle():
    scenario, env = build(
        open_water(
            auv("a", (10.0, 40.0, 25.0), (110.0, 40.0, 25.0)),
            background=(0.3, -0.2),
            mode="navier-stokes",
        )
    )
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    state = VehicleState(np.array([30.0, 40.0, 25.0]), 0.3, speed=0.8, yaw_rate=0.1)
    targets = np.array([[1.5, -0.4, 0.3], [0.0, 0.5, -0.5], [2.0, 0.0, 0.0]])
    steps, dt, t0 = 10, 0.5, 12.0
    rates = np.array([limits.max_accel, limits.max_yaw_accel, limits.max_vertical_accel]) * dt
    pos = np.empty((3, steps, 3))
    head = np.empty((3, steps))
    ctrl = np.empty((3, steps, 3))
    least = np.empty((3, 4))
    box = np.array([0.0, 120.0, 0.0, 80.0, 0.0, 49.5])
    rollout_kernel(
        state.position, state.heading, state.controls, targets, rates, dt, t0, box,
        *env.kernel_arrays, np.zeros((steps, 0, 3)), np.zeros((steps, 0)),
        pos, head, ctrl, least,
    )  # fmt: skip
    for c in range(3):
        s = state
        for k in range(steps):
            s = advance(s, ctrl[c, k], env.current(s.position, t0 + k * dt), dt)
            np.testing.assert_allclose(s.position, pos[c, k], atol=1e-9)
            assert math.isclose(
                math.remainder(s.heading - head[c, k], 2 * math.pi), 0.0, abs_tol=1e-9
            )
        # The controls approach the target no faster than the limits allow.
        steps_u = np.diff(np.concatenate([state.controls[None], ctrl[c]]), axis=0)
        assert np.all(np.abs(steps_u) <= rates + 1e-12)


@pytest.mark.slow
def test_default_mission_is_deterministic_for_a_seed():
    scenario = load_scenario("default").scenario
    env = build_environment(scenario)
    plan = plan_fleet(scenario, env, algorithm="imopso", seed=3)
    a = run_mission(scenario, env, plan, seed=3)
    b = run_mission(scenario, env, plan, seed=3)
    np.testing.assert_array_equal(a.trace.positions, b.trace.positions)
    np.testing.assert_array_equal(a.trace.obstacle_positions, b.trace.obstacle_positions)
    assert a.metrics["energy_matrix"] == b.metrics["energy_matrix"]
    assert a.events == b.events
    assert all(a.reached.values()) and a.collisions == []
    c = run_mission(scenario, env, plan, seed=4)
    assert not np.array_equal(c.trace.obstacle_positions, a.trace.obstacle_positions)


def test_an_auv_parked_at_its_goal_is_kept_clear_of():
    # b's goal lies on a's straight path and b gets there long before a passes: a must
    # go round b where it now sits, not where b's last rollout before arriving pointed.
    text = open_water(
        auv("a", (10.0, 40.0, 25.0), (110.0, 40.0, 25.0))
        + auv("b", (60.0, 70.0, 25.0), (60.0, 40.0, 25.0)),
        mission="max_departure_delay = 0.0",
    )
    scenario, env = build(text)
    plan = straight_plan(scenario)
    result = run_mission(scenario, env, plan, seed=0)
    assert result.arrival_times["b"] < 30.0  # parked before a comes by (x = 60 at ~33 s)
    assert result.collisions == []
    assert all(result.reached.values())
    # b holds where it arrived (within the goal tolerance of its goal); a's executed track
    # keeps d_safe from it throughout.
    ta, qa = result.executed_times[0], result.executed_paths[0]
    tb, qb = result.executed_times[1], result.executed_paths[1]
    parked = qb[-1]
    assert np.linalg.norm(parked - [60.0, 40.0, 25.0]) <= scenario.mission.goal_tolerance
    assert np.linalg.norm(qb[tb >= result.arrival_times["b"]] - parked, axis=1).max() < 1e-6
    after = ta >= result.arrival_times["b"]
    gap = np.linalg.norm(qa[after] - parked, axis=1)
    assert gap.min() >= scenario.safety.d_safe
    assert result.metrics["min_separation"] >= scenario.safety.d_safe


@pytest.mark.slow
@pytest.mark.parametrize(("algorithm", "seed"), [("gwo", 23), ("gwo", 29), ("woa", 14)])
def test_missions_that_collided_in_the_reproduction_are_safe(algorithm, seed):
    # The three missions of `auvfleet reproduce dynamic` (default scene, default budget)
    # that brought two AUVs within 1.9, 4.2 and 4.4 m of each other: each time one flew
    # into a neighbour parked at its goal, whose stale rollout was all it was told of.
    scenario = load_scenario("default").scenario
    # The plans the reproduction flew then, before the vehicle's envelope (issue 12): no
    # flyability limits, and the altitude band's tolerance its whole lower edge.
    planner = scenario.planner.model_copy(update={"enforce_flyability": False})
    safety = scenario.safety.model_copy(update={"altitude_tolerance": 3.0})
    scenario = scenario.model_copy(update={"planner": planner, "safety": safety})
    env = build_environment(scenario)
    plan = plan_fleet(scenario, env, algorithm=algorithm, seed=seed)
    result = run_mission(scenario, env, plan, seed=seed, algorithm=algorithm)
    assert result.collisions == []
    assert result.metrics["min_separation"] >= scenario.safety.d_safe
    assert all(result.reached.values())


@pytest.mark.slow
def test_an_obstacle_seen_for_two_steps_does_not_end_the_mission():
    # GWO seed 29 on the default scene: an obstacle came back into sight for two steps
    # and the ARIMA refit of that two-row window raised inside statsmodels (IndexError),
    # which ended the mission; a fit that cannot be made now leaves the physics prior.
    scenario = load_scenario("default").scenario
    env = build_environment(scenario)
    plan = plan_fleet(scenario, env, algorithm="gwo", seed=29)
    result = run_mission(scenario, env, plan, seed=29, algorithm="gwo")
    assert result.collisions == []
    assert all(result.reached.values())


def test_an_auv_waiting_for_its_departure_gives_way_to_a_moving_obstacle():
    # Waiting for its departure, 'b' kept station at its start while an obstacle ran
    # through it (the campaign's canyon seed 0: 2.7 m inside the sphere). It now gives
    # way and comes back.
    extra = """
[dynamic]
radius = 3.0
accel_noise_var = [0.0, 0.0, 0.0]

[[dynamic.obstacles]]
name = "through-b"
start = [20.0, 10.0, 25.0]
velocity = [0.0, 1.2, 0.0]
waypoints = [[20.0, 78.0, 25.0]]
"""
    scenario, env = build(
        open_water(
            auv("a", (10.0, 40.0, 25.0), (110.0, 40.0, 25.0))
            + auv("b", (20.0, 40.0, 25.0), (110.0, 60.0, 25.0)),
            extra=extra,
        )
    )
    plan = straight_plan(scenario)
    from auvfleet.mission import fleet

    original = fleet.smooth_fleet

    def delayed(*args, **kwargs):
        smooth = original(*args, **kwargs)
        smooth.delays[1] = 40.0  # b departs at t = 40 s; the obstacle passes at ~25 s
        return smooth

    fleet.smooth_fleet = delayed
    try:
        result = run_mission(scenario, env, plan, seed=0)
    finally:
        fleet.smooth_fleet = original
    assert result.collisions == []
    assert all(result.reached.values())
    tr = result.trace
    gap = np.linalg.norm(tr.positions[:, 1] - tr.obstacle_positions[:, 0], axis=1) - 3.0
    assert gap.min() > 0.0
    # It moved off its start while waiting, and was back there before departing.
    waiting = tr.t < 40.0
    off = np.linalg.norm(tr.positions[waiting, 1] - np.array([20.0, 40.0, 25.0]), axis=1)
    assert off.max() > 3.0
    assert off[-1] <= scenario.mission.goal_tolerance
