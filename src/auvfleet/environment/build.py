"""Build an :class:`Environment` from a validated :class:`~auvfleet.scenario.Scenario`.

Random draws: the scenario seed feeds a :class:`numpy.random.SeedSequence` whose children
seed independent streams (terrain noise first), so adding a new random part later does not
shift the streams of the existing ones.
"""

from __future__ import annotations

import numpy as np

from auvfleet.environment.currents import LayeredCurrent, Vortex
from auvfleet.environment.density import DensityField
from auvfleet.environment.dynamic import DynamicModel, DynamicObstacles
from auvfleet.environment.environment import Environment
from auvfleet.environment.frozen_current import FrozenLambOseenCurrent
from auvfleet.environment.obstacles import CuboidSolid, CylinderSolid, StaticObstacles
from auvfleet.environment.scene_checks import check_scene
from auvfleet.environment.terrain import SeamountShape, Terrain
from auvfleet.scenario.model import Scenario
from auvfleet.scenario.terrain_grid import terrain_axes

#: Least spacing of the occupancy grid behind the density field [m].
DENSITY_RESOLUTION = 2.0
#: Cells of a disc radius across: the density grid's horizontal spacing is at most
#: r_ρ / this, and no finer than DENSITY_RESOLUTION.
_DENSITY_CELLS_PER_RADIUS = 5.0
#: Horizontal levels of the occupancy grid at least (its vertical spacing is at most the
#: depth range / this).
_DENSITY_LEVELS = 40

# Child indices of the scenario's SeedSequence, one per random part.
_TERRAIN_STREAM = 0
_N_STREAMS = 4


def scenario_streams(seed: int) -> list[np.random.SeedSequence]:
    """Independent seed sequences for the random parts of a scenario."""
    return np.random.SeedSequence(seed).spawn(_N_STREAMS)


def domain_bounds(scenario: Scenario) -> np.ndarray:
    """The domain box as an array [[x_min, x_max], [y_min, y_max], [z_min, z_max]] [m]."""
    d = scenario.domain
    return np.array([d.x, d.y, d.z], dtype=np.float64)


def build_terrain(scenario: Scenario, heights: np.ndarray | None = None, seed=None) -> Terrain:
    """The seabed of ``scenario``: from ``heights`` (ny, nx) if given, else procedural."""
    seed = scenario.seed if seed is None else seed
    x, y = terrain_axes(scenario)
    if heights is not None:
        return Terrain(x, y, heights)
    if scenario.terrain.procedural is None:
        raise ValueError("terrain.file: the height grid was not loaded")
    p = scenario.terrain.procedural
    rng = np.random.default_rng(scenario_streams(seed)[_TERRAIN_STREAM])
    mounts = [SeamountShape(m.center, m.height, m.sigma) for m in scenario.seamounts]
    return Terrain.procedural(
        x,
        y,
        amplitude=p.amplitude,
        scale=p.scale,
        offset=p.offset,
        noise_std=p.noise_std,
        noise_length=p.noise_length,
        roughness_std=p.roughness_std,
        seamounts=mounts,
        rng=rng,
    )


def build_obstacles(scenario: Scenario) -> StaticObstacles:
    """The static solids of ``scenario``."""
    return StaticObstacles(
        [CylinderSolid(c.name, c.center, c.radius, c.height) for c in scenario.cylinders],
        [CuboidSolid(c.name, c.corner, c.size, c.height) for c in scenario.cuboids],
    )


def build_dynamic(scenario: Scenario, terrain: Terrain) -> DynamicObstacles:
    """The moving obstacles of ``scenario``, kept above ``terrain``."""
    d = scenario.dynamic
    model = DynamicModel(
        tendency_gain=d.tendency_gain,
        damping=d.damping,
        damping_model=d.damping_model,
        accel_noise_var=d.accel_noise_var,
        velocity_noise=d.velocity_noise,
        position_noise=d.position_noise,
        terrain_margin=d.terrain_margin,
    )
    obs = d.obstacles
    return DynamicObstacles(
        [o.name for o in obs],
        [d.radius if o.radius is None else o.radius for o in obs],
        np.array([o.start for o in obs]).reshape(-1, 3),
        np.array([o.velocity for o in obs]).reshape(-1, 3),
        [np.array(o.waypoints) for o in obs],
        model,
        terrain.floor_height,
        domain_bounds(scenario),
    )


