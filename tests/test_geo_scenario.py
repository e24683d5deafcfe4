"""Real sea areas end to end (issue 11): a geo scenario from bathymetry and current files
through the CLI to the files a vehicle or a GIS loads, and the built-in ``salish-sea``.

The small scene here is written by the tests: a 2 km × 1.5 km box off 48.3° N, 123.2° W
over 45 m of water with an island in the middle (a GEBCO-layout NetCDF the test makes),
a current in the CMEMS layout, and two AUVs given by latitude, longitude and depth, one
of whose straight lines crosses the island.
"""

from __future__ import annotations

import csv
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from matplotlib import cbook
from scipy.interpolate import RegularGridInterpolator

from auvfleet.environment.build import build_loaded
from auvfleet.io.moos_export import moos_to_geodetic, read_moos_waypoints
from auvfleet.io.qgc_export import read_qgc_plan
from auvfleet.scenario import load_scenario
from auvfleet.scenario.bathymetry import write_gebco_netcdf
from auvfleet.scenario.current_file import write_cmems_netcdf
from auvfleet.scenario.geo import GeoFrame
from auvfleet.scenario.load import builtin_data_dir
from test_cli import auvfleet

ORIGIN = (48.3, -123.2)
SURFACE = 60.0
ISLAND = (1000.0, 750.0, 250.0)  # centre x, y and radius [m]
DEPTH = 45.0
U, V = 0.2, 0.05


def _frame() -> GeoFrame:
    return GeoFrame(*ORIGIN, z_surface=SURFACE)


def write_island_gebco(path: Path) -> None:
    """45 m of water, an island (elevation +10 m) of radius 250 m at ISLAND."""
    frame = _frame()
    lat = np.linspace(48.29, 48.32, 121)
    lon = np.linspace(-123.21, -123.17, 161)
    glat, glon = np.meshgrid(lat, lon, indexing="ij")
    x, y = frame.to_local(glat, glon)
    island = np.hypot(x - ISLAND[0], y - ISLAND[1]) <= ISLAND[2]
    elevation = np.where(island, 10.0, -DEPTH)
    write_gebco_netcdf(path, lat, lon, elevation, title="island", source="tests", history="t")


def write_uniform_cmems(path: Path) -> None:
    lat = np.linspace(48.29, 48.32, 7)
    lon = np.linspace(-123.21, -123.17, 9)
    time = np.datetime64("2024-05-01T00:00:00") + np.arange(3) * np.timedelta64(1, "h")
    depth = np.array([1.0, 30.0])
    shape = (3, 2, lat.size, lon.size)
    write_cmems_netcdf(
        path, time, depth, lat, lon, np.full(shape, U), np.full(shape, V), title="t", source="s"
    )


def geo_scene(tmp_path: Path, *, auvs: str | None = None, extra: str = "") -> Path:
    write_island_gebco(tmp_path / "island.nc")
    write_uniform_cmems(tmp_path / "current.nc")
    frame = _frame()

    def geo(x, y, depth):
        lat, lon = frame.to_geodetic(x, y)
        return f"[{float(lat):.8f}, {float(lon):.8f}, {depth}]"

    if auvs is None:
        auvs = f"""
[[auvs]]
name = "across"
start_geo = {geo(150.0, 750.0, 20.0)}
goal_geo = {geo(1850.0, 750.0, 20.0)}

[[auvs]]
name = "south"
start_geo = {geo(150.0, 250.0, 25.0)}
goal_geo = {geo(1850.0, 300.0, 25.0)}
"""
    text = f"""
name = "island"
seed = 1
density_radius = 30.0

[domain]
x = [0.0, 2000.0]
y = [0.0, 1500.0]
z = [0.0, {SURFACE}]

[geo]
origin = [{ORIGIN[0]}, {ORIGIN[1]}]

[terrain]
resolution = 20.0
file = "island.nc"

[current]
mode = "file"
file = "current.nc"

[safety]
d_safe = 10.0
d_com = 5000.0

[planner]
particles = 40
iterations = 30
samples = 120

[planner.penalty]
soft = 0.0

[mission]
dt = 1.0
segment_spacing = 60.0
goal_tolerance = 5.0
replan_deviation = 40.0
{extra}
{auvs}
"""
    path = tmp_path / "island.toml"
    path.write_text(text, "utf-8")
    return path


# --- loading ------------------------------------------------------------------------------


