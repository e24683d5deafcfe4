"""Geo-referencing: WGS84 latitude/longitude ↔ the scenario's local ENU metres.

A geo scenario's ``[geo] origin = [lat, lon]`` is the domain's corner (x = 0, y = 0); x
points east, y north, on the plane tangent to the WGS84 ellipsoid at the origin
(:mod:`pymap3d`'s ENU frame, not a flat-earth scaling of degrees). Heights are not taken
from ENU's up axis: over tens of kilometres the tangent plane rises hundreds of metres
above the sea (31 m at 20 km), so the vertical stays the scenario's own — depth below the
local sea surface, z = z_max − depth.

:meth:`GeoFrame.to_local` maps a point on the ellipsoid (the sea surface) to its (x, y)
on the tangent plane; :meth:`GeoFrame.to_geodetic` is its exact inverse (the ellipsoid
point whose tangent-plane coordinates are (x, y)), found by a few Newton steps, so a
round trip lat/lon → x, y → lat/lon, or x, y → lat/lon → x, y, is exact to well under a
millimetre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymap3d
from numpy.typing import ArrayLike, NDArray

__all__ = ["GeoFrame", "compass_heading_deg", "document_frame", "scenario_frame"]


@dataclass(frozen=True)
class GeoFrame:
    """The local ENU frame of a geo scenario.

    Attributes
    ----------
    lat0, lon0 : float
        WGS84 latitude and longitude of the domain's corner (x = 0, y = 0) [degrees].
    z_surface : float
        The sea surface, the domain's ``z[1]`` [m]: depth = z_surface − z.
    """

    lat0: float
    lon0: float
    z_surface: float = 0.0

    def to_local(self, lat: ArrayLike, lon: ArrayLike) -> tuple[NDArray, NDArray]:
        """(x east, y north) [m] of points on the ellipsoid at ``lat``, ``lon`` [deg].

        Longitudes may be given in 0–360 or −180–180.
        """
        lat = np.asarray(lat, dtype=np.float64)
        lon = _near(np.asarray(lon, dtype=np.float64), self.lon0)
        e, n, _ = pymap3d.geodetic2enu(lat, lon, np.zeros_like(lat), self.lat0, self.lon0, 0.0)
        return np.asarray(e, dtype=np.float64), np.asarray(n, dtype=np.float64)

    def to_geodetic(self, x: ArrayLike, y: ArrayLike) -> tuple[NDArray, NDArray]:
        """(lat, lon) [deg, lon in −180–180] of the ellipsoid points whose local
        coordinates are ``x``, ``y`` [m]: the inverse of :meth:`to_local`."""
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        # First guess: the tangent-plane point dropped onto the sphere's surface.
        r = 6_371_000.0
        u = -(x * x + y * y) / (2.0 * r)
        lat, lon, _ = pymap3d.enu2geodetic(x, y, u, self.lat0, self.lon0, 0.0)
        lat = np.asarray(lat, dtype=np.float64)
        lon = np.asarray(lon, dtype=np.float64)
        # Newton on the 2x2 map (lat, lon) → (x, y), Jacobian by finite differences.
        h = 1e-6  # [deg], ~0.1 m
        for _ in range(4):
            ex, ny = self.to_local(lat, lon)
            rx, ry = x - ex, y - ny
            if np.all(np.hypot(rx, ry) < 1e-6):
                break
            xa, ya = self.to_local(lat + h, lon)
            xo, yo = self.to_local(lat, lon + h)
            a, b = (xa - ex) / h, (xo - ex) / h
            c, d = (ya - ny) / h, (yo - ny) / h
            det = a * d - b * c
            lat = lat + (d * rx - b * ry) / det
            lon = lon + (-c * rx + a * ry) / det
        return lat, _wrap180(lon)

    def depth(self, z: ArrayLike) -> NDArray:
        """Depth below the surface [m, positive down] of heights ``z``."""
        return self.z_surface - np.asarray(z, dtype=np.float64)

    def height(self, depth: ArrayLike) -> NDArray:
        """Height z [m] of ``depth`` below the surface."""
        return self.z_surface - np.asarray(depth, dtype=np.float64)

    def points_geodetic(self, points: ArrayLike) -> NDArray:
        """(lat, lon, depth) (N, 3) of local points (N, 3) [m]."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        lat, lon = self.to_geodetic(p[:, 0], p[:, 1])
        return np.stack([lat, lon, self.depth(p[:, 2])], axis=1)

    def points_local(self, geodetic: ArrayLike) -> NDArray:
        """Local points (N, 3) [m] of (lat, lon, depth) rows (N, 3)."""
        g = np.asarray(geodetic, dtype=np.float64).reshape(-1, 3)
        x, y = self.to_local(g[:, 0], g[:, 1])
        return np.stack([x, y, self.height(g[:, 2])], axis=1)


def scenario_frame(scenario) -> GeoFrame | None:
    """The frame of a scenario with ``[geo]`` (its origin, the surface ``domain.z[1]``),
    else None."""
    if scenario.geo is None:
        return None
    return GeoFrame(*scenario.geo.origin, z_surface=scenario.domain.z[1])


def document_frame(geo) -> GeoFrame | None:
    """The frame a ``plan.json`` records as ``geo`` (``{"origin": [lat, lon],
    "z_surface": z}``, or null)."""
    if not geo:
        return None
    lat, lon = geo["origin"]
    return GeoFrame(float(lat), float(lon), z_surface=float(geo["z_surface"]))


def _wrap180(lon: NDArray) -> NDArray:
    return (np.asarray(lon) + 180.0) % 360.0 - 180.0


def _near(lon: NDArray, lon0: float) -> NDArray:
    """Longitudes shifted by whole turns to within 180° of ``lon0`` (0–360 or −180–180)."""
    return lon0 + _wrap180(lon - lon0)


def compass_heading_deg(heading: ArrayLike) -> NDArray:
    """Compass heading [deg: from north, clockwise, in [0, 360)] of a mathematical
    heading ψ [rad: from east (x), counter-clockwise]."""
    deg = 90.0 - np.degrees(np.asarray(heading, dtype=np.float64))
    out = np.mod(deg, 360.0)
    return np.where(out >= 360.0, 0.0, out)


# Metres per degree of latitude near ``lat`` on WGS84 (for error messages and grid sizing).
def metres_per_degree(lat: float) -> tuple[float, float]:
    """(metres per degree of latitude, of longitude) at latitude ``lat`` [deg]."""
    phi = math.radians(lat)
    a, e2 = 6_378_137.0, 6.69437999014e-3
    s = 1.0 - e2 * math.sin(phi) ** 2
    m_lat = math.pi / 180.0 * a * (1.0 - e2) / s**1.5
    m_lon = math.pi / 180.0 * a * math.cos(phi) / math.sqrt(s)
    return m_lat, m_lon
