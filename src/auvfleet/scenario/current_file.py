"""Ocean-current files (NetCDF) resampled onto a geo scenario's local grid.

:func:`read_current_file` reads the eastward and northward velocity of a CMEMS
(``uo``/``vo``), HYCOM (``water_u``/``water_v``) or surface-only (``ugos``/``vgos``,
``uos``/``vos``, ``u``/``v``, or any pair with the CF standard names) product and returns
it in the layout of :class:`~auvfleet.environment.currents.LayeredCurrent`: a uniform
(x, y) grid over the domain, one layer per depth level at z = z_surface − depth, and one
snapshot per file time from the mission's start on, t [s] from the mission's t = 0.

:func:`write_cmems_netcdf` writes a CF-1.8 file in the CMEMS layout, the format of the
synthetic current files shipped with built-in scenarios.

Resampling: every local node's (lat, lon) is found with :meth:`GeoFrame.to_geodetic` and
the file's field is interpolated bilinearly in its own lat/lon grid there, with one index
computation applied to every time and depth at once. Only the lat/lon block around the
domain is read from the file. Land, fill values and NaN count as no current (0 m/s).
"""

from __future__ import annotations

import datetime as dt
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from auvfleet import __version__
from auvfleet._atomic import atomic_path
from auvfleet.scenario.geo import GeoFrame, metres_per_degree

__all__ = ["CurrentFileError", "read_current_file", "write_cmems_netcdf"]


class CurrentFileError(ValueError):
    """A current file that cannot be used: one line naming the file and the problem."""


# Variable pairs tried in this order when ``u``/``v`` are not given: the product names
# first (they are unambiguous), then the CF standard names.
_NAME_PAIRS = (("uo", "vo"), ("water_u", "water_v"), ("ugos", "vgos"), ("uos", "vos"), ("u", "v"))
_STANDARD_NAME_PAIRS = tuple(
    (
        f"{prefix}eastward_sea_water_velocity{suffix}",
        f"{prefix}northward_sea_water_velocity{suffix}",
    )
    for prefix, suffix in (
        ("", ""),
        ("surface_", ""),
        ("surface_geostrophic_", ""),
        ("surface_geostrophic_", "_assuming_mean_sea_level_for_geoid"),
        ("surface_geostrophic_", "_assuming_sea_level_for_geoid"),
    )
)

_LAT_NAMES = {"lat", "latitude", "nav_lat"}
_LON_NAMES = {"lon", "longitude", "nav_lon"}
_DEPTH_NAMES = {"depth", "lev", "z", "deptht", "depthu", "depthv"}
_TIME_NAMES = {"time", "time_counter"}
_NORTH_UNITS = {"degrees_north", "degree_north", "degrees_n", "degree_n", "degreesn", "degreen"}
_EAST_UNITS = {"degrees_east", "degree_east", "degrees_e", "degree_e", "degreese", "degreee"}

# Speeds beyond this are no ocean current (the fastest tidal races reach ~10 m/s): most
# likely fill values the file does not declare, which would otherwise fly the AUVs off.
_MAX_PLAUSIBLE_SPEED = 100.0  # [m/s]
_FILL_VALUE = np.float32(1.0e20)
_EPOCH = np.datetime64("1970-01-01T00:00:00", "us")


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
        raise CurrentFileError(f"{path}: cannot read as NetCDF ({_one_line(exc)})") from exc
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

    u_name, v_name = _velocity_names(ds, u_name, v_name, fail)
    u_var, v_var = ds[u_name], ds[v_name]
    if u_var.dims != v_var.dims or u_var.shape != v_var.shape:
        raise fail(
            f"variables {u_name!r} {_dims(u_var)} and {v_name!r} {_dims(v_var)} "
            "are not on the same grid"
        )
    axes = _axes(ds, u_var, u_name, fail)
    u_scale = _speed_factor(u_var, u_name, fail)
    v_scale = _speed_factor(v_var, v_name, fail)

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
    x = np.linspace(*x_range, _node_count(x_range, cell_x, max_nodes))
    y = np.linspace(*y_range, _node_count(y_range, cell_y, max_nodes))
    gx, gy = np.meshgrid(x, y)
    q_lat, q_lon = frame.to_geodetic(gx, gy)

    lat_block, lat_nodes, lat_ok = _lat_block(lat_file, q_lat)
    lon_block, lon_nodes, q_lon, lon_ok = _lon_block(lon_file, q_lon, frame.lon0)
    if not (lat_ok and lon_ok):
        raise fail(
            "does not cover the domain: domain lat "
            f"{q_lat.min():.5f} to {q_lat.max():.5f}, lon {q_lon.min():.5f} to "
            f"{q_lon.max():.5f}; file lat {lat_file.min():.5f} to {lat_file.max():.5f}, "
            f"lon {lon_file.min():.5f} to {lon_file.max():.5f} [deg]"
        )
    weights = _bilinear_weights(lat_nodes, lon_nodes, q_lat, q_lon)

    # --- read the block and resample it ------------------------------------------------
    select = {tdim: t_index, lat_dim: lat_block, lon_dim: lon_block}
    if ddim is not None:
        select[ddim] = d_index
    order = [tdim, *([ddim] if ddim is not None else []), lat_dim, lon_dim]
    out = {}
    for key, name, var, scale in (("u", u_name, u_var, u_scale), ("v", v_name, v_var, v_scale)):
        block = _read_block(var, select, order, name, fail)
        if ddim is None:
            block = block[:, np.newaxis]  # a surface product: its one layer
        out[key] = _resample(block, scale, weights, gx.shape, name, fail)
    return {"x": x, "y": y, "layers_z": layers_z, "t": t, "u": out["u"], "v": out["v"]}


