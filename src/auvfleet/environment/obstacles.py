"""Static solids — vertical cylinders and axis-aligned cuboids — with exact clearance.

Each solid is a column from below the seabed up to its top height z = H (Sun & Lv 2025 §2.2.1). The
column is taken to extend downwards without end: a point below the seabed is a violation
in its own right, and the unbounded column makes the clearance exact and independent of the
terrain. Clearance is the signed Euclidean distance to the solid: positive outside,
negative inside (minus the distance to the nearest face).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from auvfleet.environment._grid import PARALLEL_MIN_POINTS


@dataclass(frozen=True)
class CylinderSolid:
    """Vertical cylinder: centre (x, y) [m], radius [m], top height z [m]."""

    name: str
    center: tuple[float, float]
    radius: float
    height: float


@dataclass(frozen=True)
class CuboidSolid:
    """Axis-aligned box: lower-left corner (x, y) [m], size (Lx, Ly) [m], top height z [m]."""

    name: str
    corner: tuple[float, float]
    size: tuple[float, float]
    height: float


@numba.njit(cache=True, inline="always")
def _cylinder_sdf(px, py, pz, cx, cy, r, h):  # pragma: no cover - jit
    dr = np.sqrt((px - cx) ** 2 + (py - cy) ** 2) - r
    dz = pz - h
    ox = max(dr, 0.0)
    oz = max(dz, 0.0)
    return np.sqrt(ox * ox + oz * oz) + min(max(dr, dz), 0.0)


@numba.njit(cache=True, inline="always")
def _cuboid_sdf(px, py, pz, x0, y0, x1, y1, h):  # pragma: no cover - jit
    qx = max(x0 - px, px - x1)
    qy = max(y0 - py, py - y1)
    qz = pz - h
    ox = max(qx, 0.0)
    oy = max(qy, 0.0)
    oz = max(qz, 0.0)
    return np.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)


@numba.njit(cache=True, inline="always")
def _nearest_solid(px, py, pz, cyl, cub):  # pragma: no cover - jit
    best = np.inf
    which = -1
    for j in range(cyl.shape[0]):
        d = _cylinder_sdf(px, py, pz, cyl[j, 0], cyl[j, 1], cyl[j, 2], cyl[j, 3])
        if d < best:
            best = d
            which = j
    for k in range(cub.shape[0]):
        d = _cuboid_sdf(px, py, pz, cub[k, 0], cub[k, 1], cub[k, 2], cub[k, 3], cub[k, 4])
        if d < best:
            best = d
            which = cyl.shape[0] + k
    return best, which


@numba.njit(cache=True, parallel=True)
def _clearance_parallel(pts, cyl, cub, out, nearest):  # pragma: no cover - jit
    for i in numba.prange(pts.shape[0]):
        out[i], nearest[i] = _nearest_solid(pts[i, 0], pts[i, 1], pts[i, 2], cyl, cub)


@numba.njit(cache=True)
def _clearance_serial(pts, cyl, cub, out, nearest):  # pragma: no cover - jit
    for i in range(pts.shape[0]):
        out[i], nearest[i] = _nearest_solid(pts[i, 0], pts[i, 1], pts[i, 2], cyl, cub)


class StaticObstacles:
    """All static solids of a scenario, answering clearance queries on batches of points.

    Solids are indexed cylinders first, then cuboids, in scenario order; ``names[i]`` and
    ``kinds[i]`` describe solid ``i``.
    """

    def __init__(self, cylinders=(), cuboids=()):
        self.cylinders = tuple(cylinders)
        self.cuboids = tuple(cuboids)
        # Packed parameter tables for the kernel: (cx, cy, r, h) and (x0, y0, x1, y1, h).
        self._cyl = np.array(
            [(c.center[0], c.center[1], c.radius, c.height) for c in self.cylinders],
            dtype=np.float64,
        ).reshape(-1, 4)
        self._cub = np.array(
            [
                (
                    c.corner[0],
                    c.corner[1],
                    c.corner[0] + c.size[0],
                    c.corner[1] + c.size[1],
                    c.height,
                )
                for c in self.cuboids
            ],
            dtype=np.float64,
        ).reshape(-1, 5)
        self.names = tuple(s.name for s in self.cylinders + self.cuboids)
        self.kinds = ("cylinder",) * len(self.cylinders) + ("cuboid",) * len(self.cuboids)

    def __len__(self) -> int:
        return len(self.names)

    def clearance_and_nearest(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Signed clearance [m] to the nearest solid and that solid's index.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Query points [m].

        Returns
        -------
        clearance : ndarray, shape (...)
            ``inf`` where there are no solids; negative inside a solid.
        nearest : ndarray of int, shape (...)
            Index of the nearest solid, −1 where there are none.
        """
        pts = np.asarray(points, dtype=np.float64)
        shape = pts.shape[:-1]
        flat = np.ascontiguousarray(pts.reshape(-1, 3))
        out = np.empty(flat.shape[0])
        nearest = np.empty(flat.shape[0], dtype=np.int64)
        # Waking the worker threads costs more than small queries take.
        kernel = _clearance_parallel if flat.shape[0] >= PARALLEL_MIN_POINTS else _clearance_serial
        kernel(flat, self._cyl, self._cub, out, nearest)
        return out.reshape(shape), nearest.reshape(shape)

    def clearance(self, points) -> np.ndarray:
        """Signed clearance [m] from ``points`` (..., 3) to the nearest solid."""
        return self.clearance_and_nearest(points)[0]

    def clearance_each(self, points) -> np.ndarray:
        """Signed clearance [m] to every solid, shape (..., n_solids). Plain numpy.

        This is also the reference the tests compare the fused kernel against.
        """
        p = np.asarray(points, dtype=np.float64)[..., None, :]
        parts = []
        if len(self._cyl):
            c = self._cyl
            dr = np.hypot(p[..., 0] - c[:, 0], p[..., 1] - c[:, 1]) - c[:, 2]
            dz = p[..., 2] - c[:, 3]
            outside = np.hypot(np.maximum(dr, 0), np.maximum(dz, 0))
            parts.append(outside + np.minimum(np.maximum(dr, dz), 0))
        if len(self._cub):
            b = self._cub
            qx = np.maximum(b[:, 0] - p[..., 0], p[..., 0] - b[:, 2])
            qy = np.maximum(b[:, 1] - p[..., 1], p[..., 1] - b[:, 3])
            qz = p[..., 2] - b[:, 4]
            outside = np.sqrt(
                np.maximum(qx, 0) ** 2 + np.maximum(qy, 0) ** 2 + np.maximum(qz, 0) ** 2
            )
            parts.append(outside + np.minimum(np.maximum(np.maximum(qx, qy), qz), 0))
        if not parts:
            return np.empty((*p.shape[:-2], 0))
        return np.concatenate(parts, axis=-1)

    def footprint_heights(self, gx: np.ndarray, gy: np.ndarray) -> np.ndarray:
        """Top height of the tallest solid over each (gx, gy) [m], −inf where none.

        Used to force the exported elevation grid to the obstacle heights (§2.2.1).
        """
        top = np.full(np.shape(gx), -np.inf)
        for c in self.cylinders:
            inside = np.hypot(gx - c.center[0], gy - c.center[1]) <= c.radius
            top = np.where(inside, np.maximum(top, c.height), top)
        for c in self.cuboids:
            inside = (
                (gx >= c.corner[0])
                & (gx <= c.corner[0] + c.size[0])
                & (gy >= c.corner[1])
                & (gy <= c.corner[1] + c.size[1])
            )
            top = np.where(inside, np.maximum(top, c.height), top)
        return top
