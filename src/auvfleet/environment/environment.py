"""The :class:`Environment`: one object answering batch queries about the ocean scene."""

from __future__ import annotations

from functools import cached_property
from typing import Protocol

import numpy as np

from auvfleet.environment.currents import as_gridded
from auvfleet.environment.density import DensityField
from auvfleet.environment.dynamic import DynamicObstacles
from auvfleet.environment.obstacles import StaticObstacles
from auvfleet.environment.terrain import Terrain


class CurrentField(Protocol):
    """What the environment needs of a current model (layered solver or analytic)."""

    layers_z: np.ndarray

    @property
    def max_speed(self) -> float: ...

    def velocity(self, points, t) -> np.ndarray: ...

    def snapshots(self) -> dict: ...


class Environment:
    """Terrain, static solids, moving obstacles, currents and density of one scenario.

    Every query takes arrays of points of any leading shape, ``(..., 3)`` for (x, y, z) or
    ``(..., 2)`` where only (x, y) matter, in metres in the ENU frame (z up, docs/model.md), and
    returns arrays of that leading shape.

    Parameters
    ----------
    bounds : array_like, shape (3, 2)
        Domain box [[x_min, x_max], [y_min, y_max], [z_min, z_max]] [m]; z_max is the sea
        surface.
    terrain : Terrain
    obstacles : StaticObstacles
    dynamic : DynamicObstacles
    current : CurrentField
    density : DensityField
    seed : int
        The seed the scenario's random parts were drawn with.
    name : str
    """

    def __init__(
        self,
        bounds,
        terrain: Terrain,
        obstacles: StaticObstacles,
        dynamic: DynamicObstacles,
        current: CurrentField,
        density: DensityField,
        seed: int,
        name: str = "",
    ):
        self.bounds = np.asarray(bounds, dtype=np.float64).reshape(3, 2)
        self.terrain = terrain
        self.obstacles = obstacles
        self.dynamic = dynamic
        self.current_field = current
        self.density_field = density
        self.seed = int(seed)
        self.name = name

    # --- where ---------------------------------------------------------------------
    def in_domain(self, points) -> np.ndarray:
        """True where ``points`` (..., 3) lie inside the domain box (faces included)."""
        p = np.asarray(points, dtype=np.float64)
        return np.all((p >= self.bounds[:, 0]) & (p <= self.bounds[:, 1]), axis=-1)

    def seabed(self, xy) -> np.ndarray:
        """Seabed height H(x, y) [m] at ``xy`` (..., 2) or (..., 3)."""
        return self.terrain.height(xy)

    def altitude(self, points) -> np.ndarray:
        """Height above the seabed, z − H(x, y) [m]; negative below it."""
        p = np.asarray(points, dtype=np.float64)
        return p[..., 2] - self.terrain.height(p)

    def in_water(self, points) -> np.ndarray:
        """True where points are in the box and above the seabed (docs/model.md, "Conventions")."""
        return self.in_domain(points) & (self.altitude(points) > 0.0)

    def clearance(self, points) -> np.ndarray:
        """Signed Euclidean clearance [m] to the nearest static solid; negative inside.

        ``inf`` where the scenario has no solids.
        """
        return self.obstacles.clearance(points)

    def is_free(self, points) -> np.ndarray:
        """True where points are in the water and outside every static solid."""
        return self.in_water(points) & (self.clearance(points) > 0.0)

    # --- currents and density ------------------------------------------------------------
    def current(self, points, t=0.0) -> np.ndarray:
        """Current velocity (u, v, w) [m/s] at ``points`` (..., 3) and times ``t`` [s].

        ``t`` is a scalar or an array broadcastable to ``points.shape[:-1]``.
        """
        return self.current_field.velocity(points, t)

    def density(self, points, dynamic_positions=None) -> np.ndarray:
        """Local obstacle density ρ_obs in [0, 1] at ``points`` (..., 3) (docs/model.md).

        ``dynamic_positions`` (N, 3) adds the moving obstacles at those centres.
        """
        radii = self.dynamic.radii if dynamic_positions is not None else None
        return self.density_field.local(points, dynamic_positions, radii)

    @property
    def global_density(self) -> float:
        """Blocked fraction of the whole domain box (static solids and seabed)."""
        return self.density_field.global_density

    @cached_property
    def kernel_arrays(self) -> tuple[np.ndarray, ...]:
        """What compiled kernels read of the scene, prepared once per environment.

        ``(heights, terrain_geometry, cylinders, cuboids, current_geometry, layers_z, t,
        uv)``: the seabed grid (ny, nx) with (x0, 1/dx, y0, 1/dy) for ``_bilinear_at``, the
        solids' rows for ``_cylinder_sdf`` / ``_cuboid_sdf``, and the current as
        :meth:`~auvfleet.environment.currents.LayeredCurrent.kernel_arrays` gives it (an
        analytic field sampled on its snapshot grid). The planner's fused objectives and
        the DWA's rollouts both read these.
        """
        t = self.terrain
        terrain_geometry = np.array(
            [
                t.x[0],
                (t.x.size - 1) / (t.x[-1] - t.x[0]),
                t.y[0],
                (t.y.size - 1) / (t.y[-1] - t.y[0]),
            ]
        )
        return (
            np.ascontiguousarray(t.heights),
            terrain_geometry,
            self.obstacles._cyl,
            self.obstacles._cub,
            *as_gridded(self.current_field).kernel_arrays(),
        )

    def elevation(self) -> np.ndarray:
        """Terrain grid (ny, nx) [m] with obstacle footprints forced to their top heights."""
        gx, gy = np.meshgrid(self.terrain.x, self.terrain.y)
        return np.maximum(self.terrain.heights, self.obstacles.footprint_heights(gx, gy))