# --- variables, coordinates and units --------------------------------------------------------


def _velocity_names(ds: xr.Dataset, u: str | None, v: str | None, fail) -> tuple[str, str]:
    """The names of the eastward and northward velocity variables of ``ds``."""
    names = [str(n) for n in ds.data_vars]
    listing = ", ".join(names) if names else "none"
    if u is not None or v is not None:
        if u is None or v is None:
            raise fail(f"give both u and v variable names (got u={u!r}, v={v!r})")
        for name in (u, v):
            if name not in ds.data_vars:
                raise fail(f"no variable {name!r}; variables: {listing}")
        return u, v
    for pair in _NAME_PAIRS:
        if all(name in ds.data_vars for name in pair):
            return pair
    for east, north in _STANDARD_NAME_PAIRS:
        found = []
        for standard_name in (east, north):
            found.append([n for n in names if ds[n].attrs.get("standard_name") == standard_name])
        if found[0] and found[1]:
            if len(found[0]) > 1 or len(found[1]) > 1:
                raise fail(
                    f"several variables have the standard names {east!r}/{north!r} "
                    f"({', '.join(found[0] + found[1])}); choose with u and v"
                )
            return found[0][0], found[1][0]
    tried = ", ".join(f"{a}/{b}" for a, b in _NAME_PAIRS)
    raise fail(
        f"no current variables (looked for {tried} and the standard name "
        f"eastward_sea_water_velocity); variables: {listing}"
    )


def _role(name: str, var: xr.Variable | xr.DataArray) -> str | None:
    """Which coordinate ``var`` (called ``name``) is: lat, lon, depth, time or None."""
    attrs = var.attrs
    standard_name = str(attrs.get("standard_name", "")).strip().lower()
    units = str(attrs.get("units", "")).strip().lower()
    axis = str(attrs.get("axis", "")).strip().upper()
    positive = str(attrs.get("positive", "")).strip().lower()
    lname = name.lower()
    if standard_name == "latitude" or units in _NORTH_UNITS or lname in _LAT_NAMES:
        return "lat"
    if standard_name == "longitude" or units in _EAST_UNITS or lname in _LON_NAMES:
        return "lon"
    if (
        standard_name == "time"
        or axis == "T"
        or lname in _TIME_NAMES
        or var.dtype.kind == "M"
        or " since " in units
    ):
        return "time"
    if standard_name == "depth" or positive in ("up", "down") or axis == "Z":
        return "depth"
    if lname in _DEPTH_NAMES:
        return "depth"
    return None


