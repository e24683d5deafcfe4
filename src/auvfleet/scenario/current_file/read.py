"""A current file read onto a uniform local grid: the entry point and the time and depth axes."""

from __future__ import annotations

import datetime as dt
import math
from pathlib import Path

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from auvfleet.scenario.current_file.resample import (
    bilinear_weights,
    latitude_block,
    longitude_block,
    node_count,
    read_block,
    resample,
)
from auvfleet.scenario.current_file.variables import (
    coordinate_axes,
    dims_text,
    one_line,
    speed_factor,
    velocity_names,
)
from auvfleet.scenario.geo import GeoFrame, metres_per_degree

__all__ = ["CurrentFileError", "read_current_file"]


class CurrentFileError(ValueError):
    """A current file that cannot be used: one line naming the file and the problem."""


def read_current_file(
    path: Path,
    frame: GeoFrame,
    x_range: tuple[float, float],
    y_range: tuple[float, float],
    *,
    u: str | None = None,
    v: str | None = None,
    start_time: str | None = None,
    max_nodes: int = 200,
) -> dict[str, NDArray[np.float64]]:
    """The file's current on a uniform local grid covering the domain.

    Parameters
    ----------
    path : Path
        The NetCDF file.
    frame : GeoFrame
        The scenario's local frame: origin (lat0, lon0) [deg] at x = y = 0 and the sea
        surface ``z_surface`` [m].
    x_range, y_range : tuple of float
        The domain (min, max) along x (east) and y (north) [m].
    u, v : str, optional
        Names of the eastward and northward velocity variables (give both); by default
        the first pair found of ``uo``/``vo``, ``water_u``/``water_v``, ``ugos``/``vgos``,
        ``uos``/``vos``, ``u``/``v``, then variables with the standard names
        ``eastward_sea_water_velocity``/``northward_sea_water_velocity`` (or their
        surface and geostrophic variants).
    start_time : str, optional
        ISO 8601 time of the file at the mission's t = 0, e.g. ``"2024-03-01T06:00:00Z"``
        (UTC without a zone); by default the file's first time.
    max_nodes : int, optional
        Largest number of grid nodes along x and along y.

    Returns
    -------
    dict
        The keyword arguments of :class:`~auvfleet.environment.currents.LayeredCurrent`:
        ``x`` (nx,), ``y`` (ny,) [m], uniform and spanning ``x_range``, ``y_range``
        exactly, at about the file's cell size (2 to ``max_nodes`` nodes per axis);
        ``layers_z`` (nl,) [m], z = z_surface − depth of each depth level, increasing
        (deepest first), or ``[z_surface]`` for a surface-only product; ``t`` (nt,) [s]
        from the mission's t = 0, starting with the snapshot at or just before
        ``start_time`` (so ``t[0] <= 0``), a single snapshot for a one-time file; ``u``,
        ``v`` (nt, nl, ny, nx) [m/s], finite, 0 on land.

    Raises
    ------
    CurrentFileError
        The file is missing, unreadable or not NetCDF; has no (or not the named) velocity
        variables, or variables with unexpected dimensions, units or coordinates; does not
        cover the domain; holds no valid current over it; or ``start_time`` is not an ISO
        8601 time within the file's time range.
    ValueError
        ``x_range``, ``y_range`` or ``max_nodes`` are not valid.
    """
    path = Path(path)
    x_lo, x_hi = _interval("x_range", x_range)
    y_lo, y_hi = _interval("y_range", y_range)
    if isinstance(max_nodes, bool) or int(max_nodes) != max_nodes or max_nodes < 2:
        raise ValueError(f"max_nodes must be an integer >= 2, got {max_nodes!r}")
    start = None if start_time is None else _parse_time(path, start_time)
    if not path.is_file():
        raise CurrentFileError(f"{path}: no such file")
    try:
        ds = xr.open_dataset(path, decode_timedelta=False)
    except Exception as exc:  # any backend failure: truncated, not NetCDF, unreadable
        raise CurrentFileError(f"{path}: cannot read as NetCDF ({one_line(exc)})") from exc
    with ds:
        return _read(path, ds, frame, (x_lo, x_hi), (y_lo, y_hi), u, v, start, int(max_nodes))


