"""A current written as a CF-1.8 NetCDF-4 file in the CMEMS layout, the format of the
synthetic current files shipped with built-in scenarios."""

from __future__ import annotations

import datetime as dt
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from auvfleet import __version__
from auvfleet._atomic import atomic_path

__all__ = ["write_cmems_netcdf"]

_FILL_VALUE = np.float32(1.0e20)
_EPOCH = np.datetime64("1970-01-01T00:00:00", "us")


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
