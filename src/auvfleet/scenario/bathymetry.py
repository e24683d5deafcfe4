"""Real bathymetry: seabed heights on the local grid from a NetCDF or GeoTIFF file.

:func:`read_bathymetry` resamples a gridded elevation (GEBCO, ETOPO, SRTM15+, EMODnet
exports, a GeoTIFF in any CRS) onto the nodes of a geo scenario's local ENU grid and maps
it to the scenario's heights: z = z_surface + elevation, with land (elevation ≥ 0) put at
the surface and anything deeper than the domain's floor put on the floor.

:func:`write_gebco_netcdf` writes a grid in the GEBCO layout, the layout the shipped
scenarios use.

Every problem with a file raises :class:`BathymetryError`, one line naming the file and the
problem; problems with the caller's arguments (a grid that is not increasing, ...) raise a
plain :class:`ValueError`.
"""

from __future__ import annotations

import importlib.util
import math
import os
import warnings
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage, sparse

from auvfleet._atomic import atomic_path
from auvfleet.scenario.geo import GeoFrame

__all__ = [
    "GEOTIFF_SUFFIXES",
    "NETCDF_SUFFIXES",
    "BathymetryError",
    "read_bathymetry",
    "write_gebco_netcdf",
]

#: File suffixes read as NetCDF (case-insensitive).
NETCDF_SUFFIXES = (".nc", ".nc4", ".netcdf", ".cdf")
#: File suffixes read as GeoTIFF (case-insensitive).
GEOTIFF_SUFFIXES = (".tif", ".tiff")

# Variables tried, in this order, when none is named: GEBCO, GMT grids, ETOPO/SRTM15+,
# gdal_translate's NetCDF output, EMODnet, CMIP's ocean model depth.
_VARIABLE_NAMES = ("elevation", "z", "depth", "topo", "Band1", "bathymetry", "deptho")
_LAT_NAMES = ("lat", "latitude", "y", "nav_lat")
_LON_NAMES = ("lon", "longitude", "x", "nav_lon")
# The CF spellings of the two units (CF conventions §4.1, §4.2).
_LAT_UNITS = ("degrees_north", "degree_north", "degree_n", "degrees_n", "degreen", "degreesn")
_LON_UNITS = ("degrees_east", "degree_east", "degree_e", "degrees_e", "degreee", "degreese")
_METRES = ("m", "metre", "metres", "meter", "meters")
_FEET = ("ft", "feet", "foot")
_FOOT = 0.3048  # [m], the international foot

# Local grid → lat/lon: exact on every `stride`-th node (and the last), bilinear between.
_LATTICE_STRIDE = 16
# Largest accepted interpolation error of the lattice [m], checked at the lattice's cell
# and edge midpoints (where bilinear interpolation errs most); the stride halves until met.
_LATTICE_TOL = 5e-3
_M_PER_DEG = 111_320.0  # [m/deg] of latitude, near enough for error estimates


class BathymetryError(ValueError):
    """A bathymetry file that cannot be used: one line naming the file and the problem.

    Attributes
    ----------
    path : str
        The file.
    problem : str
        What is wrong with it, without the file's name.
    """

    def __init__(self, path: str | os.PathLike, problem: str):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path!r}: {problem}")

    def __reduce__(self):
        # The default reduce would call cls(message): keep it picklable (dask workers).
        return (type(self), (self.path, self.problem))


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
    x = _grid_axis(x, "x")
    y = _grid_axis(y, "y")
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
    lat, lon = _geodetic_grid(frame, x, y)
    if suffix in NETCDF_SUFFIXES:
        elevation = _read_netcdf(path, lat, lon, variable, positive)
    else:
        elevation = _read_geotiff(path, lat, lon, positive)
    z = frame.z_surface + elevation
    z[elevation >= 0.0] = frame.z_surface  # land and the shoreline: exactly at the surface
    return np.maximum(z, z_min)


# ---------------------------------------------------------------------------------------
# The local grid's latitudes and longitudes


