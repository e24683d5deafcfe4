"""Bathymetry files: NetCDF and GeoTIFF seabeds resampled onto the local grid."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import rasterio
import xarray as xr
from rasterio.transform import Affine
from rasterio.warp import transform as warp_transform
from scipy.interpolate import RegularGridInterpolator

from auvfleet.scenario.bathymetry import BathymetryError, read_bathymetry, write_gebco_netcdf
from auvfleet.scenario.bathymetry.local_grid import geodetic_grid
from auvfleet.scenario.geo import GeoFrame

# A 20 km × 15 km domain off Vancouver Island; it spans lat 48.30..48.44, lon -125.60..-125.33.
FRAME = GeoFrame(48.3, -125.6, z_surface=5.0)
X = np.linspace(0.0, 20_000.0, 41)
Y = np.linspace(0.0, 15_000.0, 31)
Z_MIN = -3000.0
# The file grid: 0.05° cells around the domain.
LAT = np.arange(48.0, 48.8001, 0.05)
LON = np.arange(-126.0, -125.0001, 0.05)


def nodes(frame: GeoFrame = FRAME, x=X, y=Y):
    """Exact (lat, lon) (ny, nx) of the local nodes."""
    xx, yy = np.meshgrid(x, y)
    return frame.to_geodetic(xx, yy)


def plane(lat, lon):
    """A seabed linear in lat/lon [m]: -1010..-956 m over the domain."""
    return -1000.0 - 300.0 * (np.asarray(lat) - 48.0) + 200.0 * (np.asarray(lon) + 126.0)


def write_nc(path, lat, lon, data, *, name="elevation", attrs=None, dims=("lat", "lon"), **kw):
    coords = {
        dims[0]: (dims[0], lat, {"units": "degrees_north", "standard_name": "latitude"}),
        dims[1]: (dims[1], lon, {"units": "degrees_east", "standard_name": "longitude"}),
    }
    ds = xr.Dataset({name: (dims, data, dict(attrs or {"units": "m"}))}, coords=coords)
    ds.to_netcdf(path, **kw)
    return path


def expected_z(e, z_surface=FRAME.z_surface, z_min=Z_MIN):
    z = np.where(e >= 0.0, z_surface, z_surface + e)
    return np.maximum(z, z_min)


# --- NetCDF ------------------------------------------------------------------------------


def test_gebco_plane_is_reproduced(tmp_path):
    lat, lon = nodes()
    path = write_nc(tmp_path / "gebco.nc", LAT, LON, plane(LAT[:, None], LON[None, :]))
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    assert z.shape == (Y.size, X.size)
    e = plane(lat, lon)
    assert e.max() < -900 and e.min() > -1100  # a real, varying seabed
    np.testing.assert_allclose(z, FRAME.z_surface + e, rtol=1e-6)
    # The corner node (0, 0) is the origin itself.
    assert z[0, 0] == pytest.approx(5.0 + plane(48.3, -125.6), rel=1e-9)


def test_lattice_interpolation_of_lat_lon_is_within_a_centimetre():
    # A large, northern domain, where the tangent plane curves most: 40 km at 60° N.
    frame = GeoFrame(60.0, 5.0)
    x = np.linspace(0.0, 40_000.0, 401)
    y = np.linspace(-5_000.0, 35_000.0, 333)
    lat, lon = geodetic_grid(frame, x, y)
    lat_e, lon_e = nodes(frame, x, y)
    err = 111_320.0 * np.hypot(lat - lat_e, (lon - lon_e) * np.cos(np.radians(lat_e)))
    assert err.max() < 0.01
    # Not trivially exact: the interpolation is really in use between lattice nodes.
    assert err.max() > 1e-6


def test_depth_positive_down_attribute(tmp_path):
    lat, lon = nodes()
    depth = -plane(LAT[:, None], LON[None, :])
    path = write_nc(tmp_path / "d.nc", LAT, LON, depth, name="depth", attrs={"positive": "down"})
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    np.testing.assert_allclose(z, FRAME.z_surface + plane(lat, lon), rtol=1e-6)


def test_positive_argument_overrides_the_attribute(tmp_path):
    lat, lon = nodes()
    depth = -plane(LAT[:, None], LON[None, :])
    # The attribute is wrong: the values are depths.
    path = write_nc(tmp_path / "d.nc", LAT, LON, depth, attrs={"units": "m", "positive": "up"})
    as_up = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    assert np.all(as_up == FRAME.z_surface)  # read as heights, all land
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN, positive="down")
    np.testing.assert_allclose(z, FRAME.z_surface + plane(lat, lon), rtol=1e-6)
    # And the other way: a file saying "down" read as "up".
    path2 = write_nc(tmp_path / "e.nc", LAT, LON, -depth, attrs={"positive": "down"})
    z2 = read_bathymetry(path2, FRAME, X, Y, z_min=Z_MIN, positive="up")
    np.testing.assert_allclose(z2, z, rtol=1e-9)
    with pytest.raises(ValueError, match="positive must be 'up' or 'down'"):
        read_bathymetry(path2, FRAME, X, Y, z_min=Z_MIN, positive="sideways")


def test_depth_standard_name_means_down(tmp_path):
    lat, lon = nodes()
    depth = -plane(LAT[:, None], LON[None, :])
    attrs = {"units": "m", "standard_name": "sea_floor_depth_below_geoid"}
    path = write_nc(tmp_path / "deptho.nc", LAT, LON, depth, name="deptho", attrs=attrs)
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    np.testing.assert_allclose(z, FRAME.z_surface + plane(lat, lon), rtol=1e-6)


def test_longitudes_0_360_and_descending_latitude(tmp_path):
    lat, lon = nodes()
    want = FRAME.z_surface + plane(lat, lon)
    e = plane(LAT[:, None], LON[None, :])
    p360 = write_nc(tmp_path / "east.nc", LAT, LON + 360.0, e)
    np.testing.assert_allclose(read_bathymetry(p360, FRAME, X, Y, z_min=Z_MIN), want, rtol=1e-6)
    pdesc = write_nc(tmp_path / "desc.nc", LAT[::-1], LON, e[::-1])
    np.testing.assert_allclose(read_bathymetry(pdesc, FRAME, X, Y, z_min=Z_MIN), want, rtol=1e-6)
    # Both, with dims stored (lon, lat) and descending longitudes too.
    ds = xr.Dataset(
        {"topo": (("longitude", "latitude"), e[::-1, ::-1].T, {"units": "metres"})},
        coords={
            "latitude": ("latitude", LAT[::-1], {"units": "degrees_north"}),
            "longitude": ("longitude", LON[::-1] + 360.0, {"units": "degrees_east"}),
        },
    )
    pall = tmp_path / "all.cdf"
    ds.to_netcdf(pall)
    np.testing.assert_allclose(read_bathymetry(pall, FRAME, X, Y, z_min=Z_MIN), want, rtol=1e-6)


def test_longitudes_wrapping_across_0_360(tmp_path):
    # A domain across the Greenwich meridian, in a file whose longitudes run 359 → 0 → 1.
    frame = GeoFrame(10.0, -0.3, z_surface=0.0)
    x = np.linspace(0.0, 60_000.0, 25)  # about -0.3 .. 0.25
    y = np.linspace(0.0, 20_000.0, 9)
    lat, lon = nodes(frame, x, y)
    assert lon.min() < 0.0 < lon.max()
    lon_file = (np.arange(-1.0, 1.0001, 0.1) + 360.0) % 360.0  # 359.0, ..., 359.9, 0.0, ..., 1.0
    lat_file = np.arange(9.5, 10.7, 0.1)
    unwrapped = np.arange(-1.0, 1.0001, 0.1)
    e = -500.0 - 100.0 * (lat_file[:, None] - 10.0) + 300.0 * unwrapped[None, :]
    path = write_nc(tmp_path / "wrap.nc", lat_file, lon_file, e)
    z = read_bathymetry(path, frame, x, y, z_min=-1000.0)
    want = -500.0 - 100.0 * (lat - 10.0) + 300.0 * lon
    np.testing.assert_allclose(z, want, rtol=1e-6)


def test_global_grid_interpolates_across_its_seam(tmp_path):
    # A global 1° grid 0..359: the domain lies between the columns 359 and 0 (= 360).
    frame = GeoFrame(10.0, -0.8, z_surface=0.0)
    x = np.linspace(0.0, 150_000.0, 31)  # lon -0.8 .. 0.57
    y = np.linspace(0.0, 10_000.0, 3)
    _, lon = nodes(frame, x, y)
    lat_file = np.arange(-89.5, 90.0, 1.0)
    lon_file = np.arange(0.0, 360.0, 1.0)
    e = np.full((lat_file.size, lon_file.size), -1000.0)
    e[:, 359] = -2000.0
    path = write_nc(tmp_path / "global.nc", lat_file, lon_file, e)
    z = read_bathymetry(path, frame, x, y, z_min=-5000.0)
    want = np.where(lon < 0.0, -2000.0 + 1000.0 * (lon + 1.0), -1000.0)
    np.testing.assert_allclose(z, want, rtol=1e-9, atol=1e-6)
    assert z.min() < -1700.0  # the seam's column 359 was really read


def test_fill_values_and_nan_are_filled_from_the_nearest_valid_cell(tmp_path):
    lat, lon = nodes()
    lat_f = np.arange(48.25, 48.5, 0.025)
    lon_f = np.arange(-125.65, -125.25, 0.04)  # 10 columns
    e = np.where(np.arange(lon_f.size) < 5, -800.0, -1200.0)[None, :].repeat(lat_f.size, 0)
    filled = e.copy()
    stored = e.astype(np.int16)
    stored[:, 3] = -32767  # _FillValue: nearest valid cells are columns 2 and 4 (-800)
    stored[4:7, 7] = -999  # missing_value: nearest is column 6 or 8 (-1200)
    ds = xr.Dataset(
        {"elevation": (("lat", "lon"), stored, {"units": "m", "missing_value": np.int16(-999)})},
        coords={"lat": ("lat", lat_f), "lon": ("lon", lon_f)},
    )
    ds.to_netcdf(tmp_path / "fill.nc", encoding={"elevation": {"_FillValue": np.int16(-32767)}})
    z = read_bathymetry(tmp_path / "fill.nc", FRAME, X, Y, z_min=-5000.0)
    ref = RegularGridInterpolator((lat_f, lon_f), filled)(np.stack([lat, lon], -1))
    np.testing.assert_allclose(z, FRAME.z_surface + ref, rtol=1e-9)
    # Both values are there, and nothing from the fill values (-32767, -999) leaked in.
    assert z.max() == pytest.approx(-795.0) and z.min() == pytest.approx(-1195.0)

    # NaN in a float file, a patch the domain's nodes sample.
    e_nan = plane(LAT[:, None], LON[None, :])
    patch = (slice(7, 9), slice(10, 13))  # around lat 48.35..48.4, lon -125.5..-125.4
    e_nan[patch] = np.nan
    path = write_nc(tmp_path / "nan.nc", LAT, LON, e_nan)
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    assert np.all(np.isfinite(z))
    exact = FRAME.z_surface + plane(lat, lon)
    touched = np.abs(z - exact) > 1e-6
    assert touched.any() and not touched.all()  # the patch changed some nodes, only some
    # A filled cell takes a neighbour's value: the seabed there stays within the plane's
    # range over the patch and its ring of neighbours.
    ring = plane(LAT[6:10, None], LON[None, 9:14])
    assert np.all(z[touched] >= FRAME.z_surface + ring.min() - 1e-6)
    assert np.all(z[touched] <= FRAME.z_surface + ring.max() + 1e-6)


def test_land_is_at_the_surface_and_deep_water_on_the_floor(tmp_path):
    _, lon = nodes()
    # Crossing the shoreline at lon -125.45 and reaching 4500 m down in the west.
    e = 30_000.0 * (LON[None, :] + 125.45) + 0.0 * LAT[:, None]
    path = write_nc(tmp_path / "coast.nc", LAT, LON, e)
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    e_nodes = 30_000.0 * (lon + 125.45)
    land = e_nodes >= 0.0
    deep = FRAME.z_surface + e_nodes < Z_MIN
    assert land.any() and deep.any() and (~land & ~deep).any()
    assert np.all(z[land] == FRAME.z_surface)
    assert np.all(z[deep] == Z_MIN)
    mid = ~land & ~deep
    np.testing.assert_allclose(z[mid], FRAME.z_surface + e_nodes[mid], rtol=1e-6)
    assert np.all((z >= Z_MIN) & (z <= FRAME.z_surface))


def test_feet_are_converted(tmp_path):
    lat, lon = nodes()
    e_ft = plane(LAT[:, None], LON[None, :]) / 0.3048
    path = write_nc(tmp_path / "ft.nc", LAT, LON, e_ft, attrs={"units": "feet"})
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    np.testing.assert_allclose(z, FRAME.z_surface + plane(lat, lon), rtol=1e-6)


def test_a_length_one_time_dimension_is_squeezed(tmp_path):
    lat, lon = nodes()
    e = plane(LAT[:, None], LON[None, :])[None]
    ds = xr.Dataset(
        {"z": (("time", "y", "x"), e)},  # GMT-style names without units
        coords={"y": LAT, "x": LON, "time": [0.0]},
    )
    ds.to_netcdf(tmp_path / "gmt.nc4")
    z = read_bathymetry(tmp_path / "gmt.nc4", FRAME, X, Y, z_min=Z_MIN)
    np.testing.assert_allclose(z, FRAME.z_surface + plane(lat, lon), rtol=1e-6)


def test_the_only_2d_float_variable_is_found(tmp_path):
    lat, lon = nodes()
    ds = xr.Dataset(
        {
            "seabed": (("lat", "lon"), plane(LAT[:, None], LON[None, :])),
            "tid": (("lat", "lon"), np.ones((LAT.size, LON.size), np.int8)),
            "crs": ((), 0),
        },
        coords={"lat": ("lat", LAT, {"units": "degrees_north"}), "lon": LON},
    )
    ds.to_netcdf(tmp_path / "other.netcdf")
    z = read_bathymetry(tmp_path / "other.netcdf", FRAME, X, Y, z_min=Z_MIN)
    np.testing.assert_allclose(z, FRAME.z_surface + plane(lat, lon), rtol=1e-6)
    # Naming a variable picks it over auto-detection.
    ds["elevation"] = ds["seabed"] - 100.0
    ds.to_netcdf(tmp_path / "two.nc")
    z_named = read_bathymetry(tmp_path / "two.nc", FRAME, X, Y, z_min=Z_MIN, variable="seabed")
    z_auto = read_bathymetry(tmp_path / "two.nc", FRAME, X, Y, z_min=Z_MIN)
    np.testing.assert_allclose(z_named, z, rtol=1e-9)
    np.testing.assert_allclose(z_auto, z - 100.0, rtol=1e-9)


def test_classic_netcdf3_file(tmp_path):
    lat, lon = nodes()
    path = write_nc(
        tmp_path / "c.nc", LAT, LON, plane(LAT[:, None], LON[None, :]), format="NETCDF3_CLASSIC"
    )
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    np.testing.assert_allclose(z, FRAME.z_surface + plane(lat, lon), rtol=1e-6)


def test_coverage_allows_half_a_cell_beyond_the_outermost_centres(tmp_path):
    lat, lon = nodes()
    d = 0.05
    # The file's last latitude centre 0.4 cell south of the domain's northern edge: covered.
    lat_f = np.arange(lat.max() - 0.4 * d, 48.0, -d)[::-1]
    path = write_nc(tmp_path / "in.nc", lat_f, LON, plane(lat_f[:, None], LON[None, :]))
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    # North of the last centre the value is held: it is the plane at the last centre.
    north = lat > lat_f[-1]
    assert north.any()
    np.testing.assert_allclose(z[north], FRAME.z_surface + plane(lat_f[-1], lon[north]), rtol=1e-6)
    # 0.6 cell: not covered.
    lat_f = np.arange(lat.max() - 0.6 * d, 48.0, -d)[::-1]
    path = write_nc(tmp_path / "out.nc", lat_f, LON, plane(lat_f[:, None], LON[None, :]))
    with pytest.raises(BathymetryError, match="does not cover the domain"):
        read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)


# --- GeoTIFF ------------------------------------------------------------------------------


def from_origin(west, north, xsize, ysize):
    """The north-up affine transform of a raster whose top-left corner is (west, north)."""
    return Affine(xsize, 0.0, west, 0.0, -ysize, north)


def write_tif(path, data, transform, crs, nodata=None):
    with rasterio.open(
        path,
        "w",
        driver="GTiff",
        width=data.shape[1],
        height=data.shape[0],
        count=1,
        dtype=data.dtype,
        crs=crs,
        transform=transform,
        nodata=nodata,
    ) as dst:
        dst.write(data, 1)
    return path


def test_geotiff_in_wgs84(tmp_path):
    lat, lon = nodes()
    d = 0.01
    west, north = -125.7, 48.5
    cols = west + d * (np.arange(60) + 0.5)  # pixel centres
    rows = north - d * (np.arange(30) + 0.5)  # north-up: row 0 is the northernmost
    data = plane(rows[:, None], cols[None, :]).astype(np.float64)
    path = write_tif(tmp_path / "wgs84.tif", data, from_origin(west, north, d, d), "EPSG:4326")
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    np.testing.assert_allclose(z, FRAME.z_surface + plane(lat, lon), rtol=1e-6)
    # positive="down" turns values into depths: all these become land.
    assert np.all(read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN, positive="down") == 5.0)


def test_geotiff_in_utm_10n_with_nodata(tmp_path):
    lat, lon = nodes()
    east, north = (
        np.asarray(v) for v in warp_transform("EPSG:4326", "EPSG:32610", lon.ravel(), lat.ravel())
    )
    east, north = east.reshape(lat.shape), north.reshape(lat.shape)
    assert 300_000 < east.min() < east.max() < 360_000  # west of zone 10's meridian
    px = 250.0
    west, top = np.floor(east.min() / 1000) * 1000 - 1000, np.ceil(north.max() / 1000) * 1000 + 1000
    ncol = int((east.max() + 1000 - west) / px) + 1
    nrow = int((top - (north.min() - 1000)) / px) + 1
    ce = west + px * (np.arange(ncol) + 0.5)
    cn = top - px * (np.arange(nrow) + 0.5)

    def utm_plane(e, n):
        return -600.0 - 0.01 * (e - 300_000.0) + 0.004 * (n - 5_350_000.0)

    data = utm_plane(ce[None, :], cn[:, None])
    hole = (slice(nrow // 2 - 3, nrow // 2 + 3), slice(ncol // 2 - 3, ncol // 2 + 3))
    data[hole] = -9999.0
    path = write_tif(
        tmp_path / "utm.tiff", data, from_origin(west, top, px, px), "EPSG:32610", nodata=-9999.0
    )
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    exact = FRAME.z_surface + utm_plane(east, north)
    assert exact.max() - exact.min() > 100  # a real slope
    assert np.all(z > -2000)  # no nodata leaked in
    # Away from the hole (more than 2 pixels), the plane is reproduced exactly.
    hole_e = ce[hole[1]].mean()
    hole_n = cn[hole[0]].mean()
    far = (np.abs(east - hole_e) > 5 * px) | (np.abs(north - hole_n) > 5 * px)
    near = ~far
    assert far.any() and near.any()
    np.testing.assert_allclose(z[far], exact[far], rtol=1e-6)
    # Near the hole, values come from valid pixels nearby: within the plane's range over
    # the hole grown by 3 pixels (the fill reaches 3 pixels, the stencil one more).
    ring = utm_plane(
        ce[None, hole[1].start - 4 : hole[1].stop + 4],
        cn[hole[0].start - 4 : hole[0].stop + 4, None],
    )
    assert np.all(z[near] >= FRAME.z_surface + ring.min() - 1e-6)
    assert np.all(z[near] <= FRAME.z_surface + ring.max() + 1e-6)
    assert np.abs(z[near] - exact[near]).max() > 0.1  # the fill really changed them


def test_geotiff_not_covering(tmp_path):
    data = np.full((10, 10), -100.0)
    path = write_tif(
        tmp_path / "small.tif", data, from_origin(-125.6, 48.35, 0.01, 0.01), "EPSG:4326"
    )
    with pytest.raises(
        BathymetryError,
        match=r"does not cover the domain: .* the file lat 48\.2500\.\.48\.3500, "
        r"lon -125\.6000\.\.-125\.5000",
    ):
        read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)


# --- Bad files ------------------------------------------------------------------------------


def test_not_covering_the_domain(tmp_path):
    path = write_nc(tmp_path / "far.nc", LAT + 2.0, LON, plane(LAT[:, None], LON[None, :]))
    with pytest.raises(BathymetryError) as info:
        read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    msg = str(info.value)
    assert "far.nc" in msg and "\n" not in msg
    assert (
        "does not cover the domain: the domain spans lat 48.2997..48.4349, "
        "lon -125.6000..-125.3297; the file lat 49.9750..50.8250, lon -126.0250..-125.0250" in msg
    )
    # The same in 0–360: the file's range is reported next to the domain's.
    path = write_nc(
        tmp_path / "far360.nc", LAT + 2.0, LON + 360.0, plane(LAT[:, None], LON[None, :])
    )
    with pytest.raises(
        BathymetryError, match=r"the file lat 49\.9750\.\.50\.8250, lon -126\.0250\.\.-125\.0250"
    ):
        read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)


def test_no_usable_variable(tmp_path):
    ds = xr.Dataset(
        {
            "tid": (("lat", "lon"), np.ones((LAT.size, LON.size), np.int8)),
            "weights": (("lat",), np.ones(LAT.size)),
        },
        coords={"lat": LAT, "lon": LON},
    )
    ds.to_netcdf(tmp_path / "novar.nc")
    with pytest.raises(
        BathymetryError, match=r"no bathymetry variable.*\(variables: tid, weights\)"
    ):
        read_bathymetry(tmp_path / "novar.nc", FRAME, X, Y, z_min=Z_MIN)
    with pytest.raises(BathymetryError, match=r"no variable 'height' \(variables: tid, weights\)"):
        read_bathymetry(tmp_path / "novar.nc", FRAME, X, Y, z_min=Z_MIN, variable="height")


@pytest.mark.parametrize("units", ["degrees", "m/s", "km"])
def test_wrong_units(tmp_path, units):
    path = write_nc(
        tmp_path / "u.nc", LAT, LON, plane(LAT[:, None], LON[None, :]), attrs={"units": units}
    )
    with pytest.raises(
        BathymetryError, match=f"variable 'elevation': units '{units}' are not metres"
    ):
        read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)


def test_3d_variable(tmp_path):
    e = np.stack([plane(LAT[:, None], LON[None, :])] * 2)
    ds = xr.Dataset(
        {"elevation": (("time", "lat", "lon"), e)}, coords={"lat": LAT, "lon": LON, "time": [0, 1]}
    )
    ds.to_netcdf(tmp_path / "3d.nc")
    with pytest.raises(
        BathymetryError,
        match=r"variable 'elevation' has dims \(time, lat, lon\) shape \(2, 17, 20\)",
    ):
        read_bathymetry(tmp_path / "3d.nc", FRAME, X, Y, z_min=Z_MIN)


def test_all_nan_over_the_domain(tmp_path):
    e = plane(LAT[:, None], LON[None, :])
    e[4:11, 6:16] = np.nan  # lat 48.2..48.5, lon -125.7..-125.25: all the cells over the domain
    path = write_nc(tmp_path / "nan.nc", LAT, LON, e)
    with pytest.raises(BathymetryError, match="no valid values over the domain"):
        read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)


@pytest.mark.parametrize("fmt", ["NETCDF4", "NETCDF3_CLASSIC"])
def test_truncated_netcdf(tmp_path, fmt):
    path = write_nc(tmp_path / "t.nc", LAT, LON, plane(LAT[:, None], LON[None, :]), format=fmt)
    read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)  # whole, it reads
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(BathymetryError, match=r"'.*t\.nc': cannot read as NetCDF \(truncated"):
        read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)


def test_not_netcdf_at_all(tmp_path):
    path = tmp_path / "notes.nc"
    path.write_text("lat,lon,depth\n48.3,-125.6,1000\n")
    with pytest.raises(
        BathymetryError, match=r"notes\.nc': not a NetCDF file \(it starts with b'lat,lon,'\)"
    ):
        read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    tif = tmp_path / "notes.tif"
    tif.write_text("not a tiff")
    with pytest.raises(BathymetryError, match="cannot read as GeoTIFF"):
        read_bathymetry(tif, FRAME, X, Y, z_min=Z_MIN)


def test_missing_file_and_unknown_suffix(tmp_path):
    with pytest.raises(BathymetryError, match="no such file"):
        read_bathymetry(tmp_path / "gone.nc", FRAME, X, Y, z_min=Z_MIN)
    (tmp_path / "grid.xyz").write_text("1 2 3\n")
    with pytest.raises(BathymetryError, match=r"unsupported file type '\.xyz'"):
        read_bathymetry(tmp_path / "grid.xyz", FRAME, X, Y, z_min=Z_MIN)


def test_projected_netcdf_has_no_lat_lon(tmp_path):
    ds = xr.Dataset(
        {"z": (("y", "x"), np.zeros((3, 4)))},
        coords={
            "y": ("y", [0.0, 1.0, 2.0], {"units": "m"}),
            "x": ("x", np.arange(4.0), {"units": "m"}),
        },
    )
    ds.to_netcdf(tmp_path / "proj.nc")
    with pytest.raises(BathymetryError, match=r"variable 'z' on \(y, x\) has no 1-D latitude"):
        read_bathymetry(tmp_path / "proj.nc", FRAME, X, Y, z_min=Z_MIN)


def test_error_is_one_line_and_picklable(tmp_path):
    err = BathymetryError(tmp_path / "a.nc", "no valid values over the domain")
    again = pickle.loads(pickle.dumps(err))
    assert str(again) == str(err) and again.problem == err.problem and again.path == err.path
    assert isinstance(err, ValueError)


def test_bad_arguments(tmp_path):
    path = write_nc(tmp_path / "g.nc", LAT, LON, plane(LAT[:, None], LON[None, :]))
    with pytest.raises(ValueError, match="x must be strictly increasing"):
        read_bathymetry(path, FRAME, X[::-1], Y, z_min=Z_MIN)
    with pytest.raises(ValueError, match="z_min"):
        read_bathymetry(path, FRAME, X, Y, z_min=10.0)


# --- Writing ---------------------------------------------------------------------------------


def test_write_gebco_netcdf_round_trip(tmp_path):
    lat = np.arange(48.0, 48.8001, 0.05)
    lon = np.arange(-126.0, -125.0001, 0.05)
    e = np.round(plane(lat[:, None], lon[None, :]))
    e[0, 0] = 250.0  # some land
    path = tmp_path / "out" / "gebco.nc"
    path.parent.mkdir()
    write_gebco_netcdf(path, lat, lon, e, title="A test", source="made up", history="now")
    assert sorted(p.name for p in path.parent.iterdir()) == ["gebco.nc"]  # no temporary left
    with xr.open_dataset(path, mask_and_scale=False) as ds:
        assert ds.attrs["Conventions"] == "CF-1.8"
        assert (ds.attrs["title"], ds.attrs["source"], ds.attrs["history"]) == (
            "A test",
            "made up",
            "now",
        )
        v = ds["elevation"]
        assert v.dims == ("lat", "lon") and v.dtype == np.int16
        assert v.attrs["units"] == "m" and v.attrs["positive"] == "up"
        assert v.attrs["standard_name"] == "height_above_mean_sea_level"
        np.testing.assert_array_equal(v.values, e)
        for name, units, axis in (("lat", "degrees_north", "Y"), ("lon", "degrees_east", "X")):
            c = ds[name]
            assert c.attrs["units"] == units and c.attrs["axis"] == axis
            assert c.attrs["standard_name"] == ("latitude" if name == "lat" else "longitude")
            assert "_FillValue" not in c.attrs and "_FillValue" not in c.encoding
        np.testing.assert_allclose(ds["lat"].values, lat)
    # Written and read back: the same seabed (rounded to whole metres).
    lat_n, lon_n = nodes()
    z = read_bathymetry(path, FRAME, X, Y, z_min=Z_MIN)
    np.testing.assert_allclose(z, FRAME.z_surface + plane(lat_n, lon_n), atol=0.51)


def test_write_gebco_netcdf_float_with_nan_and_replacing(tmp_path):
    lat = np.array([48.0, 48.5, 49.0])
    lon = np.array([-126.0, -125.5, -125.0])
    e = np.array([[-10.25, np.nan, -30.0], [-1.0, -2.0, -3.0], [4.0, 5.0, 6.0]])
    path = tmp_path / "f.nc"
    path.write_text("an older file")
    write_gebco_netcdf(path, lat, lon, e, title="t", source="s")
    with xr.open_dataset(path) as ds:
        assert ds["elevation"].encoding["dtype"] == np.float32
        np.testing.assert_array_equal(ds["elevation"].values, e.astype(np.float32))
        assert "written by auvfleet" in ds.attrs["history"]
    with pytest.raises(ValueError, match=r"expected \(nlat, nlon\) = \(3, 2\)"):
        write_gebco_netcdf(path, lat, lon[:2], e, title="t", source="s")
