"""Interpolation on regular grids, shared by the terrain and the density field.

Written by hand rather than with ``scipy.interpolate.RegularGridInterpolator`` because the
terrain lookup sits in the planners' hot path: this fused numba kernel is several times
faster on millions of points (``benchmarks/bench_environment.py``), and the plain-numpy
reference beside it is what the tests compare it against.
"""

from __future__ import annotations

import numba
import numpy as np

#: Below this many points the serial kernel runs: waking the worker threads costs more
#: than it saves (milliseconds on a loaded machine).
PARALLEL_MIN_POINTS = 8192


@numba.njit(cache=True, inline="always")
def _bilinear_at(values, x0, y0, inv_dx, inv_dy, px, py):  # pragma: no cover - jit
    ny, nx = values.shape
    # Clamp to the grid: outside it the edge value holds.
    fx = min(max((px - x0) * inv_dx, 0.0), nx - 1.0)
    fy = min(max((py - y0) * inv_dy, 0.0), ny - 1.0)
    ix = min(int(fx), nx - 2)
    iy = min(int(fy), ny - 2)
    tx = fx - ix
    ty = fy - iy
    v00 = values[iy, ix]
    v01 = values[iy, ix + 1]
    v10 = values[iy + 1, ix]
    v11 = values[iy + 1, ix + 1]
    return (v00 * (1.0 - tx) + v01 * tx) * (1.0 - ty) + (v10 * (1.0 - tx) + v11 * tx) * ty


@numba.njit(cache=True, parallel=True)
def _bilinear_parallel(values, x0, y0, inv_dx, inv_dy, qx, qy, out):  # pragma: no cover
    for i in numba.prange(qx.size):
        out[i] = _bilinear_at(values, x0, y0, inv_dx, inv_dy, qx[i], qy[i])


@numba.njit(cache=True)
def _bilinear_serial(values, x0, y0, inv_dx, inv_dy, qx, qy, out):  # pragma: no cover
    for i in range(qx.size):
        out[i] = _bilinear_at(values, x0, y0, inv_dx, inv_dy, qx[i], qy[i])


def bilinear(values: np.ndarray, x: np.ndarray, y: np.ndarray, qx, qy) -> np.ndarray:
    """Bilinear interpolation of ``values[iy, ix]`` on a regular grid, clamped at the edges.

    Parameters
    ----------
    values : ndarray, shape (ny, nx)
        Grid values, row index along y.
    x, y : ndarray, shapes (nx,) and (ny,)
        Uniformly spaced, increasing node coordinates [m].
    qx, qy : array_like
        Query coordinates [m], broadcastable to one shape.

    Returns
    -------
    ndarray
        Interpolated values with the broadcast shape of ``qx`` and ``qy``.
    """
    qx, qy = np.broadcast_arrays(np.asarray(qx, dtype=np.float64), np.asarray(qy, np.float64))
    shape = qx.shape
    out = np.empty(qx.size)
    kernel = _bilinear_parallel if qx.size >= PARALLEL_MIN_POINTS else _bilinear_serial
    kernel(
        np.ascontiguousarray(values, dtype=np.float64),
        float(x[0]),
        float(y[0]),
        (len(x) - 1) / float(x[-1] - x[0]),
        (len(y) - 1) / float(y[-1] - y[0]),
        np.ascontiguousarray(qx).ravel(),
        np.ascontiguousarray(qy).ravel(),
        out,
    )
    return out.reshape(shape)


def bilinear_reference(values: np.ndarray, x: np.ndarray, y: np.ndarray, qx, qy) -> np.ndarray:
    """Plain-numpy twin of :func:`bilinear`, kept for the tests."""
    qx, qy = np.broadcast_arrays(np.asarray(qx, dtype=np.float64), np.asarray(qy, np.float64))
    ny, nx = values.shape
    fx = np.clip((qx - x[0]) * (nx - 1) / (x[-1] - x[0]), 0.0, nx - 1.0)
    fy = np.clip((qy - y[0]) * (ny - 1) / (y[-1] - y[0]), 0.0, ny - 1.0)
    ix = np.minimum(fx.astype(np.int64), nx - 2)
    iy = np.minimum(fy.astype(np.int64), ny - 2)
    tx = fx - ix
    ty = fy - iy
    return (values[iy, ix] * (1 - tx) + values[iy, ix + 1] * tx) * (1 - ty) + (
        values[iy + 1, ix] * (1 - tx) + values[iy + 1, ix + 1] * tx
    ) * ty
