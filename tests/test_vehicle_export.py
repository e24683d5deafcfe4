"""Vehicle files: waypoint thinning, GeoJSON, QGroundControl plans, MOOS-IvP behaviours.

Paths are built by hand (no planner): a 10 km lawnmower at a real origin off Victoria, BC
(48.3° N, 123.2° W, sea surface at z = 200 m) and a helix. Distances to thinned polylines
are computed here independently of the module.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pyproj
import pytest

from auvfleet.io.geojson_export import plan_geojson, write_geojson
from auvfleet.io.moos_export import (
    MOOS_INDEX_VAR,
    moos_behaviour,
    moos_local,
    moos_to_geodetic,
    read_moos_depths,
    read_moos_waypoints,
)
from auvfleet.io.qgc_export import qgc_plan, read_qgc_plan
from auvfleet.io.vehicle_export import write_vehicle_files
from auvfleet.io.waypoints import thin_waypoints
from auvfleet.scenario.geo import GeoFrame

Z_SURFACE = 200.0
FRAME = GeoFrame(48.3, -123.2, Z_SURFACE)
#: Lawnmower: legs along x [m], the step north between legs [m], number of legs.
LEG, STEP, LEGS = 1800.0, 250.0, 5
SPACING = 2.0  # [m] between samples


def lawnmower(depth0: float = 30.0, depth1: float = 30.0) -> tuple[np.ndarray, np.ndarray]:
    """A 10 km lawnmower sampled every 2 m, depth linear in distance run; and its corners.

    Returns the samples (S, 3) and the corner vertices (10, 3) (start, 8 turns, end).
    """
    corners = [(0.0, 0.0)]
    for k in range(LEGS):
        x_end = LEG if k % 2 == 0 else 0.0
        corners.append((x_end, k * STEP))  # end of leg k
        if k < LEGS - 1:
            corners.append((x_end, (k + 1) * STEP))  # the step north to leg k + 1
    xy = np.array(corners)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    total = arc[-1]
    assert total == pytest.approx(10_000.0)
    s = np.linspace(0.0, total, round(total / SPACING) + 1)
    slope = (depth1 - depth0) / total
    samples = np.column_stack(
        [np.interp(s, arc, xy[:, 0]), np.interp(s, arc, xy[:, 1]), Z_SURFACE - depth0 - slope * s]
    )
    vertices = np.column_stack([xy, Z_SURFACE - depth0 - slope * arc])
    return samples, vertices


def helix(turns: float = 5.0, radius: float = 50.0, pitch: float = 20.0, n: int = 2000):
    """A descending helix (n, 3) around (500, 500), starting 20 m deep."""
    a = np.linspace(0.0, 2.0 * np.pi * turns, n)
    return np.stack(
        [
            500.0 + radius * np.cos(a),
            500.0 + radius * np.sin(a),
            Z_SURFACE - 20.0 - pitch * a / (2.0 * np.pi),
        ],
        axis=1,
    )


def dist_to_polyline(q: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance [m] of each point of q (N, 3) to the polyline poly (K, 3), brute force."""
    if len(poly) == 1:
        return np.linalg.norm(q - poly[0], axis=1)
    a, b = poly[:-1], poly[1:]  # (K-1, 3)
    ab = b - a
    ap = q[:, None, :] - a[None, :, :]  # (N, K-1, 3)
    den = np.sum(ab * ab, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(den > 0, np.sum(ap * ab[None], axis=2) / den, 0.0)
    t = np.clip(t, 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    return np.min(np.linalg.norm(q[:, None, :] - nearest, axis=2), axis=1)


# --------------------------------------------------------------------------- thinning


@pytest.mark.parametrize("tolerance", [0.25, 1.0, 5.0])
def test_thinning_keeps_every_sample_within_tolerance(tolerance):
    for path in (helix(), lawnmower(20.0, 60.0)[0]):
        idx = thin_waypoints(path, tolerance)
        assert idx[0] == 0 and idx[-1] == len(path) - 1
        assert np.all(np.diff(idx) > 0)
        d = dist_to_polyline(path, path[idx])
        assert d.max() <= tolerance + 1e-9
        # It does thin: a 5-turn helix at 0.25 m needs far fewer than its 2000 samples.
        assert len(idx) < len(path) / 4


def test_thinning_tolerance_is_used_not_just_met():
    """A looser tolerance keeps fewer points, and the worst sample uses most of it."""
    path = helix()
    counts = [len(thin_waypoints(path, tol)) for tol in (0.1, 1.0, 10.0)]
    assert counts[0] > counts[1] > counts[2]
    idx = thin_waypoints(path, 1.0)
    assert dist_to_polyline(path, path[idx]).max() > 0.5


def test_thinning_drops_straight_stretches_to_the_corners():
    path, corners = lawnmower(20.0, 60.0)
    idx = thin_waypoints(path, 1.0)
    assert len(corners) == 10
    np.testing.assert_allclose(path[idx], corners, atol=1e-9)
    straight = np.linspace([0.0, 0.0, 150.0], [3000.0, 1000.0, 120.0], 1500)
    assert thin_waypoints(straight, 0.01).tolist() == [0, 1499]


def test_thinning_small_and_degenerate_paths():
    p = np.array([[1.0, 2.0, 3.0]])
    assert thin_waypoints(p).tolist() == [0]
    assert thin_waypoints(np.vstack([p, p + 5.0])).tolist() == [0, 1]
    assert thin_waypoints(np.repeat(p, 7, axis=0)).tolist() == [0, 6]
    # Out and back: the chord between coincident ends has length 0; the turn is kept.
    out_back = np.array([[0, 0, 0], [50, 0, 0], [100, 0, 0], [50, 0, 0], [0, 0, 0.0]])
    assert thin_waypoints(out_back, 1.0).tolist() == [0, 2, 4]
    # Overshoot and come back: B lies on the line A-C but 50 m past the segment's end.
    overshoot = np.array([[0, 0, 0], [100, 0, 0], [50, 0, 0.0]])
    assert thin_waypoints(overshoot, 1.0).tolist() == [0, 1, 2]
    # Repeated samples (an AUV parked at its goal) collapse.
    parked = np.vstack([np.linspace([0, 0, 0], [100, 0, 0], 51), np.repeat([[100, 0, 0]], 20, 0)])
    assert thin_waypoints(parked, 0.5).tolist() == [0, len(parked) - 1]


def test_thinning_splits_exactly_past_the_tolerance():
    bump = lambda h: np.array([[0, 0, 0], [50, h, 0], [100, 0, 0.0]])  # noqa: E731
    assert thin_waypoints(bump(0.99), 1.0).tolist() == [0, 2]
    assert thin_waypoints(bump(1.01), 1.0).tolist() == [0, 1, 2]
    # A zigzag of 2 m amplitude at 1 m tolerance keeps every vertex.
    zig = np.column_stack([np.arange(20) * 10.0, 2.0 * (np.arange(20) % 2), np.zeros(20)])
    assert len(thin_waypoints(zig, 1.0)) == 20


def test_thinning_rejects_bad_input():
    with pytest.raises(ValueError):
        thin_waypoints(np.zeros((4, 2)))
    with pytest.raises(ValueError):
        thin_waypoints(np.array([[0, 0, 0], [np.nan, 0, 0]]))
    with pytest.raises(ValueError):
        thin_waypoints(np.zeros((3, 3)), -1.0)


# --------------------------------------------------------------------------- GeoJSON


def _fleet():
    mower, _ = lawnmower(20.0, 60.0)
    return ["auv-1", "auv-2"], [mower, helix()]


def test_geojson_structure_order_and_properties(tmp_path):
    names, paths = _fleet()
    doc = plan_geojson(
        names,
        paths,
        FRAME,
        properties=[{"arrival_time": np.float64(5123.25), "color": "red"}, {"arrival_time": None}],
    )
    path = tmp_path / "plan.geojson"
    write_geojson(path, doc)
    loaded = json.loads(path.read_text(encoding="utf-8"))
    assert loaded["type"] == "FeatureCollection"
    assert len(loaded["features"]) == 2
    for feature, name, p in zip(loaded["features"], names, paths, strict=True):
        assert feature["type"] == "Feature"
        assert feature["geometry"]["type"] == "LineString"
        coords = np.array(feature["geometry"]["coordinates"])
        assert coords.shape == (len(p), 3)  # every sample: not thinned
        geo = FRAME.points_geodetic(p)  # lat, lon, depth
        np.testing.assert_allclose(coords[:, 0], geo[:, 1], atol=1e-8)  # longitude first
        np.testing.assert_allclose(coords[:, 1], geo[:, 0], atol=1e-8)
        np.testing.assert_allclose(coords[:, 2], -geo[:, 2], atol=1e-3)  # altitude = -depth
        assert np.all(coords[:, 2] < 0.0)  # below the sea surface
        assert np.all(np.abs(coords[:, 0]) <= 180.0)
        props = feature["properties"]
        assert props["auv"] == name
        assert props["length_m"] == pytest.approx(
            np.linalg.norm(np.diff(p, axis=0), axis=1).sum(), abs=1e-3
        )
    first, second = (f["properties"] for f in loaded["features"])
    # The lawnmower's 3-D length: 10 km run while descending 40 m.
    assert first["length_m"] == pytest.approx(math.hypot(10_000.0, 40.0), abs=1e-3)
    assert first["arrival_time"] == 5123.25 and first["color"] == "red"
    assert second["arrival_time"] is None


def test_geojson_round_trip_geodetic_to_geodetic(tmp_path):
    # Waypoints given geodetically, 10 km across; the path is their ENU image.
    geo_in = np.array(
        [
            [48.30, -123.20, 10.0],
            [48.34, -123.15, 35.5],
            [48.38, -123.08, 80.25],
            [48.31, -123.1, 5],
        ]
    )
    path = FRAME.points_local(geo_in)
    target = tmp_path / "plan.geojson"
    write_geojson(target, plan_geojson(["a"], [path], FRAME))
    coords = np.array(json.loads(target.read_text())["features"][0]["geometry"]["coordinates"])
    back = FRAME.points_local(np.column_stack([coords[:, 1], coords[:, 0], -coords[:, 2]]))
    assert np.max(np.linalg.norm(back - path, axis=1)) < 0.01
    np.testing.assert_allclose(coords[:, [1, 0]], geo_in[:, :2], atol=1e-7)


def test_geojson_longitudes_wrap_at_the_antimeridian():
    frame = GeoFrame(-16.5, 179.98, 0.0)  # off Fiji
    path = np.column_stack([np.linspace(0.0, 8000.0, 50), np.zeros(50), np.full(50, -12.0)])
    coords = np.array(
        plan_geojson(["fiji"], [path], frame)["features"][0]["geometry"]["coordinates"]
    )
    assert np.all((coords[:, 0] >= -180.0) & (coords[:, 0] <= 180.0))
    assert coords[0, 0] > 179.0 and coords[-1, 0] < -179.0
    back = frame.points_local(np.column_stack([coords[:, 1], coords[:, 0], -coords[:, 2]]))
    assert np.max(np.linalg.norm(back - path, axis=1)) < 0.01


def test_geojson_single_sample_and_strict_json(tmp_path):
    doc = plan_geojson(["p"], [np.array([[10.0, 20.0, 190.0]])], FRAME)
    coords = doc["features"][0]["geometry"]["coordinates"]
    assert len(coords) == 2 and coords[0] == coords[1] and coords[0][2] == -10.0
    assert doc["features"][0]["properties"]["length_m"] == 0.0
    nan_doc = plan_geojson(["p"], [helix(n=5)], FRAME, properties=[{"arrival_time": math.nan}])
    assert nan_doc["features"][0]["properties"]["arrival_time"] is None
    with pytest.raises(ValueError):
        write_geojson(tmp_path / "bad.geojson", {"type": "FeatureCollection", "x": math.nan})
    with pytest.raises(ValueError):
        plan_geojson(["a", "b"], [helix()], FRAME)


# --------------------------------------------------------------------------- QGroundControl


def test_qgc_plan_structure():
    path, _ = lawnmower(20.0, 60.0)
    waypoints = path[thin_waypoints(path)]
    plan = qgc_plan(waypoints, FRAME, speed=1.75)
    assert plan["fileType"] == "Plan" and plan["version"] == 1
    assert plan["groundStation"] == "QGroundControl"
    assert plan["geoFence"] == {"circles": [], "polygons": [], "version": 2}
    assert plan["rallyPoints"] == {"points": [], "version": 2}
    mission = plan["mission"]
    assert mission["version"] == 2
    assert (mission["firmwareType"], mission["vehicleType"]) == (3, 12)
    assert mission["cruiseSpeed"] == mission["hoverSpeed"] == 1.75
    items = mission["items"]
    assert [it["doJumpId"] for it in items] == list(range(1, len(waypoints) + 2))
    assert all(it["type"] == "SimpleItem" and it["autoContinue"] is True for it in items)
    assert items[0]["command"] == 178 and items[0]["params"] == [1, 1.75, -1, 0, 0, 0, 0]
    wpts = items[1:]
    geo = FRAME.points_geodetic(waypoints)
    assert [it["command"] for it in wpts] == [16] * len(waypoints)
    assert [it["frame"] for it in wpts] == [3] * len(waypoints)
    params = np.array([it["params"][4:7] for it in wpts], dtype=float)
    np.testing.assert_allclose(params[:, 0], geo[:, 0], atol=1e-8)
    np.testing.assert_allclose(params[:, 1], geo[:, 1], atol=1e-8)
    np.testing.assert_allclose(params[:, 2], -geo[:, 2], atol=1e-3)
    assert all(it["params"][:4] == [0, 0, 0, None] for it in wpts)
    assert all(it["Altitude"] == it["params"][6] < 0 for it in wpts)
    assert all(it["AltitudeMode"] == 1 and it["AMSLAltAboveTerrain"] is None for it in wpts)
    home = mission["plannedHomePosition"]
    assert home[:2] == pytest.approx(geo[0, :2], abs=1e-8) and home[2] == 0.0
    json.dumps(plan, allow_nan=False)  # strict JSON


def test_qgc_plan_options_and_surface():
    pts = np.array([[0.0, 0.0, Z_SURFACE], [100.0, 0.0, Z_SURFACE - 5.0]])
    plan = qgc_plan(pts, FRAME, speed=1.0, change_speed=False)
    items = plan["mission"]["items"]
    assert [it["command"] for it in items] == [16, 16]
    assert [it["doJumpId"] for it in items] == [1, 2]
    # At the surface: 1 cm down, since ArduSub reads altitude 0 as "keep the depth".
    assert items[0]["params"][6] == -0.01 and items[1]["params"][6] == -5.0
    with pytest.raises(ValueError, match="above the sea surface"):
        qgc_plan(pts + np.array([0.0, 0.0, 1.0]), FRAME, speed=1.0)
    with pytest.raises(ValueError):
        qgc_plan(pts, FRAME, speed=0.0)


def test_qgc_round_trip_through_files(tmp_path):
    names, paths = _fleet()
    write_vehicle_files(tmp_path, names, paths, [1.5, 2.0], FRAME, z_surface=Z_SURFACE)
    for name, path, speed in zip(names, paths, [1.5, 2.0], strict=True):
        plan_file = tmp_path / "vehicles" / f"{name}.plan"
        assert json.loads(plan_file.read_text())["mission"]["cruiseSpeed"] == speed
        back = FRAME.points_local(read_qgc_plan(plan_file))
        waypoints = path[thin_waypoints(path, 1.0)]
        assert back.shape == waypoints.shape
        assert np.max(np.linalg.norm(back - waypoints, axis=1)) < 0.01
        assert dist_to_polyline(path, back).max() <= 1.0 + 0.01


# --------------------------------------------------------------------------- MOOS-IvP


def _origin(text: str, key: str) -> float:
    match = re.search(rf"^//\s*{key}\s*=\s*(\S+)\s*$", text, re.MULTILINE)
    assert match, f"no {key} line"
    return float(match.group(1))


def _waypoint_param(text: str, key: str) -> str:
    block = re.search(r"Behavior\s*=\s*BHV_Waypoint\s*\{(.*?)\}", text, re.DOTALL).group(1)
    return re.search(rf"^\s*{key}\s*=\s*(.+?)\s*$", block, re.MULTILINE).group(1)


def test_moos_behaviour_round_trip():
    path, _ = lawnmower(20.0, 60.0)
    waypoints = path[thin_waypoints(path)]
    text = moos_behaviour("auv-1", waypoints, speed=1.25, frame=FRAME, z_surface=Z_SURFACE)
    assert _origin(text, "LatOrigin") == FRAME.lat0
    assert _origin(text, "LongOrigin") == FRAME.lon0
    # The comment block is comments only, before the first initialize line.
    head = text[: text.index("initialize")]
    assert all(line.startswith("//") for line in head.splitlines() if line)
    assert re.search(r"^initialize\s+DEPLOY\s*=\s*false$", text, re.MULTILINE)
    assert re.search(r"^initialize\s+RETURN\s*=\s*false$", text, re.MULTILINE)
    assert float(_waypoint_param(text, "speed")) == 1.25
    assert _waypoint_param(text, "name") == "waypt_auv-1"
    assert _waypoint_param(text, "wpt_index_var") == MOOS_INDEX_VAR
    assert "DEPLOY = true" in _waypoint_param(text, "condition")
    # The real round trip: MOOS x,y -> lat/lon (MOOS's geodesy) -> our local x,y.
    lat, lon = moos_to_geodetic(read_moos_waypoints(text), FRAME)
    back = np.column_stack(FRAME.to_local(lat, lon))
    assert np.max(np.linalg.norm(back - waypoints[:, :2], axis=1)) < 0.01
    assert "MOOS's UTM-based local grid" in text and "zone (10N)" in text
    depths = read_moos_depths(text)
    np.testing.assert_allclose(depths, Z_SURFACE - waypoints[:, 2], atol=0.005)
    # Depth varies per corner here: one depth behaviour per waypoint.
    assert text.count("BHV_ConstantDepth") == len(waypoints) == 10
    assert f"condition = {MOOS_INDEX_VAR} = 9" in text


def test_moos_constant_depth_shares_one_behaviour():
    path, _ = lawnmower(42.0, 42.0)
    waypoints = path[thin_waypoints(path)]
    text = moos_behaviour("m", waypoints, speed=1.0, frame=FRAME, z_surface=Z_SURFACE)
    assert text.count("Behavior = BHV_ConstantDepth") == 1
    assert f"{MOOS_INDEX_VAR} >= 0" in text and f"{MOOS_INDEX_VAR} <= 9" in text
    assert read_moos_depths(text) == [42.0] * 10


def test_moos_without_frame_and_checks():
    pts = np.array([[1.234, -5.678, 170.0], [100.0, 50.0, 160.0]])
    text = moos_behaviour("x y", pts, speed=2.0, frame=None, z_surface=Z_SURFACE)
    assert not re.search(r"(LatOrigin|LongOrigin)\s*=", text)
    assert "local metres" in text
    # Local x,y kept exactly (2 decimals), no UTM grid.
    np.testing.assert_array_equal(read_moos_waypoints(text), [[1.23, -5.68], [100.0, 50.0]])
    assert "UTM" not in text
    assert read_moos_depths(text) == [30.0, 40.0]
    assert "name           = waypt_x_y" in text
    with pytest.raises(ValueError, match="differs"):
        moos_behaviour("a", pts, speed=1.0, frame=FRAME, z_surface=150.0)
    with pytest.raises(ValueError, match="above the sea surface"):
        moos_behaviour("a", pts + np.array([0.0, 0.0, 40.0]), speed=1.0, z_surface=Z_SURFACE)


def _utm_reference(lat0, lon0, epsg, points_latlon):
    """E - E0, N - N0 of (lat, lon) rows in ``epsg``, computed here with pyproj."""
    t = pyproj.Transformer.from_crs("EPSG:4326", epsg, always_xy=True)
    e0, n0 = t.transform(lon0, lat0)
    e, n = t.transform(points_latlon[:, 1], points_latlon[:, 0])
    return np.column_stack([np.asarray(e) - e0, np.asarray(n) - n0])


def test_moos_local_is_utm_minus_origin_not_enu():
    pts = np.array([[0.0, 0.0, 190.0], [10_000.0, 0.0, 190.0], [3000.0, -7000.0, 150.0]])
    xy = moos_local(pts, FRAME)
    assert xy.shape == (3, 2)
    np.testing.assert_allclose(xy[0], [0.0, 0.0], atol=1e-6)
    geo = FRAME.points_geodetic(pts)
    # 123.2 W is in zone 10 (126-120 W), north.
    np.testing.assert_allclose(xy, _utm_reference(48.3, -123.2, "EPSG:32610", geo), atol=1e-6)
    # 10 km east at 48.3 N: the UTM grid is rotated ~0.15 deg from ENU (about 26 m here).
    off = np.linalg.norm(xy[1] - pts[1, :2])
    assert off > 1.0
    assert 20.0 < off < 35.0
    # (K, 2) input gives the same, and moos_to_geodetic inverts it.
    np.testing.assert_array_equal(moos_local(pts[:, :2], FRAME), xy)
    lat, lon = moos_to_geodetic(xy, FRAME)
    np.testing.assert_allclose(lat, geo[:, 0], atol=1e-10)
    np.testing.assert_allclose(lon, geo[:, 1], atol=1e-10)
    with pytest.raises(ValueError):
        moos_local(np.zeros((2, 4)), FRAME)
    with pytest.raises(ValueError):
        moos_to_geodetic(np.zeros((2, 3)), FRAME)


@pytest.mark.parametrize(
    ("lat0", "lon0", "epsg"),
    [
        (-33.9, 151.2, "EPSG:32756"),  # south of the equator: 327xx
        (60.0, 5.0, "EPSG:32632"),  # Norway: zone 32, not 31
        (78.0, 7.0, "EPSG:32631"),  # Svalbard: zone 31, not 32
        (48.3, 236.8, "EPSG:32610"),  # origin longitude given in 0-360
        (10.0, -120.0, "EPSG:32611"),  # on a zone edge: the zone east of it
    ],
)
def test_moos_zone_follows_moos_rule(lat0, lon0, epsg):
    frame = GeoFrame(lat0, lon0, Z_SURFACE)
    pts = np.array([[0.0, 0.0, 190.0], [-8000.0, 6000.0, 180.0], [9000.0, 9000.0, 170.0]])
    xy = moos_local(pts, frame)
    geo = frame.points_geodetic(pts)
    lon_origin = (lon0 + 180.0) % 360.0 - 180.0
    np.testing.assert_allclose(xy, _utm_reference(lat0, lon_origin, epsg, geo), atol=1e-6)
    text = moos_behaviour("z", pts, speed=1.0, frame=frame, z_surface=Z_SURFACE)
    lat, lon = moos_to_geodetic(read_moos_waypoints(text), frame)
    back = np.column_stack(frame.to_local(lat, lon))
    assert np.max(np.linalg.norm(back - pts[:, :2], axis=1)) < 0.01


# --------------------------------------------------------------------------- all files


def test_write_vehicle_files_without_frame_writes_only_bhv(tmp_path):
    names, paths = _fleet()
    written = write_vehicle_files(tmp_path, names, paths, 1.5, None, z_surface=Z_SURFACE)
    vdir = tmp_path / "vehicles"
    assert written == [vdir / "auv-1.bhv", vdir / "auv-2.bhv"]
    assert sorted(p.name for p in vdir.iterdir()) == ["auv-1.bhv", "auv-2.bhv"]
    for name, path, file in zip(names, paths, written, strict=True):
        text = file.read_text(encoding="utf-8")
        assert not re.search(r"LatOrigin\s*=", text)
        xy = read_moos_waypoints(text)
        waypoints = path[thin_waypoints(path, 1.0)]
        np.testing.assert_allclose(xy, waypoints[:, :2], atol=0.01)
        assert f"waypt_{name}" in text


def test_write_vehicle_files_with_frame(tmp_path):
    names, paths = _fleet()
    written = write_vehicle_files(
        tmp_path, names, paths, [1.5, 2.0], FRAME, z_surface=Z_SURFACE, tolerance=0.5
    )
    vdir = tmp_path / "vehicles"
    assert [p.name for p in written] == ["auv-1.plan", "auv-1.bhv", "auv-2.plan", "auv-2.bhv"]
    assert sorted(p.name for p in vdir.iterdir()) == sorted(p.name for p in written)
    helix_wp = FRAME.points_local(read_qgc_plan(vdir / "auv-2.plan"))
    assert dist_to_polyline(paths[1], helix_wp).max() <= 0.5 + 0.01
    bhv = (vdir / "auv-2.bhv").read_text()
    assert float(_waypoint_param(bhv, "speed")) == 2.0
    lat, lon = moos_to_geodetic(read_moos_waypoints(bhv), FRAME)
    back = np.column_stack(FRAME.to_local(lat, lon))
    np.testing.assert_allclose(back, helix_wp[:, :2], atol=0.01)
    with pytest.raises(ValueError, match="differs"):
        write_vehicle_files(tmp_path, names, paths, 1.0, FRAME, z_surface=0.0)
    with pytest.raises(ValueError, match="collide"):
        write_vehicle_files(tmp_path, ["a b", "a_b"], paths, 1.0, None, z_surface=Z_SURFACE)


def test_read_qgc_plan_rejects_other_files(tmp_path):
    other = Path(tmp_path) / "x.plan"
    other.write_text(json.dumps({"fileType": "Mission"}))
    with pytest.raises(ValueError, match="not a QGroundControl plan"):
        read_qgc_plan(other)
