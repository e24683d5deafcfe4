"""Bathymetry from a NetCDF file: a 2-D elevation on 1-D latitude and longitude coordinates."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from auvfleet.scenario.bathymetry.sampling import (
    BathymetryError,
    bilinear_sample,
    cell_metres,
    index_runs,
    lon_near,
    make_axis,
    not_covered,
    one_line,
    stencil_span,
    units_factor,
)

__all__ = ["read_netcdf"]

# Variables tried, in this order, when none is named: GEBCO, GMT grids, ETOPO/SRTM15+,
# gdal_translate's NetCDF output, EMODnet, CMIP's ocean model depth.
_VARIABLE_NAMES = ("elevation", "z", "depth", "topo", "Band1", "bathymetry", "deptho")
_LAT_NAMES = ("lat", "latitude", "y", "nav_lat")
_LON_NAMES = ("lon", "longitude", "x", "nav_lon")
# The CF spellings of the two units (CF conventions §4.1, §4.2).
_LAT_UNITS = ("degrees_north", "degree_north", "degree_n", "degrees_n", "degreen", "degreesn")
_LON_UNITS = ("degrees_east", "degree_east", "degree_e", "degrees_e", "degreee", "degreese")

# The first bytes of NetCDF classic/64-bit/CDF-5 files, and of HDF5 (NetCDF-4) ones.
_CDF_MAGIC = (b"CDF\x01", b"CDF\x02", b"CDF\x05")
_HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"


def _netcdf_kind(path: Path) -> str | None:
    """ "classic" (CDF-1/2), "cdf5", "hdf5" (NetCDF-4) or None, from the file's first bytes."""
    with path.open("rb") as f:
        head = f.read(4)
        if head in _CDF_MAGIC:
            return "cdf5" if head == b"CDF\x05" else "classic"
        # HDF5 allows a user block before the superblock: at 0, 512, 1024, 2048, ...
        for offset in (0, 512, 1024, 2048, 4096):
            f.seek(offset)
            if f.read(8) == _HDF5_MAGIC:
                return "hdf5"
    return None


def _axis_kind(name: str, coord) -> str | None:
    """The kind, "lat", "lon" or None, of a coordinate: by CF attributes, then by name."""
    attrs = coord.attrs
    standard = str(attrs.get("standard_name", "")).strip().lower()
    units = str(attrs.get("units", "")).strip().lower()
    if standard in ("latitude", "grid_latitude") or units in _LAT_UNITS:
        return "lat"
    if standard in ("longitude", "grid_longitude") or units in _LON_UNITS:
        return "lon"
    # By name only if the units do not say otherwise (a projected `y` in metres is not).
    if units in ("", "degree", "degrees", "deg"):
        if name.lower() in _LAT_NAMES:
            return "lat"
        if name.lower() in _LON_NAMES:
            return "lon"
    return None


def _pick_variable(path: Path, ds, variable: str | None):
    names = [str(n) for n in ds.data_vars]
    listing = ", ".join(names) or "none"
    if variable is not None:
        if variable not in ds.variables:
            raise BathymetryError(path, f"no variable {variable!r} (variables: {listing})")
        return variable
    for want in _VARIABLE_NAMES:
        if want in ds.data_vars:
            return want
    lowered = {n.lower(): n for n in names}
    for want in _VARIABLE_NAMES:
        if want.lower() in lowered:
            return lowered[want.lower()]
    # Else the only 2-D float variable on lat/lon. Floats only: GEBCO's type-identifier
    # grid `tid(lat, lon)` is an integer 2-D variable and must not pass for heights.
    found = []
    for n in names:
        v = ds[n].squeeze()
        if v.ndim == 2 and np.issubdtype(v.dtype, np.floating):
            kinds = {_axis_kind(str(d), ds[d]) for d in v.dims if d in ds.variables}
            if kinds == {"lat", "lon"}:
                found.append(n)
    if len(found) == 1:
        return found[0]
    if len(found) > 1:
        raise BathymetryError(
            path, f"several 2-D variables on lat/lon ({', '.join(found)}): name one"
        )
    raise BathymetryError(
        path,
        f"no bathymetry variable: none of {', '.join(_VARIABLE_NAMES)} and no 2-D "
        f"floating-point variable on lat/lon (variables: {listing})",
    )


def _find_axes(path: Path, name: str, var) -> dict[str, tuple[str, NDArray]]:
    """{"lat": (dim, values), "lon": (dim, values)} of a 2-D variable."""
    found: dict[str, tuple[str, NDArray]] = {}
    for coord_name, coord in var.coords.items():
        kind = _axis_kind(str(coord_name), coord)
        if kind is None:
            continue
        if coord.ndim == 2:
            raise BathymetryError(
                path,
                f"variable {name!r} has 2-D {kind} {coord_name!r} (a curvilinear grid); "
                "only regular lat/lon grids are supported",
            )
        if coord.ndim == 1 and coord.dims[0] in var.dims:
            # A dimension's own coordinate wins over another 1-D one on the same dim.
            if kind not in found or coord_name == coord.dims[0]:
                found[kind] = (str(coord.dims[0]), np.asarray(coord.values, dtype=np.float64))
    if set(found) != {"lat", "lon"} or found["lat"][0] == found["lon"][0]:
        raise BathymetryError(
            path,
            f"variable {name!r} on ({', '.join(map(str, var.dims))}) has no 1-D latitude "
            "and longitude coordinates (degrees_north, degrees_east)",
        )
    for kind, (dim, values) in found.items():
        if values.size < 2 or not np.all(np.isfinite(values)):
            raise BathymetryError(path, f"{kind} coordinate {dim!r} needs at least 2 finite values")
    return found


