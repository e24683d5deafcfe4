"""A path as a MOOS-IvP behaviour file for pHelmIvP, and the readers of its waypoints and
depths.

Names and layouts are a public interface (other tools read them): add fields freely,
rename none.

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
"""

from __future__ import annotations

import math
import re

import numpy as np
import pyproj
from numpy.typing import ArrayLike, NDArray
from pyproj.enums import TransformDirection

from auvfleet.io.waypoints import SURFACE_SLACK, as_points, checked_speed, checked_surface
from auvfleet.scenario.geo import GeoFrame

__all__ = [
    "MOOS_INDEX_VAR",
    "moos_behaviour",
    "moos_local",
    "moos_to_geodetic",
    "read_moos_depths",
    "read_moos_waypoints",
]

#: MOOS variable the route's BHV_Waypoint posts its current waypoint index to.
MOOS_INDEX_VAR = "ROUTE_WPT_INDEX"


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
    speed = checked_speed(speed)
    p = as_points(points_local, "waypoints")
    z_surface = checked_surface(frame, z_surface)
    depth = z_surface - p[:, 2]
    if np.any(depth < -SURFACE_SLACK):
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


def _fix2(value: float) -> str:
    return f"{round(float(value), 2) + 0.0:.2f}"


def _num(value: float) -> str:
    """Short decimal text of ``value`` (6 significant digits)."""
    return f"{float(value):.6g}"
