"""Kind ``real``: a window of the real Salish Sea bathymetry that ships with matplotlib
(``topobathy.npz``), written beside the scenario as a GEBCO-layout NetCDF file."""

from __future__ import annotations

import math
import tempfile
from functools import lru_cache, partial
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from auvfleet import __version__
from auvfleet.environment.obstacles import StaticObstacles
from auvfleet.environment.random_scenes.render import _v
from auvfleet.environment.random_scenes.scales import _Scales
from auvfleet.environment.random_scenes.scene import _number
from auvfleet.environment.random_scenes.world import _grid_proposer, _navigable_labels, _World
from auvfleet.environment.terrain import Terrain
from auvfleet.scenario.geo import GeoFrame, metres_per_degree
from auvfleet.scenario.terrain_grid import grid_axis

# Retries of a window's draw.
_WINDOW_ATTEMPTS = 200
_SALISH_SOURCE = "matplotlib sample data topobathy.npz (cbook.get_sample_data)"


@lru_cache(maxsize=1)
def _salish_grid() -> tuple[NDArray, NDArray, NDArray]:
    """(lat (91,), lon (120,) [deg E, −180–180], elevation (91, 120) [m]) of topobathy.npz."""
    from matplotlib import cbook

    data = cbook.get_sample_data("topobathy.npz")
    lat = np.asarray(data["latitude"], dtype=np.float64)
    lon = np.asarray(data["longitude"], dtype=np.float64) - 360.0
    topo = np.asarray(data["topo"], dtype=np.float64)
    for a in (lat, lon, topo):
        a.flags.writeable = False
    return lat, lon, topo


def _window_cells(size: float) -> tuple[int, int]:
    """(rows, columns) of sample cells a window of side ``size`` [m] spans, at most."""
    lat, lon, _ = _salish_grid()
    m_lat, _ = metres_per_degree(float(lat[0]))
    _, m_lon = metres_per_degree(float(lat[-1]))
    return (
        math.ceil(size / m_lat / float(lat[1] - lat[0])) + 1,
        math.ceil(size / m_lon / float(lon[1] - lon[0])) + 1,
    )


@lru_cache(maxsize=8)
def _window_corners(size: float) -> NDArray[np.intp]:
    """Sample cells (row, col) that can be a window's south-west corner: the window of
    side ``size`` [m] fits with two cells to spare and is 15–60 % land."""
    _, _, topo = _salish_grid()
    rows, cols = _window_cells(size)
    land = np.pad(np.cumsum(np.cumsum(topo >= 0.0, axis=0), axis=1), ((1, 0), (1, 0)))
    r = np.arange(2, topo.shape[0] - rows - 2)
    c = np.arange(2, topo.shape[1] - cols - 2)
    rr, cc = np.meshgrid(r, c, indexing="ij")
    count = land[rr + rows, cc + cols] - land[rr, cc + cols] - land[rr + rows, cc] + land[rr, cc]
    share = count / (rows * cols)
    keep = (share >= 0.15) & (share <= 0.6)
    return np.stack([rr[keep], cc[keep]], axis=1)


def _resample(
    frame: GeoFrame, lat: NDArray, lon: NDArray, elevation: NDArray, x: NDArray
) -> NDArray[np.float64]:
    """Seabed heights z (n, n) [m] on the nodes ``x`` × ``x`` from the grid ``elevation``
    (lat, lon) [m]: bilinear in the file's grid at each node's latitude and longitude, land
    at the surface, clamped to the floor z = 0 — what ``read_bathymetry`` computes, with
    the nodes' latitudes and longitudes interpolated from every 8th node (within a few
    centimetres at 25 km)."""
    idx = np.unique(np.r_[np.arange(0, x.size, 8), x.size - 1])
    gx, gy = np.meshgrid(x[idx], x[idx])
    lat_c, lon_c = frame.to_geodetic(gx, gy)

    # Separable linear interpolation of the lattice onto every node, rows then columns.
    def spread(c: NDArray) -> NDArray:
        rows = np.stack([np.interp(x, x[idx], row) for row in c])
        return np.stack([np.interp(x, x[idx], col) for col in rows.T], axis=1)

    r = np.interp(spread(lat_c), lat, np.arange(lat.size, dtype=np.float64))
    c = np.interp(spread(lon_c), lon, np.arange(lon.size, dtype=np.float64))
    e = ndimage.map_coordinates(elevation, [r.ravel(), c.ravel()], order=1, mode="nearest")
    e = e.reshape(r.shape)
    z = frame.z_surface + e
    z[e >= 0.0] = frame.z_surface
    return np.maximum(z, 0.0)


