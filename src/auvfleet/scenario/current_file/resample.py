"""The file's lat/lon block around the domain, read and resampled bilinearly onto the local grid."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from auvfleet.scenario.current_file.variables import one_line

__all__ = [
    "bilinear_weights",
    "latitude_block",
    "longitude_block",
    "node_count",
    "read_block",
    "resample",
]

# Speeds beyond this are no ocean current (the fastest tidal races reach ~10 m/s): most
# likely fill values the file does not declare, which would otherwise fly the AUVs off.
_MAX_PLAUSIBLE_SPEED = 100.0  # [m/s]


def latitude_block(lat_file: NDArray, q_lat: NDArray) -> tuple[NDArray, NDArray, bool]:
    """File indices of the latitudes to read (ascending in latitude), their values, and
    whether the file covers ``q_lat`` to within half a cell."""
    order = np.argsort(lat_file)
    nodes = lat_file[order]
    lo, hi = float(q_lat.min()), float(q_lat.max())
    covered = (
        lo >= nodes[0] - 0.5 * (nodes[1] - nodes[0]) - 1e-9
        and hi <= nodes[-1] + 0.5 * (nodes[-1] - nodes[-2]) + 1e-9
    )
    i0, i1 = _bracket_range(nodes, lo, hi)
    return order[i0 : i1 + 1], nodes[i0 : i1 + 1], covered


def longitude_block(
    lon_file: NDArray, q_lon: NDArray, lon_ref: float
) -> tuple[NDArray, NDArray, NDArray, bool]:
    """As :func:`latitude_block` for longitude, in 0–360 or −180–180 alike and across the seam of
    a global file; also returns the queries in the nodes' convention."""
    order = np.argsort(lon_file)
    nodes = lon_file[order]
    step = float(np.median(np.diff(nodes)))
    if nodes[-1] - nodes[0] >= 360.0 - 1e-6:  # a repeated seam column (-180 and 180)
        order, nodes = order[:-1], nodes[:-1]
    periodic = nodes[-1] - nodes[0] + step >= 360.0 - 1e-6  # a global file
    if periodic:
        # Unwrap the domain around its own origin, then lay two turns of the file's nodes
        # end to end, so that a domain across the file's seam reads one run on each side.
        q = lon_ref + _wrap180(q_lon - lon_ref)
        q = q - 360.0 * math.floor((float(q.min()) - nodes[0]) / 360.0)
        order = np.concatenate([order, order])
        nodes = np.concatenate([nodes, nodes + 360.0])
        covered = True
    else:
        centre = 0.5 * (nodes[0] + nodes[-1])
        q = centre + _wrap180(q_lon - centre)
        covered = (
            float(q.min()) >= nodes[0] - 0.5 * (nodes[1] - nodes[0]) - 1e-9
            and float(q.max()) <= nodes[-1] + 0.5 * (nodes[-1] - nodes[-2]) + 1e-9
        )
    i0, i1 = _bracket_range(nodes, float(q.min()), float(q.max()))
    return order[i0 : i1 + 1], nodes[i0 : i1 + 1], q, covered


def _bracket_range(nodes: NDArray, lo: float, hi: float) -> tuple[int, int]:
    """First and last index of the increasing ``nodes`` enclosing [lo, hi], at least two."""
    n = nodes.size
    i0 = int(np.clip(np.searchsorted(nodes, lo, side="right") - 1, 0, n - 2))
    i1 = int(np.clip(np.searchsorted(nodes, hi, side="left"), i0 + 1, n - 1))
    return i0, i1


def bilinear_weights(
    lat_nodes: NDArray, lon_nodes: NDArray, q_lat: NDArray, q_lon: NDArray
) -> list[tuple[NDArray, NDArray]]:
    """(flat index into a (lat, lon) block, weight) of the four corners of each query."""
    iy, wy = _cell(lat_nodes, q_lat.ravel())
    ix, wx = _cell(lon_nodes, q_lon.ravel())
    n_lon = lon_nodes.size
    return [
        (iy * n_lon + ix, (1.0 - wy) * (1.0 - wx)),
        (iy * n_lon + ix + 1, (1.0 - wy) * wx),
        ((iy + 1) * n_lon + ix, wy * (1.0 - wx)),
        ((iy + 1) * n_lon + ix + 1, wy * wx),
    ]


def _cell(nodes: NDArray, q: NDArray) -> tuple[NDArray, NDArray]:
    """Lower node index and weight of the upper node of each query, clamped to the nodes
    (the file may fall short of the domain by up to half a cell)."""
    k = np.clip(np.searchsorted(nodes, q, side="right") - 1, 0, nodes.size - 2)
    w = np.clip((q - nodes[k]) / (nodes[k + 1] - nodes[k]), 0.0, 1.0)
    return k, w


