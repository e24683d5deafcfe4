"""Bathymetry from band 1 of a GeoTIFF in any CRS."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from auvfleet.scenario.bathymetry.sampling import (
    BathymetryError,
    bilinear_sample,
    cell_metres,
    lon_near,
    not_covered,
    one_line,
    stencil_span,
    units_factor,
)

__all__ = ["read_geotiff"]


def read_geotiff(path: Path, lat: NDArray, lon: NDArray, positive: str | None) -> NDArray:
    """Elevation [m, positive up] at the nodes (lat, lon) from band 1 of a GeoTIFF."""
    import rasterio
    from rasterio.warp import transform, transform_bounds
    from rasterio.windows import Window

    try:
        src = rasterio.open(path)
    except Exception as exc:
        raise BathymetryError(path, f"cannot read as GeoTIFF: {one_line(exc)}") from None
    with src:
        crs = src.crs
        if crs is None:
            raise BathymetryError(path, "has no coordinate reference system")
        if src.count < 1:
            raise BathymetryError(path, "has no raster band")
        factor = units_factor(path, src.units[0] if src.units else None, "band 1")
        sign = -1.0 if (positive or "up").strip().lower() == "down" else 1.0
        # rasterio keeps the GIS axis order: (lon, lat) for geographic CRSs.
        xs, ys = transform("EPSG:4326", crs, lon.ravel(), lat.ravel())
        xs = np.asarray(xs, dtype=np.float64).reshape(lat.shape)
        ys = np.asarray(ys, dtype=np.float64).reshape(lat.shape)
        if crs.is_geographic:
            xs = lon_near(xs, min(src.bounds.left, src.bounds.right))
        # Pixel coordinates: (0, 0) the top-left corner of the top-left pixel.
        a, b, c, d, e, f = tuple(~src.transform)[:6]
        col = a * xs + b * ys + c
        row = d * xs + e * ys + f
        w, h = src.width, src.height
        eps = 1e-9
        bad = ~(np.isfinite(col) & np.isfinite(row))
        outside = bad | (col < -eps) | (col > w + eps) | (row < -eps) | (row > h + eps)
        if outside.any():
            try:
                left, bottom, right, top = transform_bounds(crs, "EPSG:4326", *src.bounds)
            except Exception:
                left = bottom = right = top = math.nan
            raise not_covered(path, lat, lon, (bottom, top), (left, right))
        # Fractional indices of pixel centres, held at the outermost half cell.
        p_col = np.clip(col - 0.5, 0.0, w - 1.0)
        p_row = np.clip(row - 0.5, 0.0, h - 1.0)
        r0, r1 = stencil_span(p_row, h)
        c0, c1 = stencil_span(p_col, w)
        try:
            block = src.read(1, window=Window(c0, r0, c1 - c0 + 1, r1 - r0 + 1), masked=True)
        except Exception as exc:
            raise BathymetryError(path, f"cannot read band 1: {one_line(exc)}") from None
        values = np.ma.filled(block.astype(np.float64), np.nan)
        scale = src.scales[0] if src.scales else 1.0
        offset = src.offsets[0] if src.offsets else 0.0
        values = values * (1.0 if scale is None else scale) + (offset or 0.0)
        sampling = _pixel_metres(src, lat)
    return sign * factor * bilinear_sample(path, values, p_row - r0, p_col - c0, sampling)


def _pixel_metres(src, lat: NDArray) -> tuple[float, float]:
    """The pixel's size [m] along rows and columns (for the nearest-valid fill only)."""
    t = src.transform
    dx, dy = math.hypot(t.a, t.d), math.hypot(t.b, t.e)
    if src.crs.is_geographic:
        mid = 0.5 * (float(lat.min()) + float(lat.max()))
        m_row, m_col = cell_metres(dy, dx, mid)
        return m_row, m_col
    try:
        unit = float(src.crs.linear_units_factor[1])
    except Exception:
        unit = 1.0
    return dy * unit or 1.0, dx * unit or 1.0