def _axes(ds: xr.Dataset, var: xr.DataArray, name: str, fail) -> dict[str, tuple[str, NDArray]]:
    """Role → (dimension, 1-D coordinate values) for every dimension of ``var``.

    Values: time as datetime64[us], depth [m, positive down], lat and lon [deg].
    """
    expected = "(time, depth, latitude, longitude) or (time, latitude, longitude)"
    if var.ndim not in (3, 4):
        raise fail(f"variable {name!r} has dims {_dims(var)}; expected {expected}")
    found: dict[str, tuple[str, NDArray]] = {}
    for dim in var.dims:
        dim = str(dim)
        role, values = _dim_axis(ds, dim, var.dims, fail)
        if role is None or role in found:
            raise fail(
                f"variable {name!r} has dims {_dims(var)}; expected {expected} "
                f"(dimension {dim!r} is {'not recognised' if role is None else 'a second ' + role})"
            )
        found[role] = (dim, values)
    if set(found) != {"time", "lat", "lon"} | ({"depth"} if var.ndim == 4 else set()):
        raise fail(f"variable {name!r} has dims {_dims(var)}; expected {expected}")

    tdim, raw = found["time"]
    found["time"] = (tdim, _times(ds, tdim, raw, fail))
    if "depth" in found:
        ddim, depth = found["depth"]
        depth = _finite(ddim, depth, fail)
        positive = str(ds[ddim].attrs.get("positive", "down")).strip().lower()
        if positive == "up":
            depth = -depth
        elif np.any(depth < 0.0):
            raise fail(
                f"depth coordinate {ddim!r} has negative depths (down to {depth.min():g} m) "
                "but no positive = 'up' attribute"
            )
        found["depth"] = (ddim, depth)
    for role in ("lat", "lon"):
        dim, values = found[role]
        values = _finite(dim, values, fail)
        steps = np.diff(values)
        if values.size < 2 or not (np.all(steps > 0.0) or np.all(steps < 0.0)):
            raise fail(
                f"coordinate {dim!r} must have at least 2 strictly monotonic values "
                f"(has {values.size})"
            )
        found[role] = (dim, values)
    return found


def _dim_axis(ds: xr.Dataset, dim: str, dims: tuple, fail) -> tuple[str | None, NDArray]:
    """The role and coordinate values of dimension ``dim``.

    A 1-D coordinate variable of the dimension decides; failing that, a 2-D latitude or
    longitude variable over the data's dimensions (NEMO's ``nav_lat``, ``nav_lon``) that is
    in fact rectilinear gives the dimension it varies along.
    """
    if dim in ds.variables and ds.variables[dim].ndim == 1:
        role = _role(dim, ds.variables[dim])
        if role is not None:
            return role, _load(ds.variables[dim], dim, fail)
    curvilinear = None
    for other, var in ds.variables.items():
        other = str(other)
        role = _role(other, var)
        if role not in ("lat", "lon") or var.ndim != 2 or dim not in var.dims:
            continue
        if not set(var.dims) <= set(dims):
            continue
        values = _load(var, other, fail).astype(np.float64)
        along = var.dims.index(dim)
        across = 1 - along
        spread = np.nanmax(values, axis=across) - np.nanmin(values, axis=across)
        if np.all(spread <= 1e-5):  # [deg]: float32 coordinates round to ~1e-6
            return role, np.nanmean(values, axis=across)
        curvilinear = other
    if curvilinear is not None:
        raise fail(
            f"dimension {dim!r} is on a curvilinear grid ({curvilinear!r} is 2-D and varies "
            "along both dimensions); only rectilinear latitude/longitude grids are read"
        )
    lname = dim.lower()
    if any(lname in names for names in (_LAT_NAMES, _LON_NAMES, _DEPTH_NAMES, _TIME_NAMES)):
        raise fail(f"dimension {dim!r} has no coordinate values")
    return None, np.empty(0)


def _times(ds: xr.Dataset, dim: str, raw: NDArray, fail) -> NDArray:
    """The time coordinate as datetime64[us] (naive UTC, as CF times are)."""
    if raw.dtype.kind == "M":
        times = raw.astype("datetime64[us]")
    elif raw.dtype.kind == "O":
        # Decoded into cftime dates (a non-standard calendar): convert where meaningful.
        try:
            index = ds.indexes[dim]
            times = np.asarray(index.to_datetimeindex(), dtype="datetime64[us]")
        except Exception as exc:
            raise fail(
                f"time coordinate {dim!r} cannot be converted to dates ({_one_line(exc)})"
            ) from exc
    else:
        units = ds.variables[dim].attrs.get("units", ds.variables[dim].encoding.get("units"))
        raise fail(
            f"time coordinate {dim!r} is not decoded to dates "
            f"(units {units!r}; expected CF units such as 'seconds since 1970-01-01')"
        )
    if np.any(np.isnat(times)):
        raise fail(f"time coordinate {dim!r} has missing times")
    return times