def _grid_axis(v: ArrayLike, name: str) -> NDArray[np.float64]:
    a = np.asarray(v, dtype=np.float64)
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a non-empty 1-D array of finite values [m]")
    if a.size > 1 and not np.all(np.diff(a) > 0):
        raise ValueError(f"{name} must be strictly increasing")
    return a


def _lattice(n: int, stride: int) -> NDArray[np.intp]:
    """Every ``stride``-th index of 0..n-1, and the last."""
    return np.unique(np.r_[np.arange(0, n, stride), n - 1])


def _midpoints(idx: NDArray[np.intp]) -> NDArray[np.intp]:
    """``idx`` with the midpoint index of each of its intervals added."""
    return np.unique(np.r_[idx, (idx[:-1] + idx[1:]) // 2])


def _weights(fine: NDArray, idx: NDArray[np.intp]) -> sparse.csr_matrix:
    """Linear interpolation (len(fine), len(idx)) from the nodes ``fine[idx]`` to ``fine``."""
    nf, nc = fine.size, idx.size
    if nc == 1:
        return sparse.csr_matrix(np.ones((nf, 1)))
    coarse = fine[idx]
    k = np.clip(np.searchsorted(coarse, fine, side="right") - 1, 0, nc - 2)
    t = (fine - coarse[k]) / (coarse[k + 1] - coarse[k])
    rows = np.r_[np.arange(nf), np.arange(nf)]
    cols = np.r_[k, k + 1]
    return sparse.csr_matrix((np.r_[1.0 - t, t], (rows, cols)), shape=(nf, nc))


def _exact(frame: GeoFrame, x: NDArray, y: NDArray) -> tuple[NDArray, NDArray]:
    """(lat, lon) (len(y), len(x)) [deg] of the nodes, lon continuous around ``lon0``."""
    xx, yy = np.meshgrid(x, y)
    lat, lon = frame.to_geodetic(xx, yy)
    # Unwrapped near the origin so a domain across the antimeridian stays continuous.
    return lat, frame.lon0 + ((lon - frame.lon0 + 180.0) % 360.0 - 180.0)


def _geodetic_grid(frame: GeoFrame, x: NDArray, y: NDArray) -> tuple[NDArray, NDArray]:
    """(lat, lon) (ny, nx) [deg] of every local node, to within ``_LATTICE_TOL`` metres.

    ``frame.to_geodetic`` costs ~1.5 µs a point (1.5 s for a 1000 × 1000 grid), so it runs
    on a lattice of every 16th node and the map, smooth over a domain, is interpolated
    bilinearly between. The error — about h²·tan(lat)/(8·R) for lattice cells of h metres,
    2 mm for h = 320 m at 48° — is measured at the lattice's cell and edge midpoints, and
    the lattice refined until it is below 5 mm.
    """
    stride = _LATTICE_STRIDE
    while True:
        ix, iy = _lattice(x.size, stride), _lattice(y.size, stride)
        lat_c, lon_c = _exact(frame, x[ix], y[iy])
        if ix.size == x.size and iy.size == y.size:
            return lat_c, lon_c
        wx, wy = _weights(x, ix), _weights(y, iy)
        cx, cy = _midpoints(ix), _midpoints(iy)
        lat_e, lon_e = _exact(frame, x[cx], y[cy])
        lat_i = _bilinear(wy[cy], lat_c, wx[cx])
        lon_i = _bilinear(wy[cy], lon_c, wx[cx])
        err = _M_PER_DEG * np.hypot(lat_i - lat_e, (lon_i - lon_e) * np.cos(np.radians(lat_e)))
        if err.max() <= _LATTICE_TOL or stride == 1:
            return _bilinear(wy, lat_c, wx), _bilinear(wy, lon_c, wx)
        stride //= 2


def _bilinear(wy: sparse.csr_matrix, c: NDArray, wx: sparse.csr_matrix) -> NDArray:
    """Wy · C · Wxᵀ: the separable bilinear interpolation of the lattice values ``c``."""
    return np.asarray((wx @ np.asarray(wy @ c).T).T)


# ---------------------------------------------------------------------------------------
# Shared by both readers


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 200 else text[:197] + "..."


def _units_factor(path: Path, units: str | None, what: str) -> float:
    """Metres per unit of the elevation, from its ``units`` (missing: metres)."""
    u = (units or "").strip().strip("'\"").strip().lower()
    if u in ("", *_METRES):
        return 1.0
    if u in _FEET:
        return _FOOT
    raise BathymetryError(path, f"{what}: units {units!r} are not metres (m or ft expected)")


@dataclass(frozen=True)
class _Axis:
    """A file's 1-D coordinate, in ascending order.

    ``coord`` [deg] ascending (a global longitude gets its first cell again at +360°);
    ``index`` the file's index of each entry; ``lo``, ``hi`` the extent covered: the
    outermost centres ± half a cell.
    """

    coord: NDArray
    index: NDArray[np.intp]
    lo: float
    hi: float

    def positions(self, q: NDArray) -> NDArray:
        """Fractional positions in ``coord`` of the values ``q`` (held at the ends)."""
        return np.interp(q, self.coord, np.arange(self.coord.size, dtype=np.float64))


def _make_axis(values: NDArray, *, longitude: bool) -> _Axis | None:
    """The ascending :class:`_Axis` of file coordinates, or None if not monotonic."""
    v = np.asarray(values, dtype=np.float64)
    if longitude:
        # Undo a wrap across 0/360 or ±180 (…, 359.5, 0.0, 0.5, …): steps taken mod 360.
        steps = (np.diff(v) + 180.0) % 360.0 - 180.0
        v = v[0] + np.r_[0.0, np.cumsum(steps)]
    d = np.diff(v)
    if np.all(d < 0):
        v, index = v[::-1], np.arange(v.size)[::-1]
    elif np.all(d > 0):
        index = np.arange(v.size)
    else:
        return None
    lo = v[0] - 0.5 * (v[1] - v[0])
    hi = v[-1] + 0.5 * (v[-1] - v[-2])
    if longitude and abs(hi - lo - 360.0) < 0.01 * (v[1] - v[0]):
        # A global grid: the cell past the last is the first, so the seam interpolates;
        # queries are then taken into [first centre, first centre + 360).
        v, index = np.r_[v, v[0] + 360.0], np.r_[index, index[0]]
        lo, hi = v[0], v[-1]
    return _Axis(v, index, float(lo), float(hi))


def _runs(index: NDArray[np.intp]) -> list[tuple[int, int, bool]]:
    """Split file indices into runs stepping by +1 or −1: (start, stop, descending)."""
    steps = np.diff(index)
    # A run ends where the step is not ±1: a wrapped longitude's seam (…, 359, 0, …).
    ends = np.flatnonzero(np.abs(steps) != 1)
    out = []
    for run in np.split(index, ends + 1):
        out.append((int(run.min()), int(run.max()) + 1, bool(run.size > 1 and run[1] < run[0])))
    return out


def _span(p: NDArray, n: int) -> tuple[int, int]:
    """The positions [first, last] of the cells a bilinear stencil at ``p`` reads."""
    return math.floor(p.min()), min(math.ceil(p.max()), n - 1)


def _lon_near(lon: NDArray | float, lo: float) -> NDArray:
    """Longitudes shifted by whole turns into [lo, lo + 360)."""
    return lo + np.mod(np.asarray(lon, dtype=np.float64) - lo, 360.0)


def _not_covered(
    path: Path, lat: NDArray, lon: NDArray, file_lat: tuple, file_lon: tuple
) -> BathymetryError:
    # Both ranges in one convention: the domain's centre in −180–180, the file beside it.
    dlo, dhi = float(lon.min()), float(lon.max())
    shift = -360.0 * math.floor((0.5 * (dlo + dhi) + 180.0) / 360.0)
    dlo, dhi = dlo + shift, dhi + shift
    flo, fhi = file_lon
    fshift = 360.0 * round((0.5 * (dlo + dhi) - 0.5 * (flo + fhi)) / 360.0)
    return BathymetryError(
        path,
        f"does not cover the domain: the domain spans lat {lat.min():.4f}..{lat.max():.4f}, "
        f"lon {dlo:.4f}..{dhi:.4f}; the file lat {file_lat[0]:.4f}..{file_lat[1]:.4f}, "
        f"lon {flo + fshift:.4f}..{fhi + fshift:.4f}",
    )


def _sample(
    path: Path, values: NDArray, rows: NDArray, cols: NDArray, sampling: tuple[float, float]
) -> NDArray:
    """Bilinear samples of ``values`` at fractional (rows, cols), invalid cells filled first.

    Invalid (non-finite) cells take the value of the nearest valid cell, nearest in metres
    (``sampling``: the cell size [m] along rows, columns), so a coastline's or a survey
    gap's missing cells do not spread NaN over their neighbours' stencils.
    """
    invalid = ~np.isfinite(values)
    if invalid.all():
        raise BathymetryError(path, "no valid values over the domain")
    if invalid.any():
        nearest = ndimage.distance_transform_edt(
            invalid, sampling=sampling, return_distances=False, return_indices=True
        )
        values = values[tuple(nearest)]
    out = ndimage.map_coordinates(values, [rows.ravel(), cols.ravel()], order=1, mode="nearest")
    return out.reshape(rows.shape)


def _cell_metres(dlat: float, dlon: float, lat: float) -> tuple[float, float]:
    """The size [m] of a (dlat, dlon) [deg] cell at latitude ``lat``."""
    m_lat = _M_PER_DEG
    m_lon = _M_PER_DEG * max(math.cos(math.radians(lat)), 1e-6)
    return abs(dlat) * m_lat or 1.0, abs(dlon) * m_lon or 1.0


# ---------------------------------------------------------------------------------------
# NetCDF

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


def _read_netcdf(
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
            path, f"cannot read as NetCDF (truncated or damaged?): {_one_line(exc)}"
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
        factor = _units_factor(path, var.attrs.get("units"), f"variable {name!r}")
        sign = -1.0 if _is_down(positive, var.attrs) else 1.0
        axes = _find_axes(path, name, var)
        lat_dim, lat_values = axes["lat"]
        lon_dim, lon_values = axes["lon"]
        lat_axis = _make_axis(lat_values, longitude=False)
        if lat_axis is None:
            raise BathymetryError(path, f"latitude {lat_dim!r} is not strictly monotonic")
        lon_axis = _make_axis(lon_values, longitude=True)
        if lon_axis is None:
            raise BathymetryError(path, f"longitude {lon_dim!r} is not strictly monotonic")

        qlon = _lon_near(lon, lon_axis.lo)
        eps = 1e-9
        outside = (
            (lat < lat_axis.lo - eps)
            | (lat > lat_axis.hi + eps)
            | (qlon > lon_axis.hi + eps)
            | (qlon < lon_axis.lo - eps)
        )
        if outside.any():
            raise _not_covered(
                path,
                lat,
                lon,
                (max(lat_axis.lo, -90.0), min(lat_axis.hi, 90.0)),
                (lon_axis.lo, lon_axis.hi),
            )
        p_lat, p_lon = lat_axis.positions(lat), lon_axis.positions(qlon)
        r0, r1 = _span(p_lat, lat_axis.coord.size)
        c0, c1 = _span(p_lon, lon_axis.coord.size)
        try:
            values = _read_block(
                var, lat_dim, lat_axis.index[r0 : r1 + 1], lon_dim, lon_axis.index[c0 : c1 + 1]
            )
        except BathymetryError:
            raise
        except Exception as exc:  # data past a truncation, a damaged chunk
            raise BathymetryError(
                path, f"cannot read variable {name!r}: {_one_line(exc)}"
            ) from None
    mid = 0.5 * (float(lat.min()) + float(lat.max()))
    sampling = _cell_metres(
        float(np.mean(np.diff(lat_axis.coord))), float(np.mean(np.diff(lon_axis.coord))), mid
    )
    return sign * factor * _sample(path, values, p_lat - r0, p_lon - c0, sampling)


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
    for r_start, r_stop, r_desc in _runs(rows):
        parts = []
        for c_start, c_stop, c_desc in _runs(cols):
            part = var.isel({lat_dim: slice(r_start, r_stop), lon_dim: slice(c_start, c_stop)})
            # A copy: the scipy engine's arrays may be views of the file's memory map.
            a = np.array(part.transpose(lat_dim, lon_dim).values, dtype=np.float64)
            parts.append(a[:, ::-1] if c_desc else a)
        block = np.concatenate(parts, axis=1)
        blocks.append(block[::-1] if r_desc else block)
    return np.concatenate(blocks, axis=0)


# ---------------------------------------------------------------------------------------
# GeoTIFF


def _read_geotiff(path: Path, lat: NDArray, lon: NDArray, positive: str | None) -> NDArray:
    """Elevation [m, positive up] at the nodes (lat, lon) from band 1 of a GeoTIFF."""
    import rasterio
    from rasterio.warp import transform, transform_bounds
    from rasterio.windows import Window

    try:
        src = rasterio.open(path)
    except Exception as exc:
        raise BathymetryError(path, f"cannot read as GeoTIFF: {_one_line(exc)}") from None
    with src:
        crs = src.crs
        if crs is None:
            raise BathymetryError(path, "has no coordinate reference system")
        if src.count < 1:
            raise BathymetryError(path, "has no raster band")
        factor = _units_factor(path, src.units[0] if src.units else None, "band 1")
        sign = -1.0 if (positive or "up").strip().lower() == "down" else 1.0
        # rasterio keeps the GIS axis order: (lon, lat) for geographic CRSs.
        xs, ys = transform("EPSG:4326", crs, lon.ravel(), lat.ravel())
        xs = np.asarray(xs, dtype=np.float64).reshape(lat.shape)
        ys = np.asarray(ys, dtype=np.float64).reshape(lat.shape)
        if crs.is_geographic:
            xs = _lon_near(xs, min(src.bounds.left, src.bounds.right))
        # Pixel coordinates: (0, 0) the top-left corner of the top-left pixel.
        a, b, c, d, e, f = tuple(~src.transform)[:6]
        col = a * xs + b * ys + c
        row = d * xs + e * ys + f
        w, h = src.width, src.height
        eps = 1e-9
        bad = ~(np.isfinite(col) & np.isfinite(row))
        outside = bad | (col < -eps) | (col > w + eps) | (row < -eps) | (row > h + eps)
        if outside.any():
            try:
                left, bottom, right, top = transform_bounds(crs, "EPSG:4326", *src.bounds)
            except Exception:
                left = bottom = right = top = math.nan
            raise _not_covered(path, lat, lon, (bottom, top), (left, right))
        # Fractional indices of pixel centres, held at the outermost half cell.
        p_col = np.clip(col - 0.5, 0.0, w - 1.0)
        p_row = np.clip(row - 0.5, 0.0, h - 1.0)
        r0, r1 = _span(p_row, h)
        c0, c1 = _span(p_col, w)
        try:
            block = src.read(1, window=Window(c0, r0, c1 - c0 + 1, r1 - r0 + 1), masked=True)
        except Exception as exc:
            raise BathymetryError(path, f"cannot read band 1: {_one_line(exc)}") from None
        values = np.ma.filled(block.astype(np.float64), np.nan)
        scale = src.scales[0] if src.scales else 1.0
        offset = src.offsets[0] if src.offsets else 0.0
        values = values * (1.0 if scale is None else scale) + (offset or 0.0)
        sampling = _pixel_metres(src, lat)
    return sign * factor * _sample(path, values, p_row - r0, p_col - c0, sampling)


def _pixel_metres(src, lat: NDArray) -> tuple[float, float]:
    """The pixel's size [m] along rows and columns (for the nearest-valid fill only)."""
    t = src.transform
    dx, dy = math.hypot(t.a, t.d), math.hypot(t.b, t.e)
    if src.crs.is_geographic:
        mid = 0.5 * (float(lat.min()) + float(lat.max()))
        m_row, m_col = _cell_metres(dy, dx, mid)
        return m_row, m_col
    try:
        unit = float(src.crs.linear_units_factor[1])
    except Exception:
        unit = 1.0
    return dy * unit or 1.0, dx * unit or 1.0


# ---------------------------------------------------------------------------------------
# Writing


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
