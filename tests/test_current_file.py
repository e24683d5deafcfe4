"""Current files (NetCDF) read onto a geo scenario's local grid, and the CMEMS writer.

Every file is made here, in ``tmp_path``. The fields are linear in time, depth, latitude
and longitude, so the bilinear resampling reproduces them exactly at every local node
(checked at the node's own lat/lon) and LayeredCurrent's interpolation between nodes,
layers and snapshots does too, up to the float32 storage of the file.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from auvfleet.environment.currents import LayeredCurrent
from auvfleet.scenario.current_file import (
    CurrentFileError,
    read_current_file,
    write_cmems_netcdf,
)
from auvfleet.scenario.geo import GeoFrame, metres_per_degree

FRAME = GeoFrame(43.0, 5.0, z_surface=50.0)
X, Y = (0.0, 20_000.0), (0.0, 15_000.0)
TIMES = np.datetime64("2024-03-01T00:00:00") + np.arange(6) * np.timedelta64(1, "h")
DEPTH = np.array([0.5, 10.0, 30.0])
LAT = 42.9 + 0.05 * np.arange(9)  # 42.9 .. 43.3
LON = 4.9 + 0.05 * np.arange(11)  # 4.9 .. 5.4
CMEMS_DIMS = ("time", "depth", "latitude", "longitude")
ATOL = 2e-6  # [m/s]: float32 storage of values of order 1


def u_true(hours, depth, lat, lon, ref=(43.0, 5.0)):
    return 0.1 + 0.05 * hours + 2.0 * (lat - ref[0]) - 3.0 * (lon - ref[1]) + 0.01 * depth


def v_true(hours, depth, lat, lon, ref=(43.0, 5.0)):
    return -0.2 + 0.02 * hours + 1.0 * (lat - ref[0]) + 0.5 * (lon - ref[1]) - 0.005 * depth


def fields(lat=LAT, lon=LON, depth=DEPTH, hours=None, ref=(43.0, 5.0)):
    """uo, vo (nt, nl, nlat, nlon) of the analytic field on a file grid."""
    hours = np.arange(TIMES.size, dtype=float) if hours is None else np.asarray(hours)
    h, d, la, lo = np.meshgrid(hours, depth, lat, lon, indexing="ij")
    return u_true(h, d, la, lo, ref), v_true(h, d, la, lo, ref)


def write_cmems(path, lat=LAT, lon=LON, times=TIMES, uo=None, vo=None):
    if uo is None:
        uo, vo = fields(lat, lon)
    write_cmems_netcdf(path, times, DEPTH, lat, lon, uo, vo, title="test", source="analytic")
    return path


def write_raw(path, variables, coords, time_units=None):
    """A NetCDF file of ``variables`` {name: (dims, values, attrs)} on ``coords``."""
    ds = xr.Dataset(
        {name: xr.Variable(*spec) for name, spec in variables.items()},
        coords={name: xr.Variable(*spec) for name, spec in coords.items()},
    )
    encoding = {"time": {"units": time_units}} if time_units and "time" in ds else {}
    ds.to_netcdf(path, encoding=encoding)
    return path


def cmems_coords(lat=LAT, lon=LON, times=TIMES):
    return {
        "time": ("time", times, {"standard_name": "time"}),
        "depth": ("depth", DEPTH, {"units": "m", "positive": "down"}),
        "latitude": ("latitude", lat, {"units": "degrees_north"}),
        "longitude": ("longitude", lon, {"units": "degrees_east"}),
    }


def node_lat_lon(result, frame=FRAME):
    gx, gy = np.meshgrid(result["x"], result["y"])
    return frame.to_geodetic(gx, gy)


def expected(result, hours, depths, func=u_true, frame=FRAME, lon_shift=0.0, ref=(43.0, 5.0)):
    """The analytic field at every snapshot, layer and node of ``result``."""
    lat, lon = node_lat_lon(result, frame)
    return np.stack(
        [
            np.stack([func(h, d, lat, lon + lon_shift, ref) for d in depths])
            for h in np.asarray(hours, dtype=float)
        ]
    )


def read(path, frame=FRAME, **kwargs):
    return read_current_file(path, frame, X, Y, **kwargs)


def raises(path, match, frame=FRAME, **kwargs):
    """The CurrentFileError of reading ``path``: one line, naming the file."""
    with pytest.raises(CurrentFileError, match=match) as info:
        read(path, frame, **kwargs)
    message = str(info.value)
    assert message.startswith(str(path)) and "\n" not in message
    return message


# --- CMEMS, the reference layout -------------------------------------------------------------


def test_cmems_file_is_resampled_exactly_at_every_local_node(tmp_path):
    result = read(write_cmems(tmp_path / "cmems.nc"))
    assert set(result) == {"x", "y", "layers_z", "t", "u", "v"}
    x, y = result["x"], result["y"]
    assert (x[0], x[-1], y[0], y[-1]) == (*X, *Y)
    # About the file's cell (0.05°) in metres, never coarser, and uniform.
    m_lat, m_lon = metres_per_degree(43.07)
    dx, dy = np.diff(x), np.diff(y)
    assert np.allclose(dx, dx[0]) and np.allclose(dy, dy[0])
    assert 0.5 * 0.05 * m_lon < dx[0] <= 0.05 * m_lon
    assert 0.5 * 0.05 * m_lat < dy[0] <= 0.05 * m_lat
    # Deepest layer first: z = z_surface − depth, increasing.
    np.testing.assert_array_equal(result["layers_z"], [20.0, 40.0, 49.5])
    np.testing.assert_array_equal(result["t"], 3600.0 * np.arange(6))
    assert result["u"].shape == (6, 3, y.size, x.size) == result["v"].shape
    assert result["u"].dtype == np.float64
    depths = [30.0, 10.0, 0.5]  # the depth of each layer, in layers_z's order
    np.testing.assert_allclose(result["u"], expected(result, range(6), depths), atol=ATOL)
    np.testing.assert_allclose(result["v"], expected(result, range(6), depths, v_true), atol=ATOL)


def test_start_time_in_the_middle_shifts_t_and_drops_the_earlier_snapshots(tmp_path):
    path = write_cmems(tmp_path / "cmems.nc")
    result = read(path, start_time="2024-03-01T02:30:00Z")
    # The snapshot just before the start (02:00) is kept, at t < 0.
    np.testing.assert_array_equal(result["t"], [-1800.0, 1800.0, 5400.0, 9000.0])
    depths = [30.0, 10.0, 0.5]
    np.testing.assert_allclose(result["u"], expected(result, [2, 3, 4, 5], depths), atol=ATOL)
    # No zone is UTC; an offset is converted to UTC.
    for same in ("2024-03-01T02:30:00", "2024-03-01T03:30:00+01:00"):
        np.testing.assert_array_equal(read(path, start_time=same)["t"], result["t"])
    on_snapshot = read(path, start_time="2024-03-01T03:00:00Z")
    np.testing.assert_array_equal(on_snapshot["t"], [0.0, 3600.0, 7200.0])


def test_layered_current_built_from_the_file_interpolates_the_field(tmp_path):
    result = read(write_cmems(tmp_path / "cmems.nc"), start_time="2024-03-01T02:30:00Z")
    current = LayeredCurrent(**result)
    # Between nodes, between the layers at depth 10 and 0.5 (z 40 and 49.5), between the
    # snapshots at 03:00 and 04:00.
    x, y, depth = 7_300.0, 6_100.0, 5.0
    lat, lon = FRAME.to_geodetic(x, y)
    point = [x, y, FRAME.z_surface - depth]
    velocity = current.velocity([point], t=900.0)[0]
    np.testing.assert_allclose(
        velocity, [u_true(2.75, depth, lat, lon), v_true(2.75, depth, lat, lon), 0.0], atol=1e-5
    )
    # Before t[0] (a negative time, 02:00) the first snapshot holds.
    held = current.velocity([point], t=-5000.0)[0]
    np.testing.assert_allclose(
        held[:2], [u_true(2.0, depth, lat, lon), v_true(2.0, depth, lat, lon)], atol=1e-5
    )


def test_descending_latitude_gives_the_same_field(tmp_path):
    ascending = read(write_cmems(tmp_path / "up.nc"))
    uo, vo = fields()
    flipped = write_cmems(tmp_path / "down.nc", lat=LAT[::-1], uo=uo[:, :, ::-1], vo=vo[:, :, ::-1])
    descending = read(flipped)
    for key in ("u", "v"):
        np.testing.assert_allclose(descending[key], ascending[key], rtol=0, atol=1e-12)
    depths = [30.0, 10.0, 0.5]
    np.testing.assert_allclose(descending["u"], expected(descending, range(6), depths), atol=ATOL)


def test_land_and_fill_values_are_no_current(tmp_path):
    uo, vo = fields()
    land = LON < 5.1  # the file's columns west of 5.1° E, at every time and depth
    uo[..., land] = np.nan
    vo[..., land] = np.nan
    result = read(write_cmems(tmp_path / "coast.nc", uo=uo, vo=vo))
    assert np.all(np.isfinite(result["u"])) and np.all(np.isfinite(result["v"]))
    _, lon = node_lat_lon(result)
    all_land = lon <= 5.05  # every file corner around the node is land
    sea = lon >= 5.1
    assert all_land.any() and sea.any()
    assert np.all(result["u"][..., all_land] == 0.0) and np.all(result["v"][..., all_land] == 0.0)
    full = expected(result, range(6), [30.0, 10.0, 0.5])
    np.testing.assert_allclose(result["u"][..., sea], full[..., sea], atol=ATOL)
    # Between the last land column (5.05°) and the first sea one (5.1°) the current ramps
    # linearly from 0 to the sea column's value.
    lat, lon = node_lat_lon(result)
    between = ~all_land & ~sea
    assert between.any()
    ramp = (lon - 5.05) / 0.05
    for it, il in ((0, 0), (5, 2)):
        depth = [30.0, 10.0, 0.5][il]
        want = ramp * u_true(it, depth, lat, 5.1)
        np.testing.assert_allclose(result["u"][it, il][between], want[between], atol=ATOL)


# --- other layouts ---------------------------------------------------------------------------


def test_hycom_layout_with_longitude_0_360_and_packed_values(tmp_path):
    frame = GeoFrame(35.0, -70.0, z_surface=0.0)
    lat = 34.9 + 0.05 * np.arange(7)
    lon = 289.8 + 0.05 * np.arange(12)  # 289.8 .. 290.35 = −70.2 .. −69.65
    ref = (35.0, 290.0)
    uo, vo = fields(lat, lon, ref=ref)
    uo[0, 0, 0, 0] = np.nan  # a fill value, outside the domain's cells
    packed = {"scale_factor": 0.001, "add_offset": 0.0, "_FillValue": np.int16(-30000)}

    def pack(values):
        return np.where(np.isnan(values), -30000, np.round(values / 0.001)).astype(np.int16)

    path = write_raw(
        tmp_path / "hycom.nc",
        {
            "water_u": (("time", "depth", "lat", "lon"), pack(uo), {"units": "m/s", **packed}),
            "water_v": (("time", "depth", "lat", "lon"), pack(vo), {"units": "m/s", **packed}),
        },
        {
            "time": ("time", TIMES, {"long_name": "Valid Time"}),
            "depth": ("depth", DEPTH, {"units": "m", "positive": "down", "axis": "Z"}),
            "lat": ("lat", lat, {"units": "degrees_north"}),
            "lon": ("lon", lon, {"units": "degrees_east"}),
        },
        time_units="hours since 2000-01-01 00:00:00",
    )
    result = read(path, frame)
    np.testing.assert_array_equal(result["layers_z"], [-30.0, -10.0, -0.5])
    np.testing.assert_array_equal(result["t"], 3600.0 * np.arange(6))
    depths = [30.0, 10.0, 0.5]
    # Packed to 1 mm/s: half a unit of rounding.
    want_u = expected(result, range(6), depths, frame=frame, lon_shift=360.0, ref=ref)
    want_v = expected(result, range(6), depths, v_true, frame=frame, lon_shift=360.0, ref=ref)
    np.testing.assert_allclose(result["u"], want_u, atol=6e-4)
    np.testing.assert_allclose(result["v"], want_v, atol=6e-4)


def test_surface_only_product_is_one_layer_at_the_surface(tmp_path):
    uo, vo = fields(depth=[0.0])
    path = write_raw(
        tmp_path / "surface.nc",
        {
            "ugos": (("time", "latitude", "longitude"), uo[:, 0], {"units": "m/s"}),
            "vgos": (("time", "latitude", "longitude"), vo[:, 0], {"units": "m/s"}),
        },
        {k: v for k, v in cmems_coords().items() if k != "depth"},
    )
    result = read(path)
    np.testing.assert_array_equal(result["layers_z"], [50.0])
    assert result["u"].shape == (6, 1, result["y"].size, result["x"].size)
    np.testing.assert_allclose(result["u"], expected(result, range(6), [0.0]), atol=1e-12)
    np.testing.assert_allclose(result["v"], expected(result, range(6), [0.0], v_true), atol=1e-12)
    LayeredCurrent(**result)


def test_velocity_found_by_standard_name_and_missing_value(tmp_path):
    uo, vo = fields(depth=[0.0])
    uo[:, 0, :, 7] = -999.0  # the column at 5.25° E, just east of the domain (5.0–5.246° E)
    attrs = {"units": "m s-1", "missing_value": -999.0}
    path = write_raw(
        tmp_path / "named.nc",
        {
            "east": (
                CMEMS_DIMS[:1] + CMEMS_DIMS[2:],
                uo[:, 0],
                {**attrs, "standard_name": "eastward_sea_water_velocity"},
            ),
            "north": (
                CMEMS_DIMS[:1] + CMEMS_DIMS[2:],
                vo[:, 0],
                {"standard_name": "northward_sea_water_velocity"},
            ),
        },
        {k: v for k, v in cmems_coords().items() if k != "depth"},
    )
    result = read(path)
    # Unmasked, -999 m/s would be refused as no current; masked, it is land: 0.
    lat, lon = node_lat_lon(result)
    west, east = lon <= 5.2, lon > 5.2
    assert west.any() and east.any()
    want = expected(result, range(6), [0.0])
    np.testing.assert_allclose(result["u"][..., west], want[..., west], atol=1e-12)
    ramp = 1.0 - (lon - 5.2) / 0.05
    np.testing.assert_allclose(
        result["u"][4, 0][east], (ramp * u_true(4.0, 0.0, lat, 5.2))[east], atol=1e-12
    )
    np.testing.assert_allclose(result["v"], expected(result, range(6), [0.0], v_true), atol=1e-12)


@pytest.mark.parametrize(
    ("units", "factor"),
    [
        ("cm s-1", 100.0),
        ("cm/s", 100.0),
        ("m s-1", 1.0),
        ("m/s", 1.0),
        ("m s**-1", 1.0),
        ("meter second-1", 1.0),
        ("m.s-1", 1.0),
        (None, 1.0),
    ],
)
def test_velocity_units_are_converted_to_m_per_s(tmp_path, units, factor):
    uo, vo = fields()
    attrs = {} if units is None else {"units": units}
    path = write_raw(
        tmp_path / "units.nc",
        {"uo": (CMEMS_DIMS, uo * factor, attrs), "vo": (CMEMS_DIMS, vo * factor, attrs)},
        cmems_coords(),
    )
    result = read(path)
    depths = [30.0, 10.0, 0.5]
    np.testing.assert_allclose(result["u"], expected(result, range(6), depths), atol=1e-12)
    np.testing.assert_allclose(result["v"], expected(result, range(6), depths, v_true), atol=1e-12)


def test_global_file_read_across_its_longitude_seam(tmp_path):
    frame = GeoFrame(10.0, -0.1, z_surface=0.0)  # the domain straddles 0° E
    lat = np.arange(8.0, 12.5, 1.0)
    lon = np.arange(0.0, 360.0, 1.0)  # 0 .. 359: periodic
    wrapped = (lon + 180.0) % 360.0 - 180.0  # the field is smooth across 0°
    h, la, lo = np.meshgrid(np.arange(6.0), lat, wrapped, indexing="ij")
    uo, vo = 0.2 + 0.1 * lo + 0.01 * h, 0.3 * (la - 10.0)
    dims = ("time", "latitude", "longitude")
    path = write_raw(
        tmp_path / "global.nc",
        {"uos": (dims, uo, {"units": "m s-1"}), "vos": (dims, vo, {"units": "m s-1"})},
        {k: v for k, v in cmems_coords(lat, lon).items() if k != "depth"},
    )
    result = read(path, frame)
    lat_n, lon_n = node_lat_lon(result, frame)
    assert lon_n.min() < 0.0 < lon_n.max()
    np.testing.assert_allclose(result["u"][2, 0], 0.2 + 0.1 * lon_n + 0.02, atol=1e-12)
    np.testing.assert_allclose(result["v"][2, 0], 0.3 * (lat_n - 10.0), atol=1e-12)


def test_unsorted_time_coordinate_is_sorted(tmp_path):
    order = np.array([3, 0, 5, 1, 4, 2])
    uo, vo = fields(hours=order.astype(float))
    path = write_raw(
        tmp_path / "shuffled.nc",
        {"uo": (CMEMS_DIMS, uo, {"units": "m s-1"}), "vo": (CMEMS_DIMS, vo, {"units": "m s-1"})},
        cmems_coords(times=TIMES[order]),
    )
    result = read(path, start_time="2024-03-01T01:00:00Z")
    np.testing.assert_array_equal(result["t"], 3600.0 * np.arange(5))
    depths = [30.0, 10.0, 0.5]
    np.testing.assert_allclose(result["u"], expected(result, range(1, 6), depths), atol=1e-12)


def test_one_time_file_is_a_steady_field(tmp_path):
    uo, vo = fields(hours=[0.0])
    path = write_cmems(tmp_path / "steady.nc", times=TIMES[:1], uo=uo, vo=vo)
    result = read(path)
    np.testing.assert_array_equal(result["t"], [0.0])
    assert result["u"].shape[0] == 1
    current = LayeredCurrent(**result)
    point = [[5_000.0, 5_000.0, 45.0]]
    np.testing.assert_array_equal(current.velocity(point, -1e5), current.velocity(point, 1e6))
    np.testing.assert_array_equal(read(path, start_time="2024-03-01T00:00:00Z")["t"], [0.0])
    raises(path, "is not the file's only time 2024-03-01T00:00:00Z", start_time="2024-03-02")


def test_depth_coordinate_positive_up_is_negated(tmp_path):
    uo, vo = fields()
    dims = ("time", "z", "latitude", "longitude")
    coords = cmems_coords()
    del coords["depth"]
    coords["z"] = ("z", -DEPTH, {"units": "m", "positive": "up"})
    path = write_raw(
        tmp_path / "z_up.nc",
        {"uo": (dims, uo, {"units": "m s-1"}), "vo": (dims, vo, {"units": "m s-1"})},
        coords,
    )
    result = read(path)
    np.testing.assert_array_equal(result["layers_z"], [20.0, 40.0, 49.5])
    np.testing.assert_allclose(
        result["u"], expected(result, range(6), [30.0, 10.0, 0.5]), atol=1e-12
    )


def test_nemo_style_two_dimensional_rectilinear_coordinates(tmp_path):
    uo, vo = fields()
    nav_lon, nav_lat = np.meshgrid(LON, LAT)
    dims = ("time_counter", "deptht", "y", "x")
    path = write_raw(
        tmp_path / "nemo.nc",
        {"uo": (dims, uo, {"units": "m/s"}), "vo": (dims, vo, {"units": "m/s"})},
        {
            "time_counter": ("time_counter", TIMES, {"standard_name": "time"}),
            "deptht": ("deptht", DEPTH, {"units": "m", "positive": "down"}),
            "nav_lat": (("y", "x"), nav_lat, {"units": "degrees_north"}),
            "nav_lon": (("y", "x"), nav_lon, {"units": "degrees_east"}),
        },
    )
    result = read(path)
    np.testing.assert_allclose(
        result["u"], expected(result, range(6), [30.0, 10.0, 0.5]), atol=1e-12
    )


def test_max_nodes_caps_the_grid(tmp_path):
    fine_lat = 42.9 + 0.005 * np.arange(81)
    fine_lon = 4.9 + 0.005 * np.arange(101)
    uo, vo = fields(fine_lat, fine_lon)
    path = write_cmems(tmp_path / "fine.nc", lat=fine_lat, lon=fine_lon, uo=uo, vo=vo)
    assert read(path)["x"].size > 40  # ~400 m cells over 20 km
    capped = read(path, max_nodes=7)
    assert (capped["x"].size, capped["y"].size) == (7, 7)
    np.testing.assert_allclose(
        capped["u"], expected(capped, range(6), [30.0, 10.0, 0.5]), atol=ATOL
    )


# --- bad files -------------------------------------------------------------------------------


def test_file_not_covering_the_domain(tmp_path):
    path = write_cmems(tmp_path / "cmems.nc")
    message = raises(
        path,
        r"does not cover the domain: domain lat 43\.99973 to 44\.13500, lon 5\.00000",
        frame=GeoFrame(44.0, 5.0),
    )
    assert "file lat 42.90000 to 43.30000" in message
    # The domain's east edge beyond the file's last column: by up to half a cell the edge
    # value holds; further, it is an error.
    east = GeoFrame(43.0, 0.0).to_geodetic([X[1], X[1]], [Y[0], Y[1]])[1].max()
    within = GeoFrame(43.0, LON[-1] - east + 0.02, z_surface=50.0)
    assert np.all(np.isfinite(read(path, within)["u"]))
    raises(path, "does not cover the domain", frame=GeoFrame(43.0, LON[-1] - east + 0.03))


def test_file_without_current_variables(tmp_path):
    temperature = np.zeros((6, 3, LAT.size, LON.size))
    path = write_raw(
        tmp_path / "thetao.nc",
        {"thetao": (CMEMS_DIMS, temperature, {"units": "degC"})},
        cmems_coords(),
    )
    raises(path, r"no current variables \(looked for uo/vo, water_u/water_v.*variables: thetao")


def test_named_variables_must_exist(tmp_path):
    path = write_cmems(tmp_path / "cmems.nc")
    raises(path, r"no variable 'foo'; variables: uo, vo", u="foo", v="vo")
    raises(path, "give both u and v", u="uo")
    result = read(path, u="vo", v="uo")  # the names given win over the detection
    depths = [30.0, 10.0, 0.5]
    np.testing.assert_allclose(result["u"], expected(result, range(6), depths, v_true), atol=ATOL)


def test_wrong_units(tmp_path):
    uo, vo = fields()
    path = write_raw(
        tmp_path / "kg.nc",
        {"uo": (CMEMS_DIMS, uo, {"units": "kg m-2"}), "vo": (CMEMS_DIMS, vo, {"units": "m s-1"})},
        cmems_coords(),
    )
    raises(path, r"units 'kg m-2' of variable 'uo' are not a speed")


def test_start_time_outside_the_file(tmp_path):
    path = write_cmems(tmp_path / "cmems.nc")
    range_text = r"outside the file's time range 2024-03-01T00:00:00Z to 2024-03-01T05:00:00Z"
    raises(
        path, r"start_time 2024-03-01T05:00:01Z is " + range_text, start_time="2024-03-01T05:00:01Z"
    )
    raises(path, r"start_time 2024-02-29T23:00:00Z is " + range_text, start_time="2024-02-29T23:00")
    raises(path, "is not an ISO 8601 time", start_time="1 March 2024")


def test_variable_with_wrong_dims(tmp_path):
    dims = ("time", "latitude")
    values = np.zeros((6, LAT.size))
    coords = {k: v for k, v in cmems_coords().items() if k in dims}
    path = write_raw(
        tmp_path / "2d.nc",
        {"uo": (dims, values, {"units": "m s-1"}), "vo": (dims, values, {"units": "m s-1"})},
        coords,
    )
    raises(path, r"variable 'uo' has dims \(time, latitude\); expected")
    dims4 = ("time", "member", "latitude", "longitude")
    uo, vo = fields()
    path4 = write_raw(
        tmp_path / "ensemble.nc",
        {"uo": (dims4, uo, {"units": "m s-1"}), "vo": (dims4, vo, {"units": "m s-1"})},
        {k: v for k, v in cmems_coords().items() if k != "depth"},
    )
    raises(path4, r"has dims \(time, member, latitude, longitude\).*'member' is not recognised")


def test_truncated_netcdf(tmp_path):
    path = write_cmems(tmp_path / "cut.nc")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    raises(path, "cannot read")


def test_not_a_netcdf_file(tmp_path):
    path = tmp_path / "notes.nc"
    path.write_text("time,u,v\n0,0.1,0.2\n")
    raises(path, "cannot read as NetCDF")
    raises(tmp_path / "missing.nc", "no such file")


def test_all_land_over_the_domain_and_undeclared_fill(tmp_path):
    uo, vo = fields()
    path = write_cmems(tmp_path / "land.nc", uo=np.full_like(uo, np.nan), vo=vo)
    raises(path, r"variable 'uo' has no valid current over the domain")
    uo[0, 0, 3, 3] = 1e20  # a fill value the file does not declare
    bad = write_raw(
        tmp_path / "fill.nc",
        {"uo": (CMEMS_DIMS, uo, {"units": "m s-1"}), "vo": (CMEMS_DIMS, vo, {"units": "m s-1"})},
        cmems_coords(),
    )
    raises(bad, "not a current")


# --- the writer ------------------------------------------------------------------------------


def test_cmems_writer_makes_a_cf_file_atomically(tmp_path):
    path = tmp_path / "current.nc"
    path.write_text("old")
    uo, vo = fields()
    uo[:, :, 0, 0] = np.nan
    write_cmems_netcdf(path, TIMES, DEPTH, LAT, LON, uo, vo, title="Synthetic", source="tests")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["current.nc"]  # no temporary left
    with xr.open_dataset(path, decode_times=False, mask_and_scale=False) as raw:
        assert raw.attrs["Conventions"] == "CF-1.8"
        assert (raw.attrs["title"], raw.attrs["source"]) == ("Synthetic", "tests")
        assert "auvfleet" in raw.attrs["history"]
        assert raw["time"].attrs["units"].startswith("seconds since 1970-01-01")
        assert raw["depth"].attrs["positive"] == "down" and raw["depth"].attrs["units"] == "m"
        assert raw["latitude"].attrs["units"] == "degrees_north"
        assert raw["longitude"].attrs["standard_name"] == "longitude"
        for name, standard in (("uo", "eastward"), ("vo", "northward")):
            assert raw[name].dtype == np.float32
            assert raw[name].attrs["units"] == "m s-1"
            assert raw[name].attrs["standard_name"] == f"{standard}_sea_water_velocity"
            assert raw[name].attrs["_FillValue"] == np.float32(1e20)
        assert raw["uo"].values[0, 0, 0, 0] == np.float32(1e20)
    with xr.open_dataset(path) as back:
        np.testing.assert_array_equal(back["time"].values, TIMES)
        np.testing.assert_allclose(back["uo"].values, uo.astype(np.float32))  # NaN again
        np.testing.assert_array_equal(back["latitude"].values, LAT)
    with pytest.raises(ValueError, match="shape"):
        write_cmems_netcdf(path, TIMES, DEPTH, LAT, LON, uo[:1], vo, title="t", source="s")
    with pytest.raises(ValueError, match="increasing"):
        write_cmems_netcdf(path, TIMES[::-1], DEPTH, LAT, LON, uo, vo, title="t", source="s")
