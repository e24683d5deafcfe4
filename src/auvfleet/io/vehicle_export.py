"""Vehicle files: a plan's paths as GeoJSON, QGroundControl plans and MOOS-IvP behaviours.

Names and layouts are a public interface (other tools read them): add fields freely,
rename none. Every file is written atomically (:func:`auvfleet.io.atomic.write_text_atomic`).

Waypoints
    A planned path is sampled densely (one point every few metres); a vehicle wants a few
    waypoints. :func:`thin_waypoints` keeps the samples a 3-D Ramer–Douglas–Peucker pass
    needs so that every sample lies within ``tolerance`` metres (default 1 m) of the
    straight legs between the kept ones; the first and last samples are always kept. The
    QGroundControl and MOOS-IvP files carry these waypoints; the GeoJSON carries the full
    sampled path.

GeoJSON (:func:`plan_geojson`, :func:`write_geojson`)
    An RFC 7946 ``FeatureCollection``, one ``Feature`` per AUV with a ``LineString`` of
    ``[longitude, latitude, altitude]`` positions: longitude first, both in degrees on
    WGS84 with 8 decimals (1 mm), longitude in −180..180; altitude = −depth [m, 3
    decimals], negative below the sea surface. The altitude is relative to the local sea
    surface, not to the ellipsoid as RFC 7946 would have it: the scenario knows no geoid.
    A path of a single sample is written as a two-position line on one point (a
    LineString needs two). A line crossing the antimeridian is not cut. ``properties``:
    ``auv`` (name), ``length_m`` (3-D length of the local path [m]), ``arrival_time`` [s]
    or ``null``, then whatever the caller passes per AUV.

QGroundControl plan (:func:`qgc_plan`, :func:`read_qgc_plan`)
    The ``.plan`` JSON format of the QGroundControl developer guide ("Plan File Format"):
    ``fileType "Plan"``, ``version 1``, empty ``geoFence`` and ``rallyPoints`` (both
    version 2) and a version-2 ``mission`` for ArduSub (``firmwareType 3``, MAV_AUTOPILOT_
    ARDUPILOTMEGA; ``vehicleType 12``, MAV_TYPE_SUBMARINE), ``cruiseSpeed`` = ``hoverSpeed``
    = the AUV's speed [m/s] and ``globalPlanAltitudeMode 1`` (relative). The items:

    - first, unless ``change_speed=False``, a ``MAV_CMD_DO_CHANGE_SPEED`` (178, frame 2
      MAV_FRAME_MISSION, params ``[1, speed, -1, 0, 0, 0, 0]``: ground speed, no throttle
      change). QGroundControl's ``cruiseSpeed`` only feeds its time estimates and is not
      sent to the vehicle; without this item ArduSub flies at its ``WPNAV_SPEED``.
    - then one ``MAV_CMD_NAV_WAYPOINT`` (16) per waypoint, frame 3
      (MAV_FRAME_GLOBAL_RELATIVE_ALT), ``params [0, 0, 0, null, lat, lon, -depth]`` (no
      hold, the vehicle's default acceptance radius, pass through, yaw unchanged),
      ``Altitude`` = −depth, ``AltitudeMode 1`` (relative), ``AMSLAltAboveTerrain null``.

    ``doJumpId`` numbers all items from 1. Depth is negative relative altitude, the ArduSub
    convention: its home altitude is the water's surface, and it refuses an item above it
    (altitude > 0), so a waypoint above the surface is an error here. ArduSub reads an
    altitude of exactly 0 as "keep the current depth", so a waypoint less than 1 cm deep
    is written 1 cm deep. ``plannedHomePosition`` is the first waypoint's latitude and
    longitude at altitude 0: the format wants an AMSL altitude there, and home is at the
    sea surface.

MOOS-IvP behaviour file (:func:`moos_behaviour`, :func:`read_moos_waypoints`,
:func:`read_moos_depths`)
    A ``.bhv`` for pHelmIvP: a ``//`` comment block (with the ``LatOrigin`` /
    ``LongOrigin`` lines to paste into the vehicle's ``.moos`` file when the scenario is
    geo-referenced), ``initialize DEPLOY = false`` and ``initialize RETURN = false``, one
    ``BHV_Waypoint`` for the horizontal route and ``BHV_ConstantDepth`` behaviours for the
    depth. Points are x,y metres with 2 decimals (see Coordinates below).

    Depth: IvP has no 3-D waypoint behaviour, and a ``BHV_ConstantDepth`` holds one depth.
    ``BHV_Waypoint`` posts the index of the waypoint it is steering to (0-based) on every
    helm iteration while it runs, to the variable its ``wpt_index_var`` names; its
    ``wptflag`` macros are positions only ($[X], $[Y], $[NX], $[NY]), so no flag is
    needed. The route posts to ``ROUTE_WPT_INDEX`` (:data:`MOOS_INDEX_VAR`) rather than
    the default ``WPT_INDEX``, which any other waypoint behaviour of the vehicle (a return
    route, say) also posts to. Each ``BHV_ConstantDepth`` is active while that index
    selects its leg: ``condition = ROUTE_WPT_INDEX = k`` commands the depth of waypoint k
    on the leg towards it; consecutive legs of one depth share one behaviour
    (``ROUTE_WPT_INDEX >= a`` and ``<= b``), so a survey at constant depth has one. The
    vehicle so changes depth at the start of each leg as fast as its depth controller
    goes, not linearly along the leg: the 3-D tolerance of the thinning holds at the
    waypoints and in x,y, not for the depth between them. The depth behaviours depend on
    ``DEPLOY`` only: after the route ends the index stays at the last waypoint and the
    last depth is held; the route itself stops on ``RETURN = true`` and posts it when it
    completes (``endflag``), as the MOOS-IvP example missions do, for the vehicle's own
    return behaviour. The helm's ``Domain`` must include depth.

    Coordinates: with a geo frame the points are in MOOS's own local grid, not auvfleet's
    tangent plane. Given ``LatOrigin`` / ``LongOrigin`` in the ``.moos`` file, MOOS
    (``CMOOSGeodesy::Initialise`` and ``LatLong2LocalUTM``) takes the UTM zone of the
    origin (Gantz's ``LLtoUTM`` rule: ``int((lon + 180) / 6) + 1`` on the longitude
    wrapped to −180..180, with the Norway exception, zone 32 for 56–64° N, 3–12° E, and
    the Svalbard zones 31/33/35/37 for 72–84° N), south if the origin's latitude is
    negative, and turns every latitude/longitude into x = E − E0, y = N − N0: its
    WGS84 UTM easting/northing in that one zone minus the origin's. :func:`moos_local`
    does the same for local points (each point's latitude/longitude from
    :meth:`GeoFrame.to_geodetic`, then pyproj's UTM, EPSG:326zz north or 327zz south,
    as MOOS builds with PROJ do; the USGS Bulletin 1532 series of MOOS builds without
    PROJ agrees to well under a millimetre within the zone), written with 2 decimals;
    :func:`moos_to_geodetic` is its inverse. The two grids differ by the UTM grid
    convergence (a rotation by about Δλ·sin φ, Δλ the longitude from the zone's central
    meridian) and scale: at 48.3° N a point 10 km from the origin is 26 m apart at
    123.2° W (0.2° from zone 10's central meridian), 260 m at 121° W (2° from it), so
    writing tangent-plane metres would send a vehicle navigating by GPS off the route.
    Without a geo frame the points are the scenario's local metres (x east, y north of
    the domain corner) unchanged, and no origin is written.

All writers take local ENU points (N, 3) [m] (x east, y north, z up; depth =
z_surface − z).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyproj
from numpy.typing import ArrayLike, NDArray
from pyproj.enums import TransformDirection

from auvfleet.io.atomic import write_text_atomic
from auvfleet.io.plan_export import _plain
from auvfleet.scenario.geo import GeoFrame

__all__ = [
    "MOOS_INDEX_VAR",
    "moos_behaviour",
    "moos_local",
    "moos_to_geodetic",
    "plan_geojson",
    "qgc_plan",
    "read_moos_depths",
    "read_moos_waypoints",
    "read_qgc_plan",
    "thin_waypoints",
    "write_geojson",
    "write_vehicle_files",
]

#: MOOS variable the route's BHV_Waypoint posts its current waypoint index to.
MOOS_INDEX_VAR = "ROUTE_WPT_INDEX"

#: Decimals of degrees (1e-8° ≈ 1 mm) and of metres in the JSON files.
DEG_DECIMALS = 8
M_DECIMALS = 3

# MAVLink enum values used by the QGroundControl plan.
MAV_AUTOPILOT_ARDUPILOTMEGA = 3
MAV_TYPE_SUBMARINE = 12
MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_DO_CHANGE_SPEED = 178
MAV_FRAME_MISSION = 2
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
QGC_ALTITUDE_MODE_RELATIVE = 1

# ArduSub reads a relative altitude of 0 (int centimetres) as "keep the current depth".
_QGC_MIN_DEPTH = 0.01  # [m]
# A waypoint higher above the surface than rounding explains is refused by ArduSub.
_SURFACE_SLACK = 0.005  # [m]


# --------------------------------------------------------------------------- thinning


def thin_waypoints(points: ArrayLike, tolerance: float = 1.0) -> NDArray[np.intp]:
    """Indices of the samples a 3-D Ramer–Douglas–Peucker pass keeps.

    Parameters
    ----------
    points : array_like, shape (S, 3)
        The sampled path [m].
    tolerance : float
        Largest distance [m] allowed between a dropped sample and the polyline through
        the kept samples (distance to the leg, a segment, in 3-D). 0 keeps every sample
        off the straight line between its kept neighbours.

    Returns
    -------
    ndarray of int, shape (K,)
        Increasing indices into ``points``; the first (0) and last (S − 1) always, so
        K = 1 for S = 1 and K = 2 for S = 2.

    Notes
    -----
    Iterative (an explicit stack of index ranges, no recursion limit on long paths). A
    range is accepted when every sample inside lies within ``tolerance`` of its chord,
    otherwise it is split at the farthest sample, so the guarantee holds for every sample.
    Repeated samples are fine: a chord between coincident ends measures the distance to
    that point. Worst case O(S²) distance evaluations, typically O(S log S).
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (S, 3), not {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points must be finite")
    tolerance = float(tolerance)
    if not tolerance >= 0.0:
        raise ValueError(f"tolerance must be >= 0, not {tolerance}")
    n = len(p)
    if n == 0:
        raise ValueError("points must hold at least one sample")
    if n <= 2:
        return np.arange(n, dtype=np.intp)

    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    tol2 = tolerance * tolerance
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        d2 = _segment_dist2(p[i + 1 : j], p[i], p[j])
        k = int(np.argmax(d2))
        if d2[k] > tol2:
            k += i + 1
            keep[k] = True
            stack.append((i, k))
            stack.append((k, j))
    return np.flatnonzero(keep).astype(np.intp)


def _segment_dist2(q: NDArray, a: NDArray, b: NDArray) -> NDArray:
    """Squared distances [m²] of points ``q`` (M, 3) to the segment a–b."""
    d = b - a
    length2 = float(d @ d)
    rel = q - a
    if length2 == 0.0:
        # Coincident ends: the distance to the point.
        return np.einsum("ij,ij->i", rel, rel)
    t = np.clip(rel @ d / length2, 0.0, 1.0)
    off = rel - t[:, None] * d
    return np.einsum("ij,ij->i", off, off)


def polyline_length(points: ArrayLike) -> float:
    """3-D length [m] of the polyline through ``points`` (N, 3)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


# --------------------------------------------------------------------------- GeoJSON


def plan_geojson(
    names: Sequence[str],
    paths: Sequence[ArrayLike],
    frame: GeoFrame,
    *,
    properties: Sequence[Mapping[str, Any] | None] | None = None,
) -> dict[str, Any]:
    """An RFC 7946 FeatureCollection of the AUVs' paths.

    Parameters
    ----------
    names : sequence of str
        The AUVs, in fleet order.
    paths : sequence of array_like, each (S, 3)
        Each AUV's full sampled local path [m] (not thinned).
    frame : GeoFrame
        The scenario's geo frame (origin [deg], sea surface z [m]).
    properties : sequence of dict or None, optional
        Per AUV, extra feature properties merged over the defaults (``arrival_time``
        [s], say). Numpy values become plain JSON, non-finite floats ``null``.

    Returns
    -------
    dict
        ``{"type": "FeatureCollection", "features": [...]}``, one Feature per AUV with a
        LineString of ``[lon, lat, -depth]`` and properties ``auv``, ``length_m``,
        ``arrival_time`` (``null`` unless given) and the extras.
    """
    names = list(names)
    paths = list(paths)
    if len(paths) != len(names):
        raise ValueError(f"{len(names)} names but {len(paths)} paths")
    paths = [_as_points(p, f"path of {n!r}") for n, p in zip(names, paths, strict=True)]
    extras = [None] * len(names) if properties is None else list(properties)
    if len(extras) != len(names):
        raise ValueError(f"{len(names)} names but {len(extras)} property dicts")
    features = []
    for name, path, extra in zip(names, paths, extras, strict=True):
        geo = frame.points_geodetic(path)
        coords = [[_deg(lon), _deg(lat), _m(-depth)] for lat, lon, depth in geo]
        if len(coords) == 1:
            # A LineString needs two positions (RFC 7946 §3.1.4).
            coords = coords * 2
        props: dict[str, Any] = {
            "auv": str(name),
            "length_m": _m(polyline_length(path)),
            "arrival_time": None,
        }
        if extra:
            props.update(_plain(dict(extra)))
        features.append(
            {
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": coords},
                "properties": props,
            }
        )
    return {"type": "FeatureCollection", "features": features}


def write_geojson(path: str | Path, document: Mapping[str, Any]) -> None:
    """Write a GeoJSON ``document`` to ``path`` atomically (UTF-8, compact strict JSON)."""
    # Compact: a fleet's densely sampled paths make large files; GeoJSON readers don't care.
    text = json.dumps(document, separators=(",", ":"), allow_nan=False, ensure_ascii=False)
    write_text_atomic(path, text + "\n")


# --------------------------------------------------------------------------- QGroundControl


def qgc_plan(
    points_local: ArrayLike,
    frame: GeoFrame,
    *,
    speed: float,
    change_speed: bool = True,
) -> dict[str, Any]:
    """A QGroundControl ``.plan`` document flying ``points_local`` with ArduSub.

    Parameters
    ----------
    points_local : array_like, shape (K, 3)
        The waypoints [m], local ENU (usually thinned with :func:`thin_waypoints`).
    frame : GeoFrame
        The scenario's geo frame.
    speed : float
        Cruise speed [m/s]: the mission's ``cruiseSpeed`` / ``hoverSpeed`` and the
        DO_CHANGE_SPEED item.
    change_speed : bool
        Start the mission with a MAV_CMD_DO_CHANGE_SPEED item (see the module notes).

    Returns
    -------
    dict
        The plan, ready for ``json.dumps``.

    Raises
    ------
    ValueError
        No waypoints, a non-positive speed, or a waypoint above the sea surface.
    """
    speed = _speed(speed)
    geo = frame.points_geodetic(_as_points(points_local, "waypoints"))
    if np.any(geo[:, 2] < -_SURFACE_SLACK):
        k = int(np.argmin(geo[:, 2]))
        raise ValueError(
            f"waypoint {k} is {-geo[k, 2]:.3f} m above the sea surface; ArduSub refuses it"
        )
    items: list[dict[str, Any]] = []
    if change_speed:
        items.append(
            {
                "type": "SimpleItem",
                "autoContinue": True,
                "command": MAV_CMD_DO_CHANGE_SPEED,
                "doJumpId": 1,
                "frame": MAV_FRAME_MISSION,
                # speed type 1 = ground speed, -1 = throttle unchanged, 0 = absolute.
                "params": [1, speed, -1, 0, 0, 0, 0],
            }
        )
    for lat, lon, depth in geo:
        alt = _m(-max(float(depth), _QGC_MIN_DEPTH))
        items.append(
            {
                "type": "SimpleItem",
                "autoContinue": True,
                "command": MAV_CMD_NAV_WAYPOINT,
                "doJumpId": len(items) + 1,
                "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
                # hold [s], acceptance radius [m] (0: vehicle default), pass radius, yaw.
                "params": [0, 0, 0, None, _deg(lat), _deg(lon), alt],
                "AMSLAltAboveTerrain": None,
                "Altitude": alt,
                "AltitudeMode": QGC_ALTITUDE_MODE_RELATIVE,
            }
        )
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "mission": {
            "version": 2,
            "firmwareType": MAV_AUTOPILOT_ARDUPILOTMEGA,
            "vehicleType": MAV_TYPE_SUBMARINE,
            "globalPlanAltitudeMode": QGC_ALTITUDE_MODE_RELATIVE,
            "cruiseSpeed": speed,
            "hoverSpeed": speed,
            # Home is at the sea surface: AMSL altitude 0, where relative altitudes start.
            "plannedHomePosition": [_deg(geo[0, 0]), _deg(geo[0, 1]), 0.0],
            "items": items,
        },
    }


def read_qgc_plan(path: str | Path) -> NDArray[np.float64]:
    """The waypoints of a QGroundControl ``.plan`` file.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    ndarray, shape (K, 3)
        (lat [deg], lon [deg], depth [m, = −altitude]) of the MAV_CMD_NAV_WAYPOINT
        SimpleItems in mission order; other items (speed changes, complex items) are
        skipped.
    """
    doc = json.loads(Path(path).read_text(encoding="utf-8"))
    if doc.get("fileType") != "Plan":
        raise ValueError(f"{path}: not a QGroundControl plan (fileType {doc.get('fileType')!r})")
    rows = [
        (float(it["params"][4]), float(it["params"][5]), -float(it["params"][6]))
        for it in doc["mission"]["items"]
        if it.get("type") == "SimpleItem" and it.get("command") == MAV_CMD_NAV_WAYPOINT
    ]
    return np.array(rows, dtype=np.float64).reshape(-1, 3)


# --------------------------------------------------------------------------- MOOS-IvP


def moos_behaviour(
    name: str,
    points_local: ArrayLike,
    *,
    speed: float,
    frame: GeoFrame | None = None,
    z_surface: float,
) -> str:
    """A MOOS-IvP ``.bhv`` file flying ``points_local`` (see the module notes).

    Parameters
    ----------
    name : str
        The AUV; behaviour names are ``waypt_<name>`` and ``depth_<name>_<k>`` (characters
        other than letters, digits, ``_`` and ``-`` become ``_``).
    points_local : array_like, shape (K, 3)
        The waypoints [m], local ENU (usually thinned with :func:`thin_waypoints`).
    speed : float
        Cruise speed [m/s] of the BHV_Waypoint.
    frame : GeoFrame or None
        The geo frame: the points are written in MOOS's local grid for its origin
        (:func:`moos_local`) with the ``LatOrigin`` / ``LongOrigin`` lines; None for a
        scenario without one (the points are then the local x, y unchanged).
    z_surface : float
        The sea surface z [m]: depth = z_surface − z. Must equal ``frame.z_surface``
        when a frame is given.

    Returns
    -------
    str
        The file's text.
    """
    speed = _speed(speed)
    p = _as_points(points_local, "waypoints")
    z_surface = _check_surface(frame, z_surface)
    depth = z_surface - p[:, 2]
    if np.any(depth < -_SURFACE_SLACK):
        k = int(np.argmin(depth))
        raise ValueError(f"waypoint {k} is {-depth[k]:.3f} m above the sea surface")
    tag = re.sub(r"[^A-Za-z0-9_-]", "_", str(name)) or "auv"

    lines = [
        f"// MOOS-IvP helm behaviours for AUV {name!r}, written by auvfleet.",
        f"// Route: {len(p)} waypoints, cruise speed {_num(speed)} m/s.",
    ]
    if frame is not None:
        zone, south = _moos_zone(frame)
        hemisphere = "S" if south else "N"
        xy = moos_local(p, frame)
        lines += [
            "// Geo origin (the scenario's domain corner); paste into the vehicle's .moos",
            "// file:",
            f"//   LatOrigin  = {float(frame.lat0)!r}",
            f"//   LongOrigin = {float(frame.lon0)!r}",
            "// x, y below are in MOOS's UTM-based local grid for this origin: WGS84 UTM",
            f"// easting, northing in the origin's zone ({zone}{hemisphere}) minus the origin's,",
            "// as MOOS converts latitude/longitude (LatLong2LocalUTM). They are not the",
            "// scenario's local metres, and hold only with exactly this origin.",
        ]
    else:
        xy = p[:, :2]
        lines += [
            "// No geo origin: x, y below are the scenario's local metres (east, north of",
            "// the domain corner); set LatOrigin / LongOrigin in the .moos file yourself.",
        ]
    lines += [
        "// Depths are metres below the sea surface. The route posts its waypoint index",
        f"// (0-based, the waypoint steered to) to {MOOS_INDEX_VAR}; the depth behaviours",
        "// hold the depth of that waypoint. The helm's Domain must include depth.",
        "",
        "initialize   DEPLOY = false",
        "initialize   RETURN = false",
        "",
        "//----------------------------------------------",
        "Behavior = BHV_Waypoint",
        "{",
        f"  name           = waypt_{tag}",
        "  pwt            = 100",
        "  condition      = DEPLOY = true",
        "  condition      = RETURN = false",
        "  endflag        = RETURN = true",
        f"  wpt_index_var  = {MOOS_INDEX_VAR}",
        f"  speed          = {_num(speed)}",
        "  capture_radius = 3",
        "  slip_radius    = 10",
        "  points         = " + ":".join(f"{_fix2(x)},{_fix2(y)}" for x, y in xy),
        "}",
    ]
    for a, b, d in _depth_runs(depth):
        index_conditions = (
            [f"  condition = {MOOS_INDEX_VAR} = {a}"]
            if a == b
            else [
                f"  condition = {MOOS_INDEX_VAR} >= {a}",
                f"  condition = {MOOS_INDEX_VAR} <= {b}",
            ]
        )
        lines += [
            "",
            "//----------------------------------------------",
            "Behavior = BHV_ConstantDepth",
            "{",
            f"  name      = depth_{tag}_{a}",
            "  pwt       = 100",
            "  duration  = no-time-limit",
            "  condition = DEPLOY = true",
            *index_conditions,
            f"  depth     = {d}",
            "}",
        ]
    return "\n".join(lines) + "\n"


def moos_local(points_local: ArrayLike, frame: GeoFrame) -> NDArray[np.float64]:
    """MOOS's local x, y [m] of local points: what ``LatLong2LocalUTM`` makes of them.

    Parameters
    ----------
    points_local : array_like, shape (K, 2) or (K, 3)
        Local x (east), y (north) [m] (a third column, z, is ignored).
    frame : GeoFrame
        The geo frame; its origin is MOOS's ``LatOrigin`` / ``LongOrigin``.

    Returns
    -------
    ndarray, shape (K, 2)
        x = E − E0, y = N − N0 [m]: the points' WGS84 UTM easting and northing (latitude
        and longitude from :meth:`GeoFrame.to_geodetic`) minus the origin's, all in the
        origin's zone and hemisphere (see the module notes).
    """
    p = np.asarray(points_local, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"points must have shape (K, 2) or (K, 3), not {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points must be finite")
    lat, lon = frame.to_geodetic(p[:, 0], p[:, 1])
    utm, e0, n0 = _moos_utm(frame)
    east, north = utm.transform(np.asarray(lon), np.asarray(lat))
    xy = np.column_stack([np.asarray(east) - e0, np.asarray(north) - n0])
    if not np.all(np.isfinite(xy)):
        raise ValueError("UTM conversion of the waypoints failed (non-finite result)")
    return xy.reshape(-1, 2)


def moos_to_geodetic(xy: ArrayLike, frame: GeoFrame) -> tuple[NDArray, NDArray]:
    """(lat, lon) [deg, lon in −180..180] of MOOS local x, y [m]: the inverse of
    :func:`moos_local` (MOOS's ``UTM2LatLong``).

    Parameters
    ----------
    xy : array_like, shape (K, 2)
        MOOS x, y [m], say from :func:`read_moos_waypoints`.
    frame : GeoFrame
        The geo frame whose origin the file was written for.
    """
    q = np.asarray(xy, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 2:
        raise ValueError(f"xy must have shape (K, 2), not {q.shape}")
    utm, e0, n0 = _moos_utm(frame)
    lon, lat = utm.transform(q[:, 0] + e0, q[:, 1] + n0, direction=TransformDirection.INVERSE)
    lon = (np.asarray(lon, dtype=np.float64) + 180.0) % 360.0 - 180.0
    return np.asarray(lat, dtype=np.float64), lon


def _moos_zone(frame: GeoFrame) -> tuple[int, bool]:
    """(UTM zone, south) MOOS takes for the origin of ``frame``.

    ``CMOOSGeodesy::Initialise``: the zone number of Gantz's ``LLtoUTM`` for the origin
    (the longitude wrapped as C does, then 6° zones with the Norway and Svalbard
    exceptions) and the southern hemisphere when the origin's latitude is negative.
    """
    lat, lon = float(frame.lat0), float(frame.lon0)
    if not (math.isfinite(lat) and math.isfinite(lon)):
        raise ValueError(f"geo origin must be finite, not ({lat}, {lon})")
    # LLtoUTM: LongTemp = (Long+180) - int((Long+180)/360)*360 - 180, int truncating.
    lon_t = (lon + 180.0) - int((lon + 180.0) / 360.0) * 360.0 - 180.0
    zone = int((lon_t + 180.0) / 6.0) + 1
    if 56.0 <= lat < 64.0 and 3.0 <= lon_t < 12.0:
        zone = 32
    if 72.0 <= lat < 84.0:
        if 0.0 <= lon_t < 9.0:
            zone = 31
        elif 9.0 <= lon_t < 21.0:
            zone = 33
        elif 21.0 <= lon_t < 33.0:
            zone = 35
        elif 33.0 <= lon_t < 42.0:
            zone = 37
    return zone, lat < 0.0


def _moos_utm(frame: GeoFrame) -> tuple[pyproj.Transformer, float, float]:
    """The WGS84 lon/lat → UTM transformer of MOOS's zone, and the origin's E0, N0 [m]."""
    zone, south = _moos_zone(frame)
    epsg = f"EPSG:{327 if south else 326}{zone:02d}"
    utm = pyproj.Transformer.from_crs("EPSG:4326", epsg, always_xy=True)
    lon0 = (float(frame.lon0) + 180.0) % 360.0 - 180.0
    e0, n0 = utm.transform(lon0, float(frame.lat0))
    if not (math.isfinite(e0) and math.isfinite(n0)):
        raise ValueError(f"UTM conversion of the geo origin failed ({epsg})")
    return utm, float(e0), float(n0)


def _depth_runs(depth: NDArray) -> list[tuple[int, int, str]]:
    """(first index, last index, depth text) of the runs of one written depth."""
    texts = [_fix2(d) for d in depth]
    runs: list[tuple[int, int, str]] = []
    start = 0
    for k in range(1, len(texts) + 1):
        if k == len(texts) or texts[k] != texts[start]:
            runs.append((start, k - 1, texts[start]))
            start = k
    return runs


_BLOCK = re.compile(r"^\s*Behavior\s*=\s*(\w+)\s*\{(.*?)^\s*\}", re.MULTILINE | re.DOTALL)


def _blocks(text: str, kind: str) -> list[list[tuple[str, str]]]:
    """The (key, value) lines of each ``Behavior = <kind> { ... }`` block of ``text``."""
    text = re.sub(r"//[^\n]*", "", text)
    out = []
    for match in _BLOCK.finditer(text):
        if match.group(1) != kind:
            continue
        pairs = []
        for line in match.group(2).splitlines():
            key, sep, value = line.partition("=")
            if sep:
                pairs.append((key.strip().lower(), value.strip()))
        out.append(pairs)
    return out


def read_moos_waypoints(text: str) -> NDArray[np.float64]:
    """The ``points`` (K, 2) [m] of the first BHV_Waypoint block of a ``.bhv`` text.

    As written: MOOS's local x, y when the file has a geo origin (back to latitude /
    longitude with :func:`moos_to_geodetic`), the scenario's local x, y otherwise.
    """
    for block in _blocks(text, "BHV_Waypoint"):
        for key, value in block:
            if key == "points":
                pts = [tuple(float(c) for c in pt.split(",")) for pt in value.split(":") if pt]
                return np.array(pts, dtype=np.float64).reshape(-1, 2)
    raise ValueError("no BHV_Waypoint block with points")


def read_moos_depths(text: str) -> list[float]:
    """Per waypoint index, the depth [m] the BHV_ConstantDepth blocks command.

    Reads the blocks' ``depth`` and their ``ROUTE_WPT_INDEX`` conditions (``= k``, or
    ``>= a`` with ``<= b``) as :func:`moos_behaviour` writes them.
    """
    by_index: dict[int, float] = {}
    cond = re.compile(rf"^{MOOS_INDEX_VAR}\s*(>=|<=|==|=)\s*(\d+)$")
    for block in _blocks(text, "BHV_ConstantDepth"):
        lo, hi, depth = None, None, None
        for key, value in block:
            if key == "depth":
                depth = float(value)
            elif key == "condition" and (m := cond.match(value)):
                op, k = m.group(1), int(m.group(2))
                if op in ("=", "=="):
                    lo = hi = k
                elif op == ">=":
                    lo = k
                else:
                    hi = k
        if depth is None or lo is None or hi is None:
            raise ValueError(f"BHV_ConstantDepth block without a depth or index range: {block}")
        for k in range(lo, hi + 1):
            if k in by_index:
                raise ValueError(f"waypoint {k} has two depth behaviours")
            by_index[k] = depth
    if sorted(by_index) != list(range(len(by_index))):
        raise ValueError(f"depth behaviours do not cover indices 0..{len(by_index) - 1}")
    return [by_index[k] for k in range(len(by_index))]


# --------------------------------------------------------------------------- all files


def write_vehicle_files(
    out_dir: str | Path,
    names: Sequence[str],
    paths_local: Sequence[ArrayLike],
    speeds: float | Sequence[float],
    frame: GeoFrame | None,
    *,
    z_surface: float,
    tolerance: float = 1.0,
) -> list[Path]:
    """Write ``out_dir/vehicles/<auv>.plan`` (with a frame) and ``<auv>.bhv`` per AUV.

    Parameters
    ----------
    out_dir : str or Path
        The run's output directory; ``vehicles/`` is created in it.
    names : sequence of str
        The AUVs, in fleet order. File names keep letters, digits, ``.``, ``_`` and
        ``-``; other characters become ``_``.
    paths_local : sequence of array_like, each (S, 3)
        Each AUV's sampled local path [m].
    speeds : float or sequence of float
        Cruise speed [m/s], one for all or one per AUV.
    frame : GeoFrame or None
        The geo frame; None writes no ``.plan`` (QGroundControl needs latitudes).
    z_surface : float
        The sea surface z [m]; must equal ``frame.z_surface`` when a frame is given.
    tolerance : float
        Thinning tolerance [m] (:func:`thin_waypoints`).

    Returns
    -------
    list of Path
        The files written, per AUV the ``.plan`` (if any) then the ``.bhv``.
    """
    names = [str(n) for n in names]
    if len(paths_local) != len(names):
        raise ValueError(f"{len(names)} names but {len(paths_local)} paths")
    if isinstance(speeds, (int, float, np.integer, np.floating)):
        speeds = [float(speeds)] * len(names)
    speeds = [float(s) for s in speeds]
    if len(speeds) != len(names):
        raise ValueError(f"{len(names)} names but {len(speeds)} speeds")
    z_surface = _check_surface(frame, z_surface)
    stems = [_file_stem(n) for n in names]
    if len(set(stems)) != len(stems):
        raise ValueError(f"AUV names collide as file names: {stems}")

    vdir = Path(out_dir) / "vehicles"
    vdir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for name, stem, path, speed in zip(names, stems, paths_local, speeds, strict=True):
        p = _as_points(path, f"path of {name!r}")
        waypoints = p[thin_waypoints(p, tolerance)]
        if frame is not None:
            plan = qgc_plan(waypoints, frame, speed=speed)
            target = vdir / f"{stem}.plan"
            # Indented like QGroundControl's own files (they are small).
            write_text_atomic(target, json.dumps(plan, indent=4, allow_nan=False) + "\n")
            written.append(target)
        text = moos_behaviour(name, waypoints, speed=speed, frame=frame, z_surface=z_surface)
        target = vdir / f"{stem}.bhv"
        write_text_atomic(target, text)
        written.append(target)
    return written


# --------------------------------------------------------------------------- helpers


def _as_points(points: ArrayLike, what: str) -> NDArray[np.float64]:
    """``points`` as a finite float array (N >= 1, 3), or a ValueError naming ``what``."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) == 0:
        raise ValueError(f"{what} must have shape (N >= 1, 3), not {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{what} must be finite")
    return p


