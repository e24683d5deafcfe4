"""The DWA's compiled rollout (mission/_kernels.py), judged independently (issue 15 point 5).

Each candidate must move as the simulator moves the vehicle (``vehicle.advance`` in the
current at the start of each step), and the least clearance to the solids, altitude above
the seabed, distance inside the domain box and gap to the moving obstacles it reports must
be those of its own positions, measured here with numpy: the DWA's hard constraints are
read from these four numbers. ``static_at`` must give the environment's clearance and
altitude at a point.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvfleet.environment.currents import LayeredCurrent
from auvfleet.mission._kernels import rollout_kernel, static_at
from auvfleet.mission.vehicle import VehicleLimits, VehicleState, advance
from test_dwa_margins import SCENE, SOLIDS, _cuboid_sdf, _cylinder_sdf, _env, _solid_clearance

DT, STEPS, T0 = 0.5, 10, 12.0


@pytest.fixture(scope="module")
def solid_scene():
    return _env(SCENE + SOLIDS)


def _shear_current():
    """A current varying in x, y, z and t (two layers, three snapshots) over the scene."""
    x, y = np.linspace(0.0, 120.0, 13), np.linspace(0.0, 80.0, 9)
    z, t = np.array([10.0, 40.0]), np.array([0.0, 10.0, 20.0])
    tt, zz, yy, xx = np.meshgrid(t, z, y, x, indexing="ij")
    u = 0.3 + 0.004 * xx - 0.002 * yy + 0.01 * (zz - 25.0) + 0.02 * tt
    v = -0.2 + 0.003 * yy + 0.006 * xx - 0.015 * tt
    return LayeredCurrent(x, y, z, t, u, v)


def _roll(env, state, targets, limits, *, current=None, obstacles=None, inflate=None, box=None):
    """rollout_kernel's positions, headings, controls and least distances (C, 4)."""
    targets = np.ascontiguousarray(targets, dtype=np.float64)
    n = targets.shape[0]
    rates = np.array([limits.max_accel, limits.max_yaw_accel, limits.max_vertical_accel]) * DT
    arrays = env.kernel_arrays
    if current is not None:
        arrays = (*arrays[:4], *current.kernel_arrays())
    if obstacles is None:
        obstacles, inflate = np.zeros((STEPS, 0, 3)), np.zeros((STEPS, 0))
    if box is None:
        box = np.array([0.0, 120.0, 0.0, 80.0, 0.0, 49.5])
    pos, head = np.empty((n, STEPS, 3)), np.empty((n, STEPS))
    ctrl, least = np.empty((n, STEPS, 3)), np.empty((n, 4))
    rollout_kernel(
        np.asarray(state.position, dtype=np.float64), float(state.heading), state.controls,
        targets, rates, DT, T0, box, *arrays,
        np.ascontiguousarray(obstacles, dtype=np.float64),
        np.ascontiguousarray(inflate, dtype=np.float64), pos, head, ctrl, least,
    )  # fmt: skip
    return pos, head, ctrl, least


def _targets():
    """Targets on both sides of the controls in force, and held ones."""
    v, om, w = np.meshgrid([0.0, 0.6, 1.5, 2.0], [-0.5, -0.1, 0.0, 0.3, 0.5], [-0.5, 0.0, 0.4])
    return np.stack([v.ravel(), om.ravel(), w.ravel()], axis=1)


def test_rollouts_move_as_the_simulator_moves_the_vehicle_in_a_varying_current(solid_scene):
    scenario, env = solid_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    current = _shear_current()
    state = VehicleState(np.array([30.0, 40.0, 25.0]), 0.3, speed=0.8, yaw_rate=0.1)
    targets = _targets()
    pos, head, ctrl, _ = _roll(env, state, targets, limits, current=current)
    rates = np.array([limits.max_accel, limits.max_yaw_accel, limits.max_vertical_accel]) * DT
    for c in range(targets.shape[0]):
        s, u = state, state.controls.copy()
        for k in range(STEPS):
            # Towards the target by at most the rate limits, then held.
            u = u + np.clip(targets[c] - u, -rates, rates)
            np.testing.assert_allclose(ctrl[c, k], u, atol=1e-12)
            flow = current.velocity(s.position, T0 + k * DT)
            s = advance(s, u, flow, DT)
            np.testing.assert_allclose(pos[c, k], s.position, atol=1e-9)
            assert math.isclose(math.remainder(s.heading - head[c, k], 2 * math.pi), 0.0,
                                abs_tol=1e-9)  # fmt: skip
    # Every limit binds on some candidates' first step, and every target is then held.
    first = np.abs(ctrl[:, 0] - state.controls)
    assert np.all(np.any(np.isclose(first, rates, rtol=0.0, atol=1e-12), axis=0))
    np.testing.assert_allclose(ctrl[:, -1], targets, atol=1e-12)