def _real_world(rng: np.random.Generator, s: _Scales, seed: int) -> _World | None:
    """A window of the Salish Sea with land and water, as a GEBCO-layout NetCDF file."""
    lat, lon, topo = _salish_grid()
    L, D = s.size, s.depth
    dlat, dlon = float(lat[1] - lat[0]), float(lon[1] - lon[0])
    corners = _window_corners(L)
    if corners.size == 0:
        return None
    x = grid_axis(0.0, L, s.resolution)
    edge = np.linspace(0.0, L, 41)
    bx = np.r_[edge, np.full(41, L), edge[::-1], np.zeros(41)]
    by = np.r_[np.zeros(41), edge, np.full(41, L), edge[::-1]]
    for _ in range(_WINDOW_ATTEMPTS):
        i, j = corners[int(rng.integers(len(corners)))]
        lat0 = lat[i] + rng.uniform(-0.5, 0.5) * dlat
        lon0 = lon[j] + rng.uniform(-0.5, 0.5) * dlon
        origin = (round(float(lat0), 4), round(float(lon0), 4))
        frame = GeoFrame(*origin, z_surface=D)
        blat, blon = frame.to_geodetic(bx, by)
        box = (float(blat.min()), float(blat.max()), float(blon.min()), float(blon.max()))
        if box[0] < lat[0] + dlat or box[1] > lat[-1] - dlat:
            continue
        if box[2] < lon[0] + dlon or box[3] > lon[-1] - dlon:
            continue
        rows = np.flatnonzero((lat >= box[0] - 1.5 * dlat) & (lat <= box[1] + 1.5 * dlat))
        cols = np.flatnonzero((lon >= box[2] - 1.5 * dlon) & (lon <= box[3] + 1.5 * dlon))
        cut = topo[np.ix_(rows, cols)]
        heights = np.round(_resample(frame, lat[rows], lon[cols], cut, x), 3)
        land = float(np.mean(heights >= D))
        labels = _navigable_labels(heights, s)
        counts = np.bincount(labels.ravel())[1:]
        if not 0.05 <= land <= 0.65 or counts.size == 0 or counts.max() < 0.15 * heights.size:
            continue
        title = (
            f"Salish Sea topography and bathymetry, a {L / 1000:g} km window from "
            f"{_lat_lon(*origin)}"
        )
        # Fixed, so that the file is the same bytes for the same arguments.
        history = (
            f"auvfleet {__version__} scenario random --seed {seed} --kind real "
            f"--size {_number(L)}: a window of topobathy.npz"
        )
        terrain = Terrain(x, x.copy(), heights)
        lines = [
            "[geo]",
            f"origin = {_v(list(origin))}   # [lat, lon] of the domain corner (x = 0, y = 0)",
            "",
            "[terrain]",
            f"resolution = {_v(s.resolution)}",
            'file = "terrain.nc"       # GEBCO layout: elevation(lat, lon), metres, positive up',
        ]
        return _World(
            terrain=terrain,
            solids=StaticObstacles(),
            propose=_grid_proposer(terrain, labels, s, D),
            labels=labels,
            toml=lines,
            summary=(
                f"a {L / 1000:g} km window of the real Salish Sea bathymetry "
                f"(matplotlib's topobathy.npz, 2.4 km cells) from {_lat_lon(*origin)}, "
                f"{100 * land:.0f} % land"
            ),
            blocked_by="land or a shoal",
            make_files=partial(_gebco_bytes, lat[rows], lon[cols], cut, title, history),
            heights=heights,
            frame=frame,
        )
    return None


def _gebco_bytes(
    lat: NDArray, lon: NDArray, elevation: NDArray, title: str, history: str
) -> dict[str, bytes]:
    """``{"terrain.nc": bytes}``: the grid written by ``write_gebco_netcdf`` (through a
    temporary folder), with a fixed ``history`` so that the bytes depend on the data only."""
    from auvfleet.scenario.bathymetry import write_gebco_netcdf

    with tempfile.TemporaryDirectory(prefix="auvfleet-random-") as tmp:
        path = Path(tmp) / "terrain.nc"
        write_gebco_netcdf(
            path, lat, lon, elevation, title=title, source=_SALISH_SOURCE, history=history
        )
        return {"terrain.nc": path.read_bytes()}


def _lat_lon(lat: float, lon: float) -> str:
    """``48.2863° N, 124.3262° W``."""
    ns = "N" if lat >= 0 else "S"
    ew = "E" if lon >= 0 else "W"
    return f"{abs(lat):.4f}° {ns}, {abs(lon):.4f}° {ew}"
