"""The interpolation kernels of :class:`~auvfleet.environment.currents.LayeredCurrent`.

numba kernels that look a stored layered field up at points and times (bilinear in x, y,
linear in z and t, clamped): :func:`velocity_range` and its threaded driver
:func:`velocity_parallel` for many points, :func:`current_at` for one point inside other
kernels. :func:`_velocity_reference` is their plain-numpy twin, kept for the tests.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["bracket_numpy", "current_at", "flatten_query", "velocity_parallel", "velocity_range"]

# Points per task of the parallel kernel.
_CHUNK = 1024


def flatten_query(points: ArrayLike, t: ArrayLike):
    """Points as a C-contiguous (N, 3) array and t as (1,) (shared) or (N,) (per point)."""
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim < 1 or pts.shape[-1] != 3:
        raise ValueError(f"points must have shape (..., 3), got {pts.shape}")
    lead = pts.shape[:-1]
    flat = np.ascontiguousarray(pts.reshape(-1, 3))
    times = np.asarray(t, dtype=np.float64)
    try:
        np.broadcast_to(times, lead)
    except ValueError:
        raise ValueError(
            f"t of shape {times.shape} does not broadcast to the points' shape {lead}"
        ) from None
    if times.size == 1:
        tq = times.reshape(1).copy()
    else:
        tq = np.ascontiguousarray(np.broadcast_to(times, lead)).reshape(-1)
    return flat, tq, lead


def bracket_numpy(nodes: NDArray[np.float64], q: NDArray[np.float64]):
    """Lower and upper node index and weight of the upper node, clamped to the node range."""
    n = nodes.size
    if n == 1:
        zero = np.zeros(q.shape, dtype=np.int64)
        return zero, zero, np.zeros(q.shape)
    k0 = np.clip(np.searchsorted(nodes, q, side="right") - 1, 0, n - 2)
    w = np.clip((q - nodes[k0]) / (nodes[k0 + 1] - nodes[k0]), 0.0, 1.0)
    return k0, k0 + 1, w


# --- the interpolation kernel -----------------------------------------------------------------


@numba.njit(cache=True)
def _bracket(nodes, inv_step, q):  # pragma: no cover - jit
    n = nodes.shape[0]
    if n == 1 or q <= nodes[0]:
        return 0, min(1, n - 1), 0.0
    if q >= nodes[n - 1]:
        return n - 2, n - 1, 1.0
    # Guess the cell as if the nodes were evenly spaced (inv_step = (n − 1)/span), then walk
    # to the right one: at most a step for snapshot times and typical layers, where a
    # bisection of random queries costs ~50 ns a point in mispredicted branches.
    k = min(int((q - nodes[0]) * inv_step), n - 2)
    while q < nodes[k]:
        k -= 1
    while q >= nodes[k + 1]:
        k += 1
    return k, k + 1, (q - nodes[k]) / (nodes[k + 1] - nodes[k])


@numba.njit(cache=True)
def _bilerp(uv, it, iz, iy, ix, ty, tx):  # pragma: no cover - jit
    a = (1.0 - ty) * (1.0 - tx)
    b = (1.0 - ty) * tx
    c = ty * (1.0 - tx)
    d = ty * tx
    u = a * uv[it, iz, iy, ix, 0] + b * uv[it, iz, iy, ix + 1, 0]
    u += c * uv[it, iz, iy + 1, ix, 0] + d * uv[it, iz, iy + 1, ix + 1, 0]
    v = a * uv[it, iz, iy, ix, 1] + b * uv[it, iz, iy, ix + 1, 1]
    v += c * uv[it, iz, iy + 1, ix, 1] + d * uv[it, iz, iy + 1, ix + 1, 1]
    return u, v


@numba.njit(cache=True)
def velocity_range(start, stop, pts, tq, geom, zs, ts, uv, out):  # pragma: no cover - jit
    # The per-point body is written out in the loop on purpose: as a called function (even
    # inlined) it ran at half the speed. The geometry is unpacked before the loop for the
    # same reason: read inside it, it is reloaded for every point.
    x0, inv_dx, y0, inv_dy, inv_dz, inv_dt = geom[0], geom[1], geom[2], geom[3], geom[4], geom[5]
    ny = uv.shape[2]
    nx = uv.shape[3]
    shared_t = tq.shape[0] == 1
    for i in range(start, stop):
        px = pts[i, 0]
        py = pts[i, 1]
        pz = pts[i, 2]
        tt = tq[0] if shared_t else tq[i]
        if np.isnan(px) or np.isnan(py) or np.isnan(pz) or np.isnan(tt):
            out[i, 0] = np.nan
            out[i, 1] = np.nan
            out[i, 2] = np.nan
            continue
        # Clamp to the grid: outside it the edge value holds.
        fx = min(max((px - x0) * inv_dx, 0.0), nx - 1.0)
        fy = min(max((py - y0) * inv_dy, 0.0), ny - 1.0)
        ix = min(int(fx), nx - 2)
        iy = min(int(fy), ny - 2)
        tx = fx - ix
        ty = fy - iy
        iz0, iz1, wz = _bracket(zs, inv_dz, pz)
        it0, it1, wt = _bracket(ts, inv_dt, tt)
        u00, v00 = _bilerp(uv, it0, iz0, iy, ix, ty, tx)
        u01, v01 = _bilerp(uv, it0, iz1, iy, ix, ty, tx)
        u10, v10 = _bilerp(uv, it1, iz0, iy, ix, ty, tx)
        u11, v11 = _bilerp(uv, it1, iz1, iy, ix, ty, tx)
        out[i, 0] = (1.0 - wt) * ((1.0 - wz) * u00 + wz * u01) + wt * ((1.0 - wz) * u10 + wz * u11)
        out[i, 1] = (1.0 - wt) * ((1.0 - wz) * v00 + wz * v01) + wt * ((1.0 - wz) * v10 + wz * v11)
        out[i, 2] = 0.0


@numba.njit(cache=True, inline="always")
def _bilerp_flat(flat, q, sx, sy, ty, tx):  # pragma: no cover - jit
    # _bilerp on the (nt, ny, nx, nl, 2) layout flattened, from the node at offset q (its
    # u; v follows it), x + 1 at q + sx, y + 1 at q + sy: the same products and sums, in
    # the same order.
    a = (1.0 - ty) * (1.0 - tx)
    b = (1.0 - ty) * tx
    c = ty * (1.0 - tx)
    d = ty * tx
    u = a * flat[q] + b * flat[q + sx]
    u += c * flat[q + sy] + d * flat[q + sy + sx]
    v = a * flat[q + 1] + b * flat[q + sx + 1]
    v += c * flat[q + sy + 1] + d * flat[q + sy + sx + 1]
    return u, v


@numba.njit(cache=True, inline="always")
def current_at(px, py, pz, tt, geom, zs, ts, uvn, flat):  # pragma: no cover - jit
    """Current (u, v) [m/s] at one point and time, for use inside other numba kernels.

    Same interpolation as :meth:`LayeredCurrent.velocity` (bilinear in x, y, linear in z and
    t, clamped), on the arrays of :meth:`LayeredCurrent.kernel_arrays`. ``uvn`` is
    (nt, ny, nx, nl, 2): the layers of a node are adjacent, so the (z, x) corners of a
    lookup share cache lines, and a lookup clamped in z or t (weight exactly 0 or 1) reads
    the one layer or snapshot it uses for both ends of its bracket. Otherwise the
    arithmetic is the velocity kernel's, operation for operation: the values are the same
    (an end of weight 0 contributes 0·u either way; the stored field is finite).

    ``flat`` is ``uvn.reshape(-1)``, taken once outside the caller's loop (a reshape per
    call costs more than the lookup). The 16 corners are read from it at offsets computed
    here: numba fixes up a possibly negative index on every axis of every read, five per
    corner of ``uvn`` against one of ``flat``, which made the lookup a quarter slower.
    """
    ny = uvn.shape[1]
    nx = uvn.shape[2]
    nl = uvn.shape[3]
    fx = min(max((px - geom[0]) * geom[1], 0.0), nx - 1.0)
    fy = min(max((py - geom[2]) * geom[3], 0.0), ny - 1.0)
    ix = min(int(fx), nx - 2)
    iy = min(int(fy), ny - 2)
    tx = fx - ix
    ty = fy - iy
    iz0, iz1, wz = _bracket(zs, geom[4], pz)
    it0, it1, wt = _bracket(ts, geom[5], tt)
    if wz == 0.0:
        iz1 = iz0
    elif wz == 1.0:
        iz0 = iz1
    if wt == 0.0:
        it1 = it0
    elif wt == 1.0:
        it0 = it1
    # Strides of flat for x, y and t; the node (it, iy, ix, iz) starts at its offset.
    sx = 2 * nl
    sy = nx * sx
    st = ny * sy
    row = iy * sy + ix * sx
    u00, v00 = _bilerp_flat(flat, it0 * st + row + 2 * iz0, sx, sy, ty, tx)
    u01, v01 = _bilerp_flat(flat, it0 * st + row + 2 * iz1, sx, sy, ty, tx)
    u10, v10 = _bilerp_flat(flat, it1 * st + row + 2 * iz0, sx, sy, ty, tx)
    u11, v11 = _bilerp_flat(flat, it1 * st + row + 2 * iz1, sx, sy, ty, tx)
    u = (1.0 - wt) * ((1.0 - wz) * u00 + wz * u01) + wt * ((1.0 - wz) * u10 + wz * u11)
    v = (1.0 - wt) * ((1.0 - wz) * v00 + wz * v01) + wt * ((1.0 - wz) * v10 + wz * v11)
    return u, v


@numba.njit(cache=True, parallel=True)
def velocity_parallel(pts, tq, geom, zs, ts, uv, out):  # pragma: no cover - jit
    # Chunks of points go to the threads; each point writes only its own row with the same
    # code as the serial path, so the result depends neither on the threads nor the path.
    n = pts.shape[0]
    for chunk in numba.prange((n + _CHUNK - 1) // _CHUNK):
        start = chunk * _CHUNK
        velocity_range(start, min(n, start + _CHUNK), pts, tq, geom, zs, ts, uv, out)


def _velocity_reference(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    layers_z: NDArray[np.float64],
    t_grid: NDArray[np.float64],
    u: NDArray[np.float64],
    v: NDArray[np.float64],
    points: ArrayLike,
    t: ArrayLike,
) -> NDArray[np.float64]:
    """Plain-numpy twin of :meth:`LayeredCurrent.velocity`, kept for the tests.

    Same semantics, independent code path: every axis is bracketed with ``searchsorted``
    (the kernel uses index arithmetic on the uniform x, y grid) and the 16 corner values
    are gathered with fancy indexing.
    """
    flat, tq, lead = flatten_query(points, t)
    tq = np.broadcast_to(tq, flat.shape[:1])
    ix0, ix1, wx = bracket_numpy(x, flat[:, 0])
    iy0, iy1, wy = bracket_numpy(y, flat[:, 1])
    iz0, iz1, wz = bracket_numpy(layers_z, flat[:, 2])
    it0, it1, wt = bracket_numpy(t_grid, tq)
    out = np.zeros(flat.shape)
    for comp, field in enumerate((u, v)):
        acc = np.zeros(flat.shape[0])
        for it, at in ((it0, 1.0 - wt), (it1, wt)):
            for iz, az in ((iz0, 1.0 - wz), (iz1, wz)):
                for iy, ay in ((iy0, 1.0 - wy), (iy1, wy)):
                    for ix, ax in ((ix0, 1.0 - wx), (ix1, wx)):
                        acc += at * az * ay * ax * field[it, iz, iy, ix]
        out[:, comp] = acc
    out[np.isnan(flat).any(axis=1) | np.isnan(tq)] = np.nan
    return out.reshape((*lead, 3))
