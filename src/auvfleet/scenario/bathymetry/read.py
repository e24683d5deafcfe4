"""Seabed heights on the local grid from a NetCDF or GeoTIFF bathymetry file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auvfleet.scenario.bathymetry.geotiff_reader import read_geotiff
from auvfleet.scenario.bathymetry.local_grid import geodetic_grid, grid_axis
from auvfleet.scenario.bathymetry.netcdf_reader import read_netcdf
from auvfleet.scenario.bathymetry.sampling import BathymetryError
from auvfleet.scenario.geo import GeoFrame

__all__ = ["GEOTIFF_SUFFIXES", "NETCDF_SUFFIXES", "read_bathymetry"]

#: File suffixes read as NetCDF (case-insensitive).
NETCDF_SUFFIXES = (".nc", ".nc4", ".netcdf", ".cdf")
#: File suffixes read as GeoTIFF (case-insensitive).
GEOTIFF_SUFFIXES = (".tif", ".tiff")


def read_bathymetry(
    path: Path,
    frame: GeoFrame,
    x: ArrayLike,
    y: ArrayLike,
    *,
    z_min: float,
    variable: str | None = None,
    positive: str | None = None,
) -> NDArray[np.float64]:
    """Heights z (ny, nx) [m] of the seabed on the local grid nodes ``x`` (nx,), ``y`` (ny,).

    The file's elevation is resampled bilinearly in the file's own grid at the WGS84
    latitude/longitude of each node (``frame.to_geodetic``), then mapped to the scenario's
    vertical: z = ``frame.z_surface`` + elevation. Land (elevation ≥ 0 m) gets
    z = ``z_surface`` exactly, a seabed at the surface, which the planner treats as
    impassable. A seabed deeper than the domain's floor is raised to ``z_min``: the
    domain cannot hold water below its floor, so the result is clamped to z ≥ ``z_min``.

    Parameters
    ----------
    path : Path
        A NetCDF file (``.nc``, ``.nc4``, ``.netcdf``, ``.cdf``) or a GeoTIFF (``.tif``,
        ``.tiff``). NetCDF: a 2-D variable on 1-D latitude and longitude coordinates
        [degrees], latitude ascending or descending, longitude in 0–360 or −180–180
        (a global grid wraps across its seam), ``_FillValue``/``missing_value``/NaN cells
        invalid; ``units`` metres or feet (missing: metres). GeoTIFF: band 1 in any CRS,
        the nodata value invalid, metres.
    frame : GeoFrame
        The scenario's geo-referencing: origin and sea surface.
    x, y : array_like
        The local grid's node coordinates, strictly increasing, east and north [m].
    z_min : float
        The domain's floor [m], below ``frame.z_surface``.
    variable : str, optional
        The NetCDF variable; auto-detected if omitted: the first of ``elevation``, ``z``,
        ``depth``, ``topo``, ``Band1``, ``bathymetry``, ``deptho`` present, else the only
        2-D floating-point variable on latitude/longitude. Ignored for a GeoTIFF.
    positive : {"up", "down"}, optional
        The variable's sign convention, overriding the file's: "down" means the values
        are depths (elevation = −value). If omitted, NetCDF's CF ``positive`` attribute
        decides; without one, a ``standard_name`` naming a depth (for example
        ``sea_floor_depth_below_geoid``) means "down", anything else "up". A GeoTIFF
        is "up" unless told otherwise.

    Returns
    -------
    ndarray of float64, shape (ny, nx)
        Seabed heights z [m], in [z_min, z_surface].

    Raises
    ------
    BathymetryError
        The file is missing, unreadable, of an unknown type, has no usable variable,
        wrong units, does not cover the domain (every node must lie within half a cell
        of the file's outermost cell centres), or has no valid value over the domain.
        Invalid cells inside the domain are filled from the nearest valid cell.
    ValueError
        ``x`` or ``y`` is not a strictly increasing 1-D array of finite values, ``z_min``
        is not below the surface, or ``positive`` is neither "up" nor "down".
    """
    path = Path(path)
    x = grid_axis(x, "x")
    y = grid_axis(y, "y")
    if not z_min < frame.z_surface:
        raise ValueError(f"z_min ({z_min:g} m) must be below the surface ({frame.z_surface:g} m)")
    if positive is not None and positive.strip().lower() not in ("up", "down"):
        raise ValueError(f"positive must be 'up' or 'down' (got {positive!r})")
    suffix = path.suffix.lower()
    if suffix not in NETCDF_SUFFIXES + GEOTIFF_SUFFIXES:
        raise BathymetryError(
            path,
            f"unsupported file type {path.suffix!r} "
            f"(use {', '.join(NETCDF_SUFFIXES + GEOTIFF_SUFFIXES)})",
        )
    if not path.is_file():
        raise BathymetryError(path, "no such file")
    lat, lon = geodetic_grid(frame, x, y)
    if suffix in NETCDF_SUFFIXES:
        elevation = read_netcdf(path, lat, lon, variable, positive)
    else:
        elevation = read_geotiff(path, lat, lon, positive)
    z = frame.z_surface + elevation
    z[elevation >= 0.0] = frame.z_surface  # land and the shoreline: exactly at the surface
    return np.maximum(z, z_min)