def test_geo_scenario_loads_terrain_current_and_geo_points(tmp_path):
    loaded = load_scenario(geo_scene(tmp_path))
    s = loaded.scenario
    env = build_loaded(loaded)
    frame = loaded.frame
    # The geo points are the local ones: depth below the surface, lat/lon on WGS84.
    start = np.array(s.auvs[0].start)
    assert start[2] == pytest.approx(SURFACE - 20.0)
    np.testing.assert_allclose(start[:2], [150.0, 750.0], atol=2e-3)  # 8 decimals of a degree
    # Seabed 45 m down in open water; the island is land, seabed at the surface.
    assert env.terrain.height(np.array([300.0, 300.0, 0.0])) == pytest.approx(SURFACE - DEPTH)
    assert env.terrain.height(np.array([*ISLAND[:2], 0.0])) == pytest.approx(SURFACE)
    # The current read from the file, in every layer and at any time.
    c = env.current(np.array([[500.0, 500.0, 30.0], [1500.0, 200.0, 55.0]]), 3000.0)
    np.testing.assert_allclose(c[:, :2], [[U, V], [U, V]], atol=1e-6)
    assert frame.lat0 == ORIGIN[0] and frame.z_surface == SURFACE


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("[geo]\norigin = [48.3, -123.2]", "[geo]\norigin = [95.0, -123.2]"), "geo: "),
        (
            ("[geo]\norigin = [48.3, -123.2]\n", ""),
            "auvs[0].start_geo: needs a [geo] section",
        ),
        (("start_geo = [48.30", "start_geo = [48.20"), "auvs[0].start_geo: "),
        (
            (
                'terrain]\nresolution = 20.0\nfile = "island.nc"',
                'terrain]\nresolution = 20.0\nfile = "nowhere.nc"',
            ),
            "terrain.file: no such file",
        ),
        (('file = "current.nc"', 'file = "island.nc"'), "current.file: "),
    ],
)
def test_bad_geo_input_is_exit_2_with_its_field(tmp_path, change, message, cli):
    path = geo_scene(tmp_path)
    text = path.read_text("utf-8")
    old, new = change
    assert old in text
    path.write_text(text.replace(old, new, 1), "utf-8")
    res = cli("scenario", "validate", str(path))
    assert res.returncode == 2, res.stdout
    assert "Traceback" not in res.stderr
    assert any(line.startswith(message) for line in res.stderr.splitlines()), res.stderr


def test_a_start_on_land_or_outside_the_domain_names_its_field(tmp_path, cli):
    frame = _frame()
    lat, lon = frame.to_geodetic(*ISLAND[:2])
    far_lat, far_lon = frame.to_geodetic(2500.0, 100.0)
    auvs = f"""
[[auvs]]
name = "ashore"
start_geo = [{float(lat):.8f}, {float(lon):.8f}, 5.0]
goal = [1800.0, 300.0, 30.0]

[[auvs]]
name = "away"
start = [100.0, 100.0, 30.0]
goal_geo = [{float(far_lat):.8f}, {float(far_lon):.8f}, 10.0]
"""
    res = cli("scenario", "validate", str(geo_scene(tmp_path, auvs=auvs)))
    assert res.returncode == 2
    lines = res.stderr.splitlines()
    assert any(line.startswith("auvs[0].start_geo: on land") for line in lines), lines
    assert any(
        line.startswith("auvs[1].goal_geo:") and "outside the domain in x" in line for line in lines
    ), lines


def test_a_bathymetry_file_that_does_not_cover_the_domain_is_exit_2(tmp_path, cli):
    path = geo_scene(tmp_path)
    text = path.read_text("utf-8").replace("x = [0.0, 2000.0]", "x = [0.0, 9000.0]")
    path.write_text(text, "utf-8")
    res = cli("plan", str(path), "--out", str(tmp_path / "out"))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.startswith("terrain.file: ") and "does not cover the domain" in res.stderr
    assert not (tmp_path / "out" / "plan.json").exists()


# --- outputs ------------------------------------------------------------------------------


