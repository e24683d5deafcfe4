"""The plan's paths as GeoJSON, for GIS tools.

Names and layouts are a public interface (other tools read them): add fields freely,
rename none. The file is written atomically (:func:`auvfleet.io.atomic.write_text_atomic`).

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
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from numpy.typing import ArrayLike

from auvfleet.io.atomic import write_text_atomic
from auvfleet.io.plan_export import _plain
from auvfleet.io.waypoints import as_points, polyline_length, round_deg, round_m
from auvfleet.scenario.geo import GeoFrame

__all__ = ["plan_geojson", "write_geojson"]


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
    paths = [as_points(p, f"path of {n!r}") for n, p in zip(names, paths, strict=True)]
    extras = [None] * len(names) if properties is None else list(properties)
    if len(extras) != len(names):
        raise ValueError(f"{len(names)} names but {len(extras)} property dicts")
    features = []
    for name, path, extra in zip(names, paths, extras, strict=True):
        geo = frame.points_geodetic(path)
        coords = [[round_deg(lon), round_deg(lat), round_m(-depth)] for lat, lon, depth in geo]
        if len(coords) == 1:
            # A LineString needs two positions (RFC 7946 §3.1.4).
            coords = coords * 2
        props: dict[str, Any] = {
            "auv": str(name),
            "length_m": round_m(polyline_length(path)),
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