def _deg(value: float) -> float:
    return round(float(value), DEG_DECIMALS) + 0.0


def _m(value: float) -> float:
    # + 0.0 turns -0.0 into 0.0 (a depth of 0 written as altitude "-0.0" looks wrong).
    return round(float(value), M_DECIMALS) + 0.0


def _fix2(value: float) -> str:
    return f"{round(float(value), 2) + 0.0:.2f}"


def _num(value: float) -> str:
    """Short decimal text of ``value`` (6 significant digits)."""
    return f"{float(value):.6g}"


def _speed(speed: float) -> float:
    speed = float(speed)
    if not (math.isfinite(speed) and speed > 0.0):
        raise ValueError(f"speed must be a positive number of m/s, not {speed}")
    return speed


def _check_surface(frame: GeoFrame | None, z_surface: float) -> float:
    z_surface = float(z_surface)
    if not math.isfinite(z_surface):
        raise ValueError(f"z_surface must be finite, not {z_surface}")
    if frame is not None and not math.isclose(z_surface, float(frame.z_surface), abs_tol=1e-9):
        raise ValueError(f"z_surface {z_surface} differs from the frame's {frame.z_surface}")
    return z_surface


def _file_stem(name: str) -> str:
    stem = re.sub(r"[^A-Za-z0-9._-]", "_", name).lstrip(".")
    if not stem:
        raise ValueError(f"AUV name {name!r} makes no file name")
    return stem