def node_count(interval: tuple[float, float], cell: float, max_nodes: int) -> int:
    if not (math.isfinite(cell) and cell > 0.0):
        return max_nodes
    count = math.ceil((interval[1] - interval[0]) / cell - 1e-9) + 1
    return int(min(max(count, 2), max_nodes))


# --- reading and resampling ------------------------------------------------------------------


def read_block(
    var: xr.DataArray, select: dict[str, NDArray], order: list[str], name: str, fail
) -> NDArray:
    """``var`` at the given indices of each dimension, with its axes in ``order``.

    Each dimension is read as one contiguous slice (the subset around the domain, not the
    whole variable), except longitude across a global file's seam, read as two; the wanted
    indices, in the wanted order, are then taken from what was read.
    """
    lon_dim = order[-1]
    slices: dict[str, list[slice]] = {}
    positions: dict[str, NDArray] = {}
    for dim, index in select.items():
        index = np.asarray(index, dtype=np.int64)
        if dim == lon_dim:
            read = np.unique(index)
            cuts = np.flatnonzero(np.diff(read) != 1) + 1
            slices[dim] = [slice(int(r[0]), int(r[-1]) + 1) for r in np.split(read, cuts)]
        else:
            read = np.arange(index.min(), index.max() + 1)
            slices[dim] = [slice(int(read[0]), int(read[-1]) + 1)]
        positions[dim] = np.searchsorted(read, index)
    fixed = {dim: parts[0] for dim, parts in slices.items() if dim != lon_dim}
    try:
        pieces = [
            var.isel({**fixed, lon_dim: part}).transpose(*order).values for part in slices[lon_dim]
        ]
    except Exception as exc:  # truncated data, a failing filter: the file is unreadable
        raise fail(f"cannot read variable {name!r} ({one_line(exc)})") from exc
    block = pieces[0] if len(pieces) == 1 else np.concatenate(pieces, axis=-1)
    for axis, dim in enumerate(order):
        pos = positions[dim]
        straight = np.arange(block.shape[axis])
        if np.array_equal(pos, straight):
            continue
        if np.array_equal(pos, straight[::-1]):
            block = np.flip(block, axis=axis)  # descending latitude or depth: a view, no copy
        else:
            block = np.take(block, pos, axis=axis)
    return block


def resample(
    block: NDArray,
    scale: float,
    weights: list[tuple[NDArray, NDArray]],
    shape: tuple[int, int],
    name: str,
    fail,
) -> NDArray[np.float64]:
    """Bilinear resampling of ``block`` (nt, nl, n_lat, n_lon) onto the local grid of
    ``shape`` (ny, nx), converted to m/s by ``scale``: (nt, nl, ny, nx)."""
    nt, nl, n_lat, n_lon = block.shape
    # float32 stays float32 (half the memory traffic); the weighted sum is float64.
    dtype = np.float32 if block.dtype == np.float32 else np.float64
    flat = np.array(block.reshape(nt * nl, n_lat * n_lon), dtype=dtype)
    land = np.isnan(flat)
    if land.all():
        raise fail(f"variable {name!r} has no valid current over the domain (all land or fill)")
    flat[land] = 0.0  # no current on land, or below the seabed
    if not np.all(np.isfinite(flat)):
        raise fail(f"variable {name!r} has infinite values over the domain")
    peak = float(np.max(np.abs(flat))) * scale
    if peak > _MAX_PLAUSIBLE_SPEED:
        raise fail(
            f"variable {name!r} reaches {peak:.4g} m/s over the domain: not a current "
            "(a fill value without _FillValue or missing_value?)"
        )
    # One gather per corner for every time and depth at once, accumulated in place in the
    # data's own precision: temporaries of the whole block are what this step costs.
    out = np.empty((nt * nl, shape[0] * shape[1]), dtype=dtype)
    term = np.empty_like(out)
    for k, (index, weight) in enumerate(weights):
        np.take(flat, index, axis=1, out=out if k == 0 else term)
        if k == 0:
            out *= weight.astype(dtype)
        else:
            term *= weight.astype(dtype)
            out += term
    del term
    result = out.astype(np.float64).reshape(nt, nl, *shape)
    if scale != 1.0:
        result *= scale
    return result


def _wrap180(lon: NDArray) -> NDArray:
    return (np.asarray(lon, dtype=np.float64) + 180.0) % 360.0 - 180.0