def _csv(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_plan_of_a_geo_scenario_writes_geo_columns_geojson_and_vehicle_files(tmp_path, cli):
    out = tmp_path / "out"
    res = cli("plan", str(geo_scene(tmp_path)), "--seed", "1", "--out", str(out), "--no-figures")
    assert res.returncode == 0, res.stderr
    plan = json.loads((out / "plan.json").read_text("utf-8"))
    assert plan["feasible"] and plan["geo"] == {"origin": list(ORIGIN), "z_surface": SURFACE}
    frame = _frame()
    # The straight line of 'across' crosses the island; the plan goes round it.
    across = np.array(plan["paths"][0]["points"])
    assert np.min(np.hypot(across[:, 0] - ISLAND[0], across[:, 1] - ISLAND[1])) > ISLAND[2]

    # paths.csv: lat, lon, depth columns that map back onto x, y, z.
    rows = _csv(out / "paths.csv")
    assert list(rows[0]) == ["auv", "index", "t", "x", "y", "z", "lat", "lon", "depth"]
    local = np.array([[float(r[k]) for k in "xyz"] for r in rows])
    geo = np.array([[float(r[k]) for k in ("lat", "lon", "depth")] for r in rows])
    np.testing.assert_allclose(frame.points_local(geo), local, atol=0.01)

    # plan.geojson: RFC 7946 [lon, lat, altitude] with altitude = −depth, back within 1 cm.
    gj = json.loads((out / "plan.geojson").read_text("utf-8"))
    assert gj["type"] == "FeatureCollection" and len(gj["features"]) == 2
    for feature, path in zip(gj["features"], plan["paths"], strict=True):
        assert feature["type"] == "Feature" and feature["geometry"]["type"] == "LineString"
        assert feature["properties"]["auv"] == path["auv"]
        lon, lat, alt = np.array(feature["geometry"]["coordinates"]).T
        assert np.all(np.abs(lon - ORIGIN[1]) < 0.05) and np.all(np.abs(lat - ORIGIN[0]) < 0.05)
        back = frame.points_local(np.column_stack([lat, lon, -alt]))
        np.testing.assert_allclose(back, np.array(path["points"]), atol=0.01)

    # QGroundControl and MOOS files, their waypoints on the path (within 1 m + 1 cm).
    for path in plan["paths"]:
        points = np.array(path["points"])
        qgc = json.loads((out / "vehicles" / f"{path['auv']}.plan").read_text("utf-8"))
        assert qgc["fileType"] == "Plan" and qgc["mission"]["vehicleType"] == 12
        wp = frame.points_local(read_qgc_plan(out / "vehicles" / f"{path['auv']}.plan"))
        np.testing.assert_allclose(wp[0], points[0], atol=0.01)
        np.testing.assert_allclose(wp[-1], points[-1], atol=0.01)
        assert _max_distance_to_polyline(points, wp) <= 1.01
        text = (out / "vehicles" / f"{path['auv']}.bhv").read_text("utf-8")
        assert f"LatOrigin  = {ORIGIN[0]}" in text.replace("LatOrigin =", "LatOrigin  =")
        lat, lon = moos_to_geodetic(read_moos_waypoints(text), frame)
        xy = np.column_stack(frame.to_local(lat, lon))
        np.testing.assert_allclose(xy, wp[:, :2], atol=0.01)


def _max_distance_to_polyline(points: np.ndarray, line: np.ndarray) -> float:
    a, b = line[:-1], line[1:]
    ab = b - a
    t = np.einsum("nij,ij->ni", points[:, None] - a[None], ab) / np.maximum(
        np.einsum("ij,ij->i", ab, ab), 1e-12
    )
    q = a[None] + np.clip(t, 0.0, 1.0)[..., None] * ab[None]
    return float(np.linalg.norm(points[:, None] - q, axis=-1).min(axis=1).max())


def test_a_scenario_without_geo_writes_only_moos_files_and_says_why(
    tmp_path, small_scenario_text, cli
):
    scen = tmp_path / "small.toml"
    scen.write_text(small_scenario_text, "utf-8")
    out = tmp_path / "out"
    res = cli(
        "plan", str(scen), "--seed", "0", "--out", str(out), "--no-figures",
        "--particles", "20", "--iterations", "10",
    )  # fmt: skip
    assert res.returncode in (0, 3), res.stderr
    assert "plan.geojson, mission.geojson and vehicles/*.plan skipped" in res.stderr
    assert not (out / "plan.geojson").exists()
    rows = _csv(out / "paths.csv")
    assert list(rows[0]) == ["auv", "index", "t", "x", "y", "z"]
    if res.returncode == 0:
        text = (out / "vehicles" / "a.bhv").read_text("utf-8")
        assert "LatOrigin" not in text.replace("LatOrigin / LongOrigin", "")
        assert sorted(p.suffix for p in (out / "vehicles").iterdir()) == [".bhv", ".bhv"]


def test_export_of_a_folder_without_plan_is_exit_2(tmp_path, cli):
    res = cli("export", str(tmp_path))
    assert res.returncode == 2 and "no plan.json or result.json" in res.stderr
    (tmp_path / "plan.json").write_text("{not json", "utf-8")
    res = cli("export", str(tmp_path))
    assert res.returncode == 2 and res.stderr.startswith(str(tmp_path / "plan.json"))


@pytest.mark.slow
def test_run_of_a_geo_scenario_and_export_write_the_same_mission_files(tmp_path):
    out = tmp_path / "run"
    res = auvfleet(
        "run", str(geo_scene(tmp_path)), "--seed", "1", "--out", str(out), "--no-figures"
    )
    assert res.returncode == 0, res.stderr
    names = ("plan.geojson", "mission.geojson", "vehicles/across.plan", "vehicles/across.bhv")
    for name in names:
        assert (out / name).is_file(), name
    rows = _csv(out / "trajectories.csv")
    assert list(rows[0])[-4:] == ["heading_deg", "lat", "lon", "depth"]
    frame = _frame()
    local = np.array([[float(r[k]) for k in "xyz"] for r in rows])
    geo = np.array([[float(r[k]) for k in ("lat", "lon", "depth")] for r in rows])
    np.testing.assert_allclose(frame.points_local(geo), local, atol=0.01)
    mission = json.loads((out / "mission.geojson").read_text("utf-8"))
    flown = [f["properties"]["auv"] for f in mission["features"]]
    assert flown == ["across", "south"]
    assert all(f["properties"]["reached"] for f in mission["features"])
    # The same files again from the folder alone.
    again = tmp_path / "again"
    res = auvfleet("export", str(out), "--out", str(again))
    assert res.returncode == 0, res.stderr
    for name in (*names, "vehicles/south.plan", "vehicles/south.bhv"):
        assert (again / name).read_bytes() == (out / name).read_bytes(), name


# --- the built-in salish-sea --------------------------------------------------------------


def _build_module():
    spec = importlib.util.spec_from_file_location(
        "build_salish_sea", Path(__file__).parents[1] / "tools" / "build_salish_sea.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_salish_sea_ships_the_files_its_builder_makes(tmp_path):
    built = _build_module().build(tmp_path)
    for path in built:
        shipped = builtin_data_dir() / path.name
        with xr.open_dataset(shipped) as a, xr.open_dataset(path) as b:
            assert set(a.data_vars) == set(b.data_vars)
            for name in a.variables:
                np.testing.assert_array_equal(a[name].values, b[name].values)


def test_salish_sea_is_the_real_bathymetry_at_its_real_scale():
    loaded = load_scenario("salish-sea")
    s = loaded.scenario
    frame = loaded.frame
    assert len(s.auvs) >= 4 and s.domain.x[1] - s.domain.x[0] >= 10_000.0
    # Heights equal the sample data (matplotlib's topobathy.npz) interpolated at each
    # node's latitude and longitude, independently of the reader: z = surface + elevation,
    # land at the surface.
    data = cbook.get_sample_data("topobathy.npz")
    lat = np.asarray(data["latitude"], np.float64)
    lon = np.asarray(data["longitude"], np.float64) - 360.0
    topo = RegularGridInterpolator((lat, lon), np.asarray(data["topo"], np.float64))
    env = build_loaded(loaded)
    rng = np.random.default_rng(0)
    iy = rng.integers(0, env.terrain.y.size, 200)
    ix = rng.integers(0, env.terrain.x.size, 200)
    glat, glon = frame.to_geodetic(env.terrain.x[ix], env.terrain.y[iy])
    e = topo(np.column_stack([glat, glon]))
    expected = np.where(e >= 0.0, s.domain.z[1], np.maximum(s.domain.z[1] + e, s.domain.z[0]))
    np.testing.assert_allclose(loaded.terrain_heights[iy, ix], expected, atol=1e-3)
    assert (e >= 0).any() and (e < -100).any()  # land and deep water both in the box
    # At least two straight start–goal lines cross land.
    crossing = 0
    for a in s.auvs:
        f = np.linspace(0.0, 1.0, 2000)[:, None]
        line = np.array(a.start) + f * (np.array(a.goal) - np.array(a.start))
        crossing += bool((env.terrain.height(line) >= s.domain.z[1]).any())
    assert crossing >= 2
    # The current comes from the CMEMS-layout file: layers at the file's depths.
    with xr.open_dataset(builtin_data_dir() / "salish-sea-cmems.nc") as ds:
        assert {"uo", "vo"} <= set(ds.data_vars) and ds["uo"].attrs["units"] == "m s-1"
        depths = ds["depth"].values
    np.testing.assert_allclose(
        np.sort(s.domain.z[1] - depths), env.current_field.layers_z, atol=1e-9
    )


@pytest.mark.slow
def test_run_salish_sea_writes_the_vehicle_and_gis_files(tmp_path):
    out = tmp_path / "d"
    res = auvfleet("run", "salish-sea", "--out", str(out), "--no-figures")
    # The mission's outcome is the next issue's target; the files are this one's.
    assert res.returncode in (0, 3), res.stderr
    assert "Traceback" not in res.stderr
    for name in ("plan.geojson", "mission.geojson"):
        doc = json.loads((out / name).read_text("utf-8"))
        assert doc["type"] == "FeatureCollection" and len(doc["features"]) == 4
    assert len(list((out / "vehicles").glob("*.plan"))) == 4
    assert len(list((out / "vehicles").glob("*.bhv"))) == 4
