"""The latitudes and longitudes of a geo scenario's local grid nodes, on a refined lattice."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import sparse

from auvfleet.scenario.bathymetry.sampling import M_PER_DEG
from auvfleet.scenario.geo import GeoFrame

__all__ = ["geodetic_grid", "grid_axis"]

# Local grid → lat/lon: exact on every `stride`-th node (and the last), bilinear between.
_LATTICE_STRIDE = 16
# Largest accepted interpolation error of the lattice [m], checked at the lattice's cell
# and edge midpoints (where bilinear interpolation errs most); the stride halves until met.
_LATTICE_TOL = 5e-3


def grid_axis(v: ArrayLike, name: str) -> NDArray[np.float64]:
    a = np.asarray(v, dtype=np.float64)
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a non-empty 1-D array of finite values [m]")
    if a.size > 1 and not np.all(np.diff(a) > 0):
        raise ValueError(f"{name} must be strictly increasing")
    return a


def _lattice(n: int, stride: int) -> NDArray[np.intp]:
    """Every ``stride``-th index of 0..n-1, and the last."""
    return np.unique(np.r_[np.arange(0, n, stride), n - 1])


def _midpoints(idx: NDArray[np.intp]) -> NDArray[np.intp]:
    """``idx`` with the midpoint index of each of its intervals added."""
    return np.unique(np.r_[idx, (idx[:-1] + idx[1:]) // 2])


def _weights(fine: NDArray, idx: NDArray[np.intp]) -> sparse.csr_matrix:
    """Linear interpolation (len(fine), len(idx)) from the nodes ``fine[idx]`` to ``fine``."""
    nf, nc = fine.size, idx.size
    if nc == 1:
        return sparse.csr_matrix(np.ones((nf, 1)))
    coarse = fine[idx]
    k = np.clip(np.searchsorted(coarse, fine, side="right") - 1, 0, nc - 2)
    t = (fine - coarse[k]) / (coarse[k + 1] - coarse[k])
    rows = np.r_[np.arange(nf), np.arange(nf)]
    cols = np.r_[k, k + 1]
    return sparse.csr_matrix((np.r_[1.0 - t, t], (rows, cols)), shape=(nf, nc))


def _exact(frame: GeoFrame, x: NDArray, y: NDArray) -> tuple[NDArray, NDArray]:
    """(lat, lon) (len(y), len(x)) [deg] of the nodes, lon continuous around ``lon0``."""
    xx, yy = np.meshgrid(x, y)
    lat, lon = frame.to_geodetic(xx, yy)
    # Unwrapped near the origin so a domain across the antimeridian stays continuous.
    return lat, frame.lon0 + ((lon - frame.lon0 + 180.0) % 360.0 - 180.0)


def geodetic_grid(frame: GeoFrame, x: NDArray, y: NDArray) -> tuple[NDArray, NDArray]:
    """(lat, lon) (ny, nx) [deg] of every local node, to within ``_LATTICE_TOL`` metres.

    ``frame.to_geodetic`` costs ~1.5 µs a point (1.5 s for a 1000 × 1000 grid), so it runs
    on a lattice of every 16th node and the map, smooth over a domain, is interpolated
    bilinearly between. The error — about h²·tan(lat)/(8·R) for lattice cells of h metres,
    2 mm for h = 320 m at 48° — is measured at the lattice's cell and edge midpoints, and
    the lattice refined until it is below 5 mm.
    """
    stride = _LATTICE_STRIDE
    while True:
        ix, iy = _lattice(x.size, stride), _lattice(y.size, stride)
        lat_c, lon_c = _exact(frame, x[ix], y[iy])
        if ix.size == x.size and iy.size == y.size:
            return lat_c, lon_c
        wx, wy = _weights(x, ix), _weights(y, iy)
        cx, cy = _midpoints(ix), _midpoints(iy)
        lat_e, lon_e = _exact(frame, x[cx], y[cy])
        lat_i = _bilinear(wy[cy], lat_c, wx[cx])
        lon_i = _bilinear(wy[cy], lon_c, wx[cx])
        err = M_PER_DEG * np.hypot(lat_i - lat_e, (lon_i - lon_e) * np.cos(np.radians(lat_e)))
        if err.max() <= _LATTICE_TOL or stride == 1:
            return _bilinear(wy, lat_c, wx), _bilinear(wy, lon_c, wx)
        stride //= 2


def _bilinear(wy: sparse.csr_matrix, c: NDArray, wx: sparse.csr_matrix) -> NDArray:
    """Wy · C · Wxᵀ: the separable bilinear interpolation of the lattice values ``c``."""
    return np.asarray((wx @ np.asarray(wy @ c).T).T)
