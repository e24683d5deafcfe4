"""A path as a QGroundControl ``.plan`` for ArduSub, and the reader of its waypoints.

Names and layouts are a public interface (other tools read them): add fields freely,
rename none.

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
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auvfleet.io.waypoints import SURFACE_SLACK, as_points, checked_speed, round_deg, round_m
from auvfleet.scenario.geo import GeoFrame

__all__ = ["qgc_plan", "read_qgc_plan"]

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
    speed = checked_speed(speed)
    geo = frame.points_geodetic(as_points(points_local, "waypoints"))
    if np.any(geo[:, 2] < -SURFACE_SLACK):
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
        alt = round_m(-max(float(depth), _QGC_MIN_DEPTH))
        items.append(
            {
                "type": "SimpleItem",
                "autoContinue": True,
                "command": MAV_CMD_NAV_WAYPOINT,
                "doJumpId": len(items) + 1,
                "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
                # hold [s], acceptance radius [m] (0: vehicle default), pass radius, yaw.
                "params": [0, 0, 0, None, round_deg(lat), round_deg(lon), alt],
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
            "plannedHomePosition": [round_deg(geo[0, 0]), round_deg(geo[0, 1]), 0.0],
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