def test_the_least_distances_are_those_of_the_rollouts_positions(solid_scene):
    scenario, env = solid_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    state = VehicleState(np.array([43.0, 41.0, 5.5]), 0.1, speed=1.5)
    targets = _targets()
    # Three moving obstacles, the nearest listed last; each one's radius + σ grows over
    # the horizon, and the third passes through some rollouts (negative gaps).
    k = np.arange(STEPS)[:, None]
    obstacles = np.stack(
        [
            np.array([20.0, 70.0, 25.0]) + 0.0 * k,
            np.array([44.0, 36.0, 8.0]) + np.array([0.3, 0.0, 0.0]) * k,
            np.array([52.0, 41.0, 5.0]) - np.array([0.8, 0.0, 0.0]) * k,
        ],
        axis=1,
    )
    inflate = np.array([2.0, 1.0, 1.5]) + 0.05 * k
    box = np.array([0.0, 120.0, 0.0, 80.0, 0.0, 49.5])
    pos, _, _, least = _roll(env, state, targets, limits, obstacles=obstacles, inflate=inflate)

    clearance = _solid_clearance(scenario, pos).min(axis=1)
    altitude = (pos[..., 2] - 2.0).min(axis=1)  # the flat seabed at z = 2 m
    lo, hi = box[[0, 2, 4]], box[[1, 3, 5]]
    inside = np.minimum(pos - lo, hi - pos).min(axis=-1).min(axis=1)
    d = np.linalg.norm(pos[:, :, None, :] - obstacles[None], axis=-1) - inflate[None]
    gap = d.min(axis=(1, 2))
    np.testing.assert_allclose(least[:, 0], clearance, atol=1e-9)
    np.testing.assert_allclose(least[:, 1], altitude, atol=1e-9)
    np.testing.assert_allclose(least[:, 2], inside, atol=1e-12)
    np.testing.assert_allclose(least[:, 3], gap, atol=1e-12)
    # The scene tests what it should: the seabed and the box's floor are nearest for some,
    # every solid and every obstacle is the nearest of its kind for some candidates, at
    # various steps, and some rollouts pass through an obstacle.
    assert np.any(altitude < clearance) and np.any(clearance < altitude)
    assert np.any(gap < 0.0) and np.any(gap > 0.0)
    nearest_obstacle = d.min(axis=1).argmin(axis=1)
    assert set(nearest_obstacle.tolist()) >= {1, 2}
    assert len(set(d.min(axis=2).argmin(axis=1).tolist())) > 2
    per_solid = np.stack(
        [_cylinder_sdf(pos, *c.center, c.radius, c.height).min(axis=1) for c in scenario.cylinders]
        + [
            _cuboid_sdf(pos, *c.corner, c.corner[0] + c.size[0], c.corner[1] + c.size[1],
                        c.height).min(axis=1)
            for c in scenario.cuboids
        ]
    )  # fmt: skip
    assert {1, 3} <= set(per_solid.argmin(axis=0).tolist())  # the near cylinder and cuboid


@pytest.mark.parametrize(
    ("position", "heading"),
    [((4.0, 40.0, 25.0), math.pi), ((116.0, 40.0, 25.0), 0.0), ((60.0, 5.0, 25.0), -math.pi / 2),
     ((60.0, 75.0, 25.0), math.pi / 2), ((60.0, 40.0, 3.5), 0.0), ((60.0, 40.0, 46.5), 0.0)],
)  # fmt: skip
def test_the_distance_inside_the_box_is_to_its_nearest_face(solid_scene, position, heading):
    scenario, env = solid_scene
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    state = VehicleState(np.array(position), heading, speed=1.5)
    box = np.array([1.0, 119.0, 2.0, 78.0, 2.5, 47.5])
    pos, _, _, least = _roll(env, state, _targets(), limits, box=box)
    lo, hi = box[[0, 2, 4]], box[[1, 3, 5]]
    inside = np.minimum(pos - lo, hi - pos).min(axis=-1).min(axis=1)
    np.testing.assert_allclose(least[:, 2], inside, atol=1e-12)
    assert np.any(inside < 0.0) and np.any(inside > 0.0)


def test_static_at_is_the_clearance_and_altitude_at_a_point(solid_scene):
    scenario, env = solid_scene
    points = np.array(
        [[49.0, 45.5, 10.0], [48.0, 33.0, 30.0], [30.0, 20.0, 45.0], [10.0, 70.0, 41.0],
         [102.0, 7.0, 5.0], [60.0, 40.0, 2.0]]
    )  # fmt: skip
    for p in points:
        clear, alt = static_at(p, *env.kernel_arrays)
        assert clear == pytest.approx(float(_solid_clearance(scenario, p[None])[0]), abs=1e-9)
        assert alt == pytest.approx(p[2] - 2.0, abs=1e-12)