def _read(
    path: Path,
    ds: xr.Dataset,
    frame: GeoFrame,
    x_range: tuple[float, float],
    y_range: tuple[float, float],
    u_name: str | None,
    v_name: str | None,
    start: np.datetime64 | None,
    max_nodes: int,
) -> dict[str, NDArray[np.float64]]:
    def fail(problem: str) -> CurrentFileError:
        return CurrentFileError(f"{path}: {problem}")

    u_name, v_name = velocity_names(ds, u_name, v_name, fail)
    u_var, v_var = ds[u_name], ds[v_name]
    if u_var.dims != v_var.dims or u_var.shape != v_var.shape:
        raise fail(
            f"variables {u_name!r} {dims_text(u_var)} and {v_name!r} {dims_text(v_var)} "
            "are not on the same grid"
        )
    axes = coordinate_axes(ds, u_var, u_name, fail)
    u_scale = speed_factor(u_var, u_name, fail)
    v_scale = speed_factor(v_var, v_name, fail)

    # --- time: sorted, the snapshots from the one at or before start_time on ------------
    tdim, times = axes["time"]
    order_t = np.argsort(times, kind="stable")
    times_sorted = times[order_t]
    repeated = times_sorted[1:][np.diff(times_sorted) == np.timedelta64(0, "us")]
    if repeated.size:
        raise fail(f"time coordinate {tdim!r} repeats the time {_iso(repeated[0])}")
    first, last = times_sorted[0], times_sorted[-1]
    if start is None:
        start = first
    elif times.size == 1 and start != first:
        raise fail(
            f"start_time {_iso(start)} is not the file's only time {_iso(first)} "
            "(a one-time file is a steady field: leave start_time out)"
        )
    elif not first <= start <= last:
        raise fail(
            f"start_time {_iso(start)} is outside the file's time range "
            f"{_iso(first)} to {_iso(last)}"
        )
    k0 = int(np.searchsorted(times_sorted, start, side="right")) - 1
    t_index = order_t[k0:]
    t = (times_sorted[k0:] - start) / np.timedelta64(1, "s")

    # --- depth: one layer per level, z increasing (deepest first) ------------------------
    if "depth" in axes:
        ddim, depth = axes["depth"]
        z = frame.z_surface - depth
        d_index = np.argsort(z, kind="stable")
        layers_z = z[d_index]
        if np.any(np.diff(layers_z) == 0.0):
            raise fail(f"depth coordinate {ddim!r} repeats a depth")
    else:
        ddim, d_index = None, None
        layers_z = np.array([float(frame.z_surface)])

    # --- horizontal: the local grid and its nodes' (lat, lon) ----------------------------
    lat_dim, lat_file = axes["lat"]
    lon_dim, lon_file = axes["lon"]
    corner_lat, _ = frame.to_geodetic(
        [x_range[0], x_range[1], x_range[0], x_range[1]],
        [y_range[0], y_range[0], y_range[1], y_range[1]],
    )
    m_lat, m_lon = metres_per_degree(float(np.mean(corner_lat)))
    # About the file's own cell size: finer adds no information, coarser loses some.
    cell_x = float(np.median(np.abs(np.diff(lon_file)))) * m_lon
    cell_y = float(np.median(np.abs(np.diff(lat_file)))) * m_lat
    x = np.linspace(*x_range, node_count(x_range, cell_x, max_nodes))
    y = np.linspace(*y_range, node_count(y_range, cell_y, max_nodes))
    gx, gy = np.meshgrid(x, y)
    q_lat, q_lon = frame.to_geodetic(gx, gy)

    lat_block, lat_nodes, lat_ok = latitude_block(lat_file, q_lat)
    lon_block, lon_nodes, q_lon, lon_ok = longitude_block(lon_file, q_lon, frame.lon0)
    if not (lat_ok and lon_ok):
        raise fail(
            "does not cover the domain: domain lat "
            f"{q_lat.min():.5f} to {q_lat.max():.5f}, lon {q_lon.min():.5f} to "
            f"{q_lon.max():.5f}; file lat {lat_file.min():.5f} to {lat_file.max():.5f}, "
            f"lon {lon_file.min():.5f} to {lon_file.max():.5f} [deg]"
        )
    weights = bilinear_weights(lat_nodes, lon_nodes, q_lat, q_lon)

    # --- read the block and resample it ------------------------------------------------
    select = {tdim: t_index, lat_dim: lat_block, lon_dim: lon_block}
    if ddim is not None:
        select[ddim] = d_index
    order = [tdim, *([ddim] if ddim is not None else []), lat_dim, lon_dim]
    out = {}
    for key, name, var, scale in (("u", u_name, u_var, u_scale), ("v", v_name, v_var, v_scale)):
        block = read_block(var, select, order, name, fail)
        if ddim is None:
            block = block[:, np.newaxis]  # a surface product: its one layer
        out[key] = resample(block, scale, weights, gx.shape, name, fail)
    return {"x": x, "y": y, "layers_z": layers_z, "t": t, "u": out["u"], "v": out["v"]}


def _interval(name: str, interval: tuple[float, float]) -> tuple[float, float]:
    lo, hi = (float(c) for c in interval)
    if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
        raise ValueError(f"{name} must be an interval (min, max) with max > min, got {interval}")
    return lo, hi


def _parse_time(path: Path, text: str) -> np.datetime64:
    """An ISO 8601 time (``Z``, an offset, or none for UTC) as naive-UTC datetime64[us]."""
    try:
        when = dt.datetime.fromisoformat(str(text).strip())
    except ValueError:
        raise CurrentFileError(
            f"{path}: start_time {text!r} is not an ISO 8601 time such as '2024-03-01T06:00:00Z'"
        ) from None
    if when.tzinfo is not None:
        when = when.astimezone(dt.UTC).replace(tzinfo=None)
    return np.datetime64(when, "us")


def _iso(when: np.datetime64) -> str:
    return f"{np.datetime_as_string(when, unit='s')}Z"
