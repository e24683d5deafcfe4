"""The velocity variables of a current file, their coordinates and units, checked.

Every check reports through ``fail(problem)``, which returns the caller's exception naming
the file, so that each message is one line naming the file and the problem.
"""

from __future__ import annotations

import re

import numpy as np
import xarray as xr
from numpy.typing import NDArray

__all__ = ["coordinate_axes", "dims_text", "one_line", "speed_factor", "velocity_names"]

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


def velocity_names(ds: xr.Dataset, u: str | None, v: str | None, fail) -> tuple[str, str]:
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


def coordinate_axes(
    ds: xr.Dataset, var: xr.DataArray, name: str, fail
) -> dict[str, tuple[str, NDArray]]:
    """Role → (dimension, 1-D coordinate values) for every dimension of ``var``.

    Values: time as datetime64[us], depth [m, positive down], lat and lon [deg].
    """
    expected = "(time, depth, latitude, longitude) or (time, latitude, longitude)"
    if var.ndim not in (3, 4):
        raise fail(f"variable {name!r} has dims {dims_text(var)}; expected {expected}")
    found: dict[str, tuple[str, NDArray]] = {}
    for dim in var.dims:
        dim = str(dim)
        role, values = _dim_axis(ds, dim, var.dims, fail)
        if role is None or role in found:
            raise fail(
                f"variable {name!r} has dims {dims_text(var)}; expected {expected} "
                f"(dimension {dim!r} is {'not recognised' if role is None else 'a second ' + role})"
            )
        found[role] = (dim, values)
    if set(found) != {"time", "lat", "lon"} | ({"depth"} if var.ndim == 4 else set()):
        raise fail(f"variable {name!r} has dims {dims_text(var)}; expected {expected}")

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
                f"time coordinate {dim!r} cannot be converted to dates ({one_line(exc)})"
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


def speed_factor(var: xr.DataArray, name: str, fail) -> float:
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


def one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 300 else text[:297] + "..."


def dims_text(var: xr.DataArray) -> str:
    return "(" + ", ".join(str(d) for d in var.dims) + ")"


def _load(var: xr.Variable | xr.DataArray, name: str, fail) -> NDArray:
    try:
        return np.asarray(var.values)
    except Exception as exc:  # a coordinate in a truncated file
        raise fail(f"cannot read variable {name!r} ({one_line(exc)})") from exc


def _finite(name: str, values: NDArray, fail) -> NDArray[np.float64]:
    try:
        out = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise fail(f"coordinate {name!r} is not numeric") from None
    if not np.all(np.isfinite(out)):
        raise fail(f"coordinate {name!r} has missing or non-finite values")
    return out