def _tilted_arrays(env):
    """The scene's kernel arrays with a seabed f(x, y) = 3 + 0.05·x − 0.03·y + 0.0004·x·y
    on a grid from (−7, 5) m with cells of 3 m × 2 m (bilinear, so interpolated exactly),
    one cuboid whose top (z = 12) is none of its corners' coordinates, no cylinder."""
    x = -7.0 + 3.0 * np.arange(45)
    y = 5.0 + 2.0 * np.arange(40)
    heights = 3.0 + 0.05 * x[None, :] - 0.03 * y[:, None] + 0.0004 * x[None, :] * y[:, None]
    tgeom = np.array([x[0], 1.0 / 3.0, y[0], 1.0 / 2.0])
    cub = np.array([[40.0, 30.0, 47.0, 44.0, 12.0]])
    _, _, _, _, *current = env.kernel_arrays
    return (np.ascontiguousarray(heights), tgeom, np.zeros((0, 4)), cub, *current)


def _seabed(p):
    return 3.0 + 0.05 * p[..., 0] - 0.03 * p[..., 1] + 0.0004 * p[..., 0] * p[..., 1]


def _box_gap(p, x0, y0, x1, y1, h):
    q = np.stack(
        [np.maximum(x0 - p[..., 0], p[..., 0] - x1), np.maximum(y0 - p[..., 1], p[..., 1] - y1),
         p[..., 2] - h], axis=-1,
    )  # fmt: skip
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)


def test_the_rollouts_altitude_and_clearance_read_the_grids_own_geometry(solid_scene):
    """On a grid that does not start at 0, with cells that are not square, a seabed that
    slopes both ways and a cuboid whose fields all differ: the rollout's least altitude and
    clearance, and static_at's, are those of the positions."""
    scenario, env = solid_scene
    arrays = _tilted_arrays(env)
    limits = VehicleLimits.from_auv(scenario.auvs[0])
    state = VehicleState(np.array([43.0, 27.0, 13.0]), 1.2, speed=1.0)
    targets = _targets()
    n = targets.shape[0]
    rates = np.array([limits.max_accel, limits.max_yaw_accel, limits.max_vertical_accel]) * DT
    pos, head = np.empty((n, STEPS, 3)), np.empty((n, STEPS))
    ctrl, least = np.empty((n, STEPS, 3)), np.empty((n, 4))
    rollout_kernel(
        state.position, float(state.heading), state.controls, targets, rates, DT, T0,
        np.array([0.0, 120.0, 0.0, 80.0, 0.0, 49.5]), *arrays, np.zeros((STEPS, 0, 3)),
        np.zeros((STEPS, 0)), pos, head, ctrl, least,
    )  # fmt: skip
    np.testing.assert_allclose(least[:, 1], (pos[..., 2] - _seabed(pos)).min(axis=1), atol=1e-9)
    box = _box_gap(pos, 40.0, 30.0, 47.0, 44.0, 12.0).min(axis=1)
    np.testing.assert_allclose(least[:, 0], box, atol=1e-9)
    # Some rollouts pass over the cuboid's top, some beside it, some into it.
    assert np.any(box < 0.0) and np.any(box > 0.5)
    for p in ([43.0, 27.0, 13.0], [45.0, 40.0, 14.5], [30.0, 60.0, 9.0], [-20.0, 100.0, 9.0]):
        p = np.array(p)
        clear, alt = static_at(p, *arrays)
        # Outside the grid the seabed holds its edge value (the clamp): (−7, 83) there.
        q = np.array([min(max(p[0], -7.0), 125.0), min(max(p[1], 5.0), 83.0)])
        assert alt == pytest.approx(p[2] - _seabed(q), abs=1e-9)
        assert clear == pytest.approx(float(_box_gap(p, 40.0, 30.0, 47.0, 44.0, 12.0)), abs=1e-9)


def test_each_control_is_limited_by_its_own_rate(solid_scene):
    """Speed, yaw rate and vertical speed each change by at most their own rate per step."""
    _, env = solid_scene
    rates = np.array([0.05, 0.2, 0.1])
    targets = np.array([[2.0, 1.0, 1.0], [0.0, -1.0, -1.0], [1.02, 0.1, 0.05]])
    n = targets.shape[0]
    u0 = np.array([1.0, 0.0, 0.0])
    pos, head = np.empty((n, STEPS, 3)), np.empty((n, STEPS))
    ctrl, least = np.empty((n, STEPS, 3)), np.empty((n, 4))
    rollout_kernel(
        np.array([60.0, 40.0, 25.0]), 0.0, u0, targets, rates, DT, T0,
        np.array([0.0, 120.0, 0.0, 80.0, 0.0, 49.5]), *env.kernel_arrays,
        np.zeros((STEPS, 0, 3)), np.zeros((STEPS, 0)), pos, head, ctrl, least,
    )  # fmt: skip
    k = np.arange(1, STEPS + 1)[:, None]
    expected = u0 + np.clip(targets[:, None, :] - u0, -rates * k, rates * k)
    np.testing.assert_allclose(ctrl, expected, atol=1e-12)