def _speed_factor(var: xr.DataArray, name: str, fail) -> float:
    """Factor from the ``units`` of ``var`` to m/s."""
    units = var.attrs.get("units")
    if units is None or not str(units).strip():
        return 1.0  # no units: the products this reads all store m/s
    key = str(units).strip().lower()
    key = re.sub(r"\b(meters|metres|meter|metre)\b", "m", key)
    key = re.sub(r"\b(centimeters|centimetres|centimeter|centimetre)\b", "cm", key)
    key = re.sub(r"\b(seconds|second|secs|sec)\b", "s", key)
    key = re.sub(r"\s+per\s+s\b", "/s", key)
    key = key.replace("/s", " s-1").replace("^", "").replace("**", "")
    key = re.sub(r"[\s.*]+", " ", key).strip()
    factor = {"m s-1": 1.0, "ms-1": 1.0, "cm s-1": 0.01, "cms-1": 0.01}.get(key)
    if factor is None:
        raise fail(
            f"units {units!r} of variable {name!r} are not a speed (expected m s-1 or cm s-1)"
        )
    return factor


# --- the horizontal grid ---------------------------------------------------------------------


def _lat_block(lat_file: NDArray, q_lat: NDArray) -> tuple[NDArray, NDArray, bool]:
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


def _lon_block(
    lon_file: NDArray, q_lon: NDArray, lon_ref: float
) -> tuple[NDArray, NDArray, NDArray, bool]:
    """As :func:`_lat_block` for longitude, in 0–360 or −180–180 alike and across the seam of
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


def _bilinear_weights(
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


def _node_count(interval: tuple[float, float], cell: float, max_nodes: int) -> int:
    if not (math.isfinite(cell) and cell > 0.0):
        return max_nodes
    count = math.ceil((interval[1] - interval[0]) / cell - 1e-9) + 1
    return int(min(max(count, 2), max_nodes))


# --- reading and resampling ------------------------------------------------------------------


def _read_block(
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
        raise fail(f"cannot read variable {name!r} ({_one_line(exc)})") from exc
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


def _resample(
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


# --- small helpers -----------------------------------------------------------------------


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


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 300 else text[:297] + "..."


def _dims(var: xr.DataArray) -> str:
    return "(" + ", ".join(str(d) for d in var.dims) + ")"


def _load(var: xr.Variable | xr.DataArray, name: str, fail) -> NDArray:
    try:
        return np.asarray(var.values)
    except Exception as exc:  # a coordinate in a truncated file
        raise fail(f"cannot read variable {name!r} ({_one_line(exc)})") from exc


def _finite(name: str, values: NDArray, fail) -> NDArray[np.float64]:
    try:
        out = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise fail(f"coordinate {name!r} is not numeric") from None
    if not np.all(np.isfinite(out)):
        raise fail(f"coordinate {name!r} has missing or non-finite values")
    return out


def _wrap180(lon: NDArray) -> NDArray:
    return (np.asarray(lon, dtype=np.float64) + 180.0) % 360.0 - 180.0


# --- writing -----------------------------------------------------------------------------------


def write_cmems_netcdf(
    path: str | Path,
    time: ArrayLike,
    depth: ArrayLike,
    lat: ArrayLike,
    lon: ArrayLike,
    uo: ArrayLike,
    vo: ArrayLike,
    *,
    title: str,
    source: str,
) -> None:
    """Write a current in the CMEMS layout as a CF-1.8 NetCDF-4 file, atomically.

    Parameters
    ----------
    path : str or Path
        The file to write; replaced only once the new file is complete.
    time : array_like of datetime64, shape (nt,)
        Strictly increasing times (UTC), written as seconds since 1970-01-01.
    depth : array_like, shape (nl,)
        Strictly increasing depths [m, positive down, ≥ 0].
    lat, lon : array_like, shape (nlat,), (nlon,)
        Strictly monotonic latitudes and longitudes [deg].
    uo, vo : array_like, shape (nt, nl, nlat, nlon)
        Eastward and northward velocity [m/s]; NaN marks land (written as ``_FillValue``).
    title, source : str
        The global ``title`` and ``source`` attributes.

    Raises
    ------
    ValueError
        An array of the wrong shape, type or order, or a non-finite coordinate.

    Notes
    -----
    ``uo`` and ``vo`` are float32 with ``units = "m s-1"``, the CF standard names and
    ``_FillValue``, compressed (zlib, one chunk per time and depth) as CMEMS files are.
    """
    times = np.asarray(time)
    if times.ndim != 1 or times.size < 1 or times.dtype.kind != "M":
        raise ValueError("time must be a non-empty 1-D array of numpy datetime64")
    if np.any(np.isnat(times)):
        raise ValueError("time must not contain NaT")
    seconds = (times.astype("datetime64[us]") - _EPOCH) / np.timedelta64(1, "s")
    if np.any(np.diff(seconds) <= 0.0):
        raise ValueError("time must be strictly increasing")
    depth = _coordinate("depth", depth, increasing=True)
    if np.any(depth < 0.0):
        raise ValueError("depth must be positive down (>= 0)")
    lat = _coordinate("lat", lat)
    lon = _coordinate("lon", lon)
    shape = (seconds.size, depth.size, lat.size, lon.size)
    fields = {}
    for name, values in (("uo", uo), ("vo", vo)):
        array = np.asarray(values, dtype=np.float64)
        if array.shape != shape:
            raise ValueError(
                f"{name} must have shape (nt, nl, nlat, nlon) = {shape}, got {array.shape}"
            )
        if np.any(np.isinf(array)):
            raise ValueError(f"{name} must be finite or NaN (land)")
        fields[name] = array.astype(np.float32)

    dims = ("time", "depth", "latitude", "longitude")
    velocity_attrs = {
        "uo": {
            "standard_name": "eastward_sea_water_velocity",
            "long_name": "Eastward velocity",
            "units": "m s-1",
        },
        "vo": {
            "standard_name": "northward_sea_water_velocity",
            "long_name": "Northward velocity",
            "units": "m s-1",
        },
    }
    now = dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    ds = xr.Dataset(
        {name: (dims, fields[name], velocity_attrs[name]) for name in ("uo", "vo")},
        coords={
            # Encoded here, not by xarray, so the units are exactly these.
            "time": (
                "time",
                seconds,
                {
                    "standard_name": "time",
                    "long_name": "Time",
                    "units": "seconds since 1970-01-01 00:00:00",
                    "calendar": "standard",
                    "axis": "T",
                },
            ),
            "depth": (
                "depth",
                depth,
                {
                    "standard_name": "depth",
                    "long_name": "Depth",
                    "units": "m",
                    "positive": "down",
                    "axis": "Z",
                },
            ),
            "latitude": (
                "latitude",
                lat,
                {
                    "standard_name": "latitude",
                    "long_name": "Latitude",
                    "units": "degrees_north",
                    "axis": "Y",
                },
            ),
            "longitude": (
                "longitude",
                lon,
                {
                    "standard_name": "longitude",
                    "long_name": "Longitude",
                    "units": "degrees_east",
                    "axis": "X",
                },
            ),
        },
        attrs={
            "Conventions": "CF-1.8",
            "title": str(title),
            "source": str(source),
            "history": f"{now} written by auvfleet {__version__} (write_cmems_netcdf)",
        },
    )
    packing: dict[str, Any] = {
        "dtype": "float32",
        "_FillValue": _FILL_VALUE,
        "zlib": True,
        "complevel": 4,
        "shuffle": True,
        "chunksizes": (1, 1, lat.size, lon.size),
    }
    encoding: dict[str, dict[str, Any]] = {"uo": packing, "vo": dict(packing)}
    # CF: coordinate variables carry no fill value.
    encoding.update({name: {"_FillValue": None} for name in ("depth", "latitude", "longitude")})
    encoding["time"] = {"_FillValue": None, "dtype": "float64"}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)


def _coordinate(name: str, values: ArrayLike, increasing: bool = False) -> NDArray[np.float64]:
    out = np.asarray(values, dtype=np.float64)
    if out.ndim != 1 or out.size < 1 or not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be a non-empty finite 1-D array")
    steps = np.diff(out)
    if not (np.all(steps > 0.0) or (not increasing and np.all(steps < 0.0))):
        order = "increasing" if increasing else "monotonic"
        raise ValueError(f"{name} must be strictly {order}")
    return out
