"""Build the data files of the built-in scenario ``salish-sea``.

- ``salish-sea-gebco.nc``: the real topography and bathymetry of the Salish Sea that ships
  with matplotlib (``cbook.get_sample_data("topobathy.npz")``: ``topo`` (91, 120) [m,
  positive up] on ``latitude`` 48–50 °N × ``longitude`` 234–238 °E, about 2.4 km
  cells), cut to the eastern Strait of Juan de Fuca and written as a CF-1.8 NetCDF file
  in the GEBCO layout (``elevation(lat, lon)``, longitudes in −180–180). The scenario
  loads it through the NetCDF path a user's GEBCO tile takes.
- ``salish-sea-cmems.nc``: a *synthetic* tidal current in the CMEMS layout (``uo``,
  ``vo`` (time, depth, latitude, longitude), m s-1, hourly over 25 h): an M2 ebb and flood
  along the strait (0.5 m/s at the surface, weaker with depth) with a cross-strait shear,
  NaN on land and below the seabed, as in CMEMS products. Values are made up; the layout,
  names and units are the product's.

Run ``python tools/build_salish_sea.py`` to rebuild both files into
``src/auvfleet/scenario/data/``; ``tests/test_geo_scenario.py`` checks that the shipped
files are what this script builds.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from matplotlib import cbook

from auvfleet.scenario.bathymetry import write_gebco_netcdf
from auvfleet.scenario.current_file import write_cmems_netcdf

#: The cut of the sample grid: the eastern Strait of Juan de Fuca, Victoria to Port Angeles.
LAT = (48.0, 48.6)
LON = (-123.8, -123.0)
#: The current file's grid spacing [deg] (a regional 1/36° product) and its times.
CURRENT_STEP = 1.0 / 36.0
CURRENT_HOURS = 25
CURRENT_DEPTHS = np.array([0.5, 10.0, 30.0, 60.0, 100.0, 150.0, 200.0])
M2_PERIOD_H = 12.42


def salish_topography() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lat (nlat,), lon (nlon,) [deg E, −180–180], elevation (nlat, nlon) [m]) of the cut."""
    data = cbook.get_sample_data("topobathy.npz")
    lat = np.asarray(data["latitude"], dtype=np.float64)
    lon = np.asarray(data["longitude"], dtype=np.float64) - 360.0
    topo = np.asarray(data["topo"], dtype=np.float64)
    rows = (lat >= LAT[0]) & (lat <= LAT[1])
    cols = (lon >= LON[0]) & (lon <= LON[1])
    return lat[rows], lon[cols], topo[np.ix_(rows, cols)]


def synthetic_current(lat, lon, elevation):
    """(time, depth, lat_c, lon_c, uo, vo) of the synthetic tidal current."""
    lat_c = np.arange(LAT[0], LAT[1] + 1e-9, CURRENT_STEP)
    lon_c = np.arange(LON[0], LON[1] + 1e-9, CURRENT_STEP)
    # Local depth of the sea at the current grid's nodes (nearest topography cell).
    i = np.abs(lat[:, None] - lat_c[None]).argmin(axis=0)
    j = np.abs(lon[:, None] - lon_c[None]).argmin(axis=0)
    sea_depth = -elevation[np.ix_(i, j)]
    hours = np.arange(CURRENT_HOURS, dtype=np.float64)
    time = np.datetime64("2024-03-01T00:00:00") + (hours * 3600).astype("timedelta64[s]")
    phase = np.cos(2.0 * np.pi * hours / M2_PERIOD_H)[:, None, None, None]
    decay = np.exp(-CURRENT_DEPTHS / 80.0)[None, :, None, None]
    # Flow along the strait (it runs roughly east–west here), a cross-strait shear.
    across = (lat_c - lat_c.mean()) / np.ptp(lat_c)
    speed = 0.5 * (1.0 - 0.6 * across**2)[None, None, :, None]
    uo = speed * decay * phase * np.ones((1, 1, 1, lon_c.size))
    vo = 0.08 * decay * phase * np.sin(np.pi * (lon_c - lon_c[0]) / np.ptp(lon_c))[None, None, None]
    vo = vo * np.ones((1, 1, lat_c.size, 1))
    wet = CURRENT_DEPTHS[:, None, None] < sea_depth[None]
    uo = np.where(wet[None], uo, np.nan)
    vo = np.where(wet[None], vo, np.nan)
    return time, CURRENT_DEPTHS, lat_c, lon_c, uo, vo


def build(out_dir: Path) -> list[Path]:
    lat, lon, elevation = salish_topography()
    bathy = out_dir / "salish-sea-gebco.nc"
    write_gebco_netcdf(
        bathy,
        lat,
        lon,
        elevation,
        title="Salish Sea topography and bathymetry, eastern Strait of Juan de Fuca",
        source="matplotlib sample data topobathy.npz (cbook.get_sample_data)",
    )
    current = out_dir / "salish-sea-cmems.nc"
    write_cmems_netcdf(
        current,
        *synthetic_current(lat, lon, elevation),
        title="Synthetic M2 tidal current, eastern Strait of Juan de Fuca (CMEMS layout)",
        source="auvfleet tools/build_salish_sea.py: synthetic values, not observations",
    )
    return [bathy, current]


if __name__ == "__main__":
    root = Path(__file__).resolve().parents[1]
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "src/auvfleet/scenario/data"
    for path in build(target):
        print(f"wrote {path}")