def read_netcdf(
    path: Path, lat: NDArray, lon: NDArray, variable: str | None, positive: str | None
) -> NDArray:
    """Elevation [m, positive up] at the nodes (lat, lon) from a NetCDF file."""
    import xarray as xr

    kind = _netcdf_kind(path)
    if kind is None:
        with path.open("rb") as f:
            head = f.read(8)
        raise BathymetryError(path, f"not a NetCDF file (it starts with {head!r})")
    # The netCDF-C library reads a truncated classic file without a word, the missing
    # bytes as zeros; scipy's reader checks each variable's extent against the file's.
    engine = "scipy" if kind == "classic" else None
    try:
        with warnings.catch_warnings():
            # Both _FillValue and missing_value: both are masked, as wanted; no need to say.
            warnings.filterwarnings("ignore", "variable .* has multiple fill values")
            ds = xr.open_dataset(path, engine=engine, decode_times=False, decode_timedelta=False)
    except Exception as exc:  # any backend's error: truncated, damaged, unsupported
        raise BathymetryError(
            path, f"cannot read as NetCDF (truncated or damaged?): {one_line(exc)}"
        ) from None
    with ds:
        name = _pick_variable(path, ds, variable)
        raw = ds[name]
        var = raw.squeeze()
        if var.ndim != 2:
            raise BathymetryError(
                path,
                f"variable {name!r} has dims ({', '.join(map(str, raw.dims))}) shape "
                f"{tuple(raw.shape)}; a 2-D (lat, lon) grid is needed",
            )
        factor = units_factor(path, var.attrs.get("units"), f"variable {name!r}")
        sign = -1.0 if _is_down(positive, var.attrs) else 1.0
        axes = _find_axes(path, name, var)
        lat_dim, lat_values = axes["lat"]
        lon_dim, lon_values = axes["lon"]
        lat_axis = make_axis(lat_values, longitude=False)
        if lat_axis is None:
            raise BathymetryError(path, f"latitude {lat_dim!r} is not strictly monotonic")
        lon_axis = make_axis(lon_values, longitude=True)
        if lon_axis is None:
            raise BathymetryError(path, f"longitude {lon_dim!r} is not strictly monotonic")

        qlon = lon_near(lon, lon_axis.lo)
        eps = 1e-9
        outside = (
            (lat < lat_axis.lo - eps)
            | (lat > lat_axis.hi + eps)
            | (qlon > lon_axis.hi + eps)
            | (qlon < lon_axis.lo - eps)
        )
        if outside.any():
            raise not_covered(
                path,
                lat,
                lon,
                (max(lat_axis.lo, -90.0), min(lat_axis.hi, 90.0)),
                (lon_axis.lo, lon_axis.hi),
            )
        p_lat, p_lon = lat_axis.positions(lat), lon_axis.positions(qlon)
        r0, r1 = stencil_span(p_lat, lat_axis.coord.size)
        c0, c1 = stencil_span(p_lon, lon_axis.coord.size)
        try:
            values = _read_block(
                var, lat_dim, lat_axis.index[r0 : r1 + 1], lon_dim, lon_axis.index[c0 : c1 + 1]
            )
        except BathymetryError:
            raise
        except Exception as exc:  # data past a truncation, a damaged chunk
            raise BathymetryError(path, f"cannot read variable {name!r}: {one_line(exc)}") from None
    mid = 0.5 * (float(lat.min()) + float(lat.max()))
    sampling = cell_metres(
        float(np.mean(np.diff(lat_axis.coord))), float(np.mean(np.diff(lon_axis.coord))), mid
    )
    return sign * factor * bilinear_sample(path, values, p_lat - r0, p_lon - c0, sampling)


def _is_down(positive: str | None, attrs) -> bool:
    if positive is not None:
        return positive.strip().lower() == "down"
    attr = str(attrs.get("positive", "")).strip().lower()
    if attr:
        return attr == "down"
    # No `positive`: a CF standard name of a depth (sea_floor_depth_below_geoid, ...).
    return "depth" in str(attrs.get("standard_name", "")).lower()


def _read_block(var, lat_dim: str, rows: NDArray, lon_dim: str, cols: NDArray) -> NDArray:
    """The values (len(rows), len(cols)) at file indices ``rows`` × ``cols``.

    Read as contiguous slices (a wrapped longitude range is two), so only the part of the
    file over the domain is read from disk.
    """
    blocks = []
    for r_start, r_stop, r_desc in index_runs(rows):
        parts = []
        for c_start, c_stop, c_desc in index_runs(cols):
            part = var.isel({lat_dim: slice(r_start, r_stop), lon_dim: slice(c_start, c_stop)})
            # A copy: the scipy engine's arrays may be views of the file's memory map.
            a = np.array(part.transpose(lat_dim, lon_dim).values, dtype=np.float64)
            parts.append(a[:, ::-1] if c_desc else a)
        block = np.concatenate(parts, axis=1)
        blocks.append(block[::-1] if r_desc else block)
    return np.concatenate(blocks, axis=0)