def build_current(scenario: Scenario, snapshots: dict | None = None):
    """The current field: the layered Navier–Stokes solve, the frozen analytic mode, or
    (``mode = "file"``) the ``snapshots`` the loader read from the file."""
    c = scenario.current
    if c.mode == "file":
        if snapshots is None:
            raise ValueError("current.file: the current file was not loaded")
        # The same gridded field, and so the same kernel lookups, as a solved current.
        return LayeredCurrent(**snapshots)
    layers_z = np.array([layer.z for layer in c.layers])
    backgrounds = np.array([layer.background for layer in c.layers])
    vortices = [
        Vortex(
            center=v.center,
            circulation=v.circulation,
            core_radius=v.core_radius,
            layers=None if v.layers is None else tuple(v.layers),
        )
        for v in c.vortices
    ]
    common = dict(
        layers_z=layers_z,
        backgrounds=backgrounds,
        vortices=vortices,
        nu=c.viscosity,
        domain_x=scenario.domain.x,
        domain_y=scenario.domain.y,
        duration=c.duration,
        snapshot_dt=c.snapshot_dt,
    )
    if c.mode == "frozen":
        # Sample the analytic field at the spacing the solver grid would have.
        extent = max(np.ptp(scenario.domain.x), np.ptp(scenario.domain.y))
        return FrozenLambOseenCurrent(**common, spacing=(extent + 2 * c.margin) / c.grid)
    return LayeredCurrent.from_navier_stokes(**common, margin=c.margin, grid=c.grid, cfl=c.cfl)


def build_density(scenario: Scenario, terrain: Terrain, obstacles: StaticObstacles):
    """The density field ρ_obs (docs/model.md) from the static scene."""

    def is_blocked(points: np.ndarray) -> np.ndarray:
        below = points[..., 2] < terrain.height(points)
        return below | (obstacles.clearance(points) < 0.0)

    return DensityField.from_occupancy(
        domain_bounds(scenario), density_resolution(scenario), is_blocked, scenario.density_radius
    )


def density_resolution(scenario: Scenario) -> tuple[float, float, float]:
    """Spacing (dx, dy, dz) [m] of the occupancy grid behind the density field.

    2 m on the paper's scale (r_ρ = 10 m: 5 cells per radius); on a sea area of tens of
    kilometres, with r_ρ in hundreds of metres, a 2 m grid would have 10¹¹ cells, so the
    spacing follows the disc (r_ρ / 5) horizontally and the depth range (1/40 of it, at
    most the horizontal spacing) vertically.
    """
    h = max(DENSITY_RESOLUTION, scenario.density_radius / _DENSITY_CELLS_PER_RADIUS)
    depth = scenario.domain.z[1] - scenario.domain.z[0]
    v = max(DENSITY_RESOLUTION, min(h, depth / _DENSITY_LEVELS))
    return h, h, v


def build_environment(
    scenario: Scenario,
    *,
    terrain_heights: np.ndarray | None = None,
    seed: int | None = None,
    current_snapshots: dict | None = None,
) -> Environment:
    """Resolve ``scenario`` into an :class:`Environment`.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.
    terrain_heights : ndarray, shape (ny, nx), optional
        The height grid of a file-based terrain (the loader reads it).
    seed : int, optional
        Overrides ``scenario.seed``.
    current_snapshots : dict, optional
        The current of ``mode = "file"`` (the loader reads it).

    Raises
    ------
    ScenarioError
        When an AUV starts or ends outside the domain, on land, below the seabed or inside
        a solid (:mod:`auvfleet.environment.scene_checks`), one line per problem; checked
        on the terrain and solids built here, before the current and the density field.
    """
    seed = scenario.seed if seed is None else seed
    terrain = build_terrain(scenario, terrain_heights, seed)
    obstacles = build_obstacles(scenario)
    check_scene(scenario, terrain, obstacles)
    return Environment(
        domain_bounds(scenario),
        terrain,
        obstacles,
        build_dynamic(scenario, terrain),
        build_current(scenario, current_snapshots),
        build_density(scenario, terrain, obstacles),
        seed=seed,
        name=scenario.name,
    )


def check_loaded(loaded, *, seed: int | None = None) -> None:
    """Run the scene checks of :func:`build_environment` on a
    :class:`~auvfleet.scenario.LoadedScenario` without building the rest of its environment:
    what ``auvfleet scenario validate`` and the commands that check their input before
    writing anything run.

    Raises
    ------
    ScenarioError
        As :func:`build_environment` does, with the same lines.
    """
    scenario = loaded.scenario
    terrain = build_terrain(scenario, loaded.terrain_heights, seed)
    check_scene(scenario, terrain, build_obstacles(scenario))


def build_loaded(loaded, *, seed: int | None = None) -> Environment:
    """The environment of a :class:`~auvfleet.scenario.LoadedScenario`, with the data
    files the loader read (terrain heights, the current of ``mode = "file"``); raises
    :class:`~auvfleet.scenario.ScenarioError` as :func:`build_environment` does."""
    return build_environment(
        loaded.scenario,
        terrain_heights=loaded.terrain_heights,
        current_snapshots=loaded.current_snapshots,
        seed=seed,
    )
