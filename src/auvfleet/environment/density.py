"""Obstacle density ρ_obs (not defined by the paper; docs/model.md).

The local density at p is the blocked fraction of a horizontal disc of radius r_ρ around p
at p's height, blocked meaning inside a static solid, below the seabed, or inside a moving
obstacle. The static part comes from a precomputed occupancy grid (one disc convolution per
horizontal level); the moving part is added exactly from the sphere cross-sections, so the
grid never has to be rebuilt as obstacles move. The global density is the blocked fraction
of the whole domain box.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import RegularGridInterpolator
from scipy.signal import fftconvolve


def disc_overlap_area(d, r1, r2) -> np.ndarray:
    """Area [m²] of the intersection of two discs of radii r1, r2 with centres d apart."""
    d, r1, r2 = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in (d, r1, r2)))
    area = np.zeros(d.shape)
    small = np.minimum(r1, r2)
    contained = d <= np.abs(r1 - r2)
    area = np.where(contained, np.pi * small**2, area)
    partial = (~contained) & (d < r1 + r2) & (small > 0)
    if np.any(partial):
        dp, a, b = d[partial], r1[partial], r2[partial]
        c1 = np.clip((dp**2 + a**2 - b**2) / (2 * dp * a), -1.0, 1.0)
        c2 = np.clip((dp**2 + b**2 - a**2) / (2 * dp * b), -1.0, 1.0)
        k = (-dp + a + b) * (dp + a - b) * (dp - a + b) * (dp + a + b)
        area[partial] = (
            a**2 * np.arccos(c1) + b**2 * np.arccos(c2) - 0.5 * np.sqrt(np.maximum(k, 0.0))
        )
    return area


class DensityField:
    """Local and global obstacle density from an occupancy grid.

    Parameters
    ----------
    x, y, z : ndarray
        Cell-centre coordinates of the occupancy grid [m].
    blocked : ndarray of bool, shape (nz, ny, nx)
        Occupancy: below the seabed or inside a static solid.
    radius : float
        r_ρ, the radius of the density disc [m].
    """

    def __init__(self, x, y, z, blocked: np.ndarray, radius: float):
        self.x, self.y, self.z = (np.asarray(a, dtype=np.float64) for a in (x, y, z))
        self.blocked = np.asarray(blocked, dtype=bool)
        self.radius = float(radius)
        self.global_density = float(self.blocked.mean())
        dx = float(self.x[1] - self.x[0]) if self.x.size > 1 else 1.0
        dy = float(self.y[1] - self.y[0]) if self.y.size > 1 else 1.0
        kx = np.arange(-int(radius / dx), int(radius / dx) + 1) * dx
        ky = np.arange(-int(radius / dy), int(radius / dy) + 1) * dy
        disc = (np.hypot(*np.meshgrid(kx, ky)) <= radius).astype(np.float64)[None]
        # Only the part of the disc inside the domain counts, so divide by its covered area.
        hits = fftconvolve(self.blocked.astype(np.float64), disc, mode="same", axes=(1, 2))
        area = fftconvolve(np.ones(self.blocked.shape[1:])[None], disc, mode="same", axes=(1, 2))
        self.local_grid = np.clip(hits / np.maximum(area, 1e-12), 0.0, 1.0)
        self._interp = RegularGridInterpolator(
            (self.z, self.y, self.x), self.local_grid, bounds_error=False, fill_value=None
        )

    @classmethod
    def from_occupancy(cls, bounds, resolution, is_blocked, radius: float):
        """Build the grid by asking ``is_blocked(points (..., 3)) -> bool`` at cell centres.

        ``resolution`` [m] is one spacing for every axis, or (dx, dy, dz)."""
        axes = []
        res = np.broadcast_to(np.asarray(resolution, dtype=np.float64), (3,))
        for (lo, hi), resolution in zip(np.asarray(bounds, dtype=np.float64), res, strict=True):
            n = max(1, round((hi - lo) / resolution))
            step = (hi - lo) / n
            axes.append(lo + step * (np.arange(n) + 0.5))
        x, y, z = axes
        gz, gy, gx = np.meshgrid(z, y, x, indexing="ij")
        blocked = is_blocked(np.stack([gx, gy, gz], axis=-1))
        return cls(x, y, z, blocked, radius)

    def local(self, points, dynamic_positions=None, dynamic_radii=None) -> np.ndarray:
        """ρ_obs at ``points`` (..., 3), in [0, 1].

        Parameters
        ----------
        points : array_like, shape (..., 3)
        dynamic_positions : array_like, shape (N, 3), optional
            Centres of moving obstacles [m] to include.
        dynamic_radii : array_like, shape (N,), optional
            Their radii [m].
        """
        p = np.asarray(points, dtype=np.float64)
        zq = np.clip(p[..., 2], self.z[0], self.z[-1])
        yq = np.clip(p[..., 1], self.y[0], self.y[-1])
        xq = np.clip(p[..., 0], self.x[0], self.x[-1])
        rho = self._interp(np.stack([zq, yq, xq], axis=-1))
        if dynamic_positions is not None and len(dynamic_positions):
            c = np.asarray(dynamic_positions, dtype=np.float64)
            radii = np.broadcast_to(np.asarray(dynamic_radii, dtype=np.float64), c.shape[:1])
            dz = p[..., None, 2] - c[:, 2]
            section = np.sqrt(np.maximum(radii**2 - dz**2, 0.0))
            d = np.hypot(p[..., None, 0] - c[:, 0], p[..., None, 1] - c[:, 1])
            covered = disc_overlap_area(d, self.radius, section).sum(axis=-1)
            rho = rho + covered / (np.pi * self.radius**2)
        return np.clip(rho, 0.0, 1.0)
