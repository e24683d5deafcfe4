"""A bathymetry grid written as NetCDF in the GEBCO layout, the layout the shipped scenarios use."""

from __future__ import annotations

import importlib.util
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from auvfleet._atomic import atomic_path

__all__ = ["write_gebco_netcdf"]


def _netcdf_engine() -> tuple[str, dict]:
    """The engine to write NetCDF-4 with, and its compression encoding."""
    if importlib.util.find_spec("netCDF4") is not None:
        return "netcdf4", {"zlib": True, "complevel": 4}
    if importlib.util.find_spec("h5netcdf") is not None:
        return "h5netcdf", {"zlib": True, "complevel": 4}
    return "scipy", {}  # NetCDF-3: no compression


def write_gebco_netcdf(
    path: Path,
    lat: ArrayLike,
    lon: ArrayLike,
    elevation: ArrayLike,
    *,
    title: str,
    source: str,
    history: str | None = None,
) -> None:
    """Write a CF-1.8 NetCDF in the GEBCO layout: ``elevation(lat, lon)`` [m, positive up].

    The elevation is stored as int16 when every value is a whole number of metres within
    int16's range (as GEBCO does), else as float32 with NaN as ``_FillValue``. The file is
    written under a temporary name beside ``path`` and renamed, so a reader never sees a
    half-written file.

    Parameters
    ----------
    path : Path
        The file to write (replaced if it exists).
    lat : array_like, shape (nlat,)
        Latitudes of the cell centres [degrees_north], strictly monotonic.
    lon : array_like, shape (nlon,)
        Longitudes of the cell centres [degrees_east], strictly monotonic.
    elevation : array_like, shape (nlat, nlon)
        Height above mean sea level [m]: negative under the sea; NaN where unknown.
    title, source : str
        The global ``title`` and ``source`` attributes.
    history : str, optional
        The global ``history`` attribute; by default a line with the time written (UTC).

    Raises
    ------
    ValueError
        Coordinates not 1-D, finite and strictly monotonic, or ``elevation`` not of shape
        (nlat, nlon).
    """
    import xarray as xr

    path = Path(path)
    lat_a = np.asarray(lat, dtype=np.float64)
    lon_a = np.asarray(lon, dtype=np.float64)
    elev = np.asarray(elevation, dtype=np.float64)
    for name, a in (("lat", lat_a), ("lon", lon_a)):
        d = np.diff(a)
        if a.ndim != 1 or a.size < 2 or not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be a 1-D array of at least 2 finite values")
        if not (np.all(d > 0) or np.all(d < 0)):
            raise ValueError(f"{name} must be strictly monotonic")
    if elev.shape != (lat_a.size, lon_a.size):
        raise ValueError(
            f"elevation has shape {elev.shape}, expected (nlat, nlon) = {(lat_a.size, lon_a.size)}"
        )
    info = np.iinfo(np.int16)
    whole = bool(
        np.all(np.isfinite(elev))
        and np.all(elev == np.round(elev))
        and elev.min() > info.min  # -32768 is kept free: the conventional int16 fill
        and elev.max() <= info.max
    )
    engine, compression = _netcdf_engine()
    if whole:
        data, enc = elev.astype(np.int16), {"dtype": "int16", "_FillValue": None}
    else:
        data, enc = elev.astype(np.float32), {"dtype": "float32", "_FillValue": np.nan}
    if history is None:
        stamp = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
        history = f"{stamp} written by auvfleet.scenario.bathymetry.write_gebco_netcdf"
    ds = xr.Dataset(
        {
            "elevation": (
                ("lat", "lon"),
                data,
                {
                    "long_name": "Elevation relative to sea level",
                    "standard_name": "height_above_mean_sea_level",
                    "units": "m",
                    "positive": "up",
                },
            )
        },
        coords={
            "lat": (
                "lat",
                lat_a,
                {
                    "long_name": "latitude",
                    "standard_name": "latitude",
                    "units": "degrees_north",
                    "axis": "Y",
                },
            ),
            "lon": (
                "lon",
                lon_a,
                {
                    "long_name": "longitude",
                    "standard_name": "longitude",
                    "units": "degrees_east",
                    "axis": "X",
                },
            ),
        },
        attrs={"Conventions": "CF-1.8", "title": title, "source": source, "history": history},
    )
    encoding = {
        "elevation": {**enc, **compression},
        "lat": {"_FillValue": None},
        "lon": {"_FillValue": None},
    }
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine=engine, encoding=encoding)
