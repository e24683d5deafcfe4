"""What both bathymetry readers share: the error they raise, the elevation's units, the
file's axes, and the bilinear sampling of the block read over the domain."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

__all__ = [
    "M_PER_DEG",
    "BathymetryError",
    "FileAxis",
    "bilinear_sample",
    "cell_metres",
    "index_runs",
    "lon_near",
    "make_axis",
    "not_covered",
    "one_line",
    "stencil_span",
    "units_factor",
]

_METRES = ("m", "metre", "metres", "meter", "meters")
_FEET = ("ft", "feet", "foot")
_FOOT = 0.3048  # [m], the international foot
M_PER_DEG = 111_320.0  # [m/deg] of latitude, near enough for error estimates


class BathymetryError(ValueError):
    """A bathymetry file that cannot be used: one line naming the file and the problem.

    Attributes
    ----------
    path : str
        The file.
    problem : str
        What is wrong with it, without the file's name.
    """

    def __init__(self, path: str | os.PathLike, problem: str):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path!r}: {problem}")

    def __reduce__(self):
        # The default reduce would call cls(message): keep it picklable (dask workers).
        return (type(self), (self.path, self.problem))


def one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 200 else text[:197] + "..."


def units_factor(path: Path, units: str | None, what: str) -> float:
    """Metres per unit of the elevation, from its ``units`` (missing: metres)."""
    u = (units or "").strip().strip("'\"").strip().lower()
    if u in ("", *_METRES):
        return 1.0
    if u in _FEET:
        return _FOOT
    raise BathymetryError(path, f"{what}: units {units!r} are not metres (m or ft expected)")


@dataclass(frozen=True)
class FileAxis:
    """A file's 1-D coordinate, in ascending order.

    ``coord`` [deg] ascending (a global longitude gets its first cell again at +360°);
    ``index`` the file's index of each entry; ``lo``, ``hi`` the extent covered: the
    outermost centres ± half a cell.
    """

    coord: NDArray
    index: NDArray[np.intp]
    lo: float
    hi: float

    def positions(self, q: NDArray) -> NDArray:
        """Fractional positions in ``coord`` of the values ``q`` (held at the ends)."""
        return np.interp(q, self.coord, np.arange(self.coord.size, dtype=np.float64))


def make_axis(values: NDArray, *, longitude: bool) -> FileAxis | None:
    """The ascending :class:`FileAxis` of file coordinates, or None if not monotonic."""
    v = np.asarray(values, dtype=np.float64)
    if longitude:
        # Undo a wrap across 0/360 or ±180 (…, 359.5, 0.0, 0.5, …): steps taken mod 360.
        steps = (np.diff(v) + 180.0) % 360.0 - 180.0
        v = v[0] + np.r_[0.0, np.cumsum(steps)]
    d = np.diff(v)
    if np.all(d < 0):
        v, index = v[::-1], np.arange(v.size)[::-1]
    elif np.all(d > 0):
        index = np.arange(v.size)
    else:
        return None
    lo = v[0] - 0.5 * (v[1] - v[0])
    hi = v[-1] + 0.5 * (v[-1] - v[-2])
    if longitude and abs(hi - lo - 360.0) < 0.01 * (v[1] - v[0]):
        # A global grid: the cell past the last is the first, so the seam interpolates;
        # queries are then taken into [first centre, first centre + 360).
        v, index = np.r_[v, v[0] + 360.0], np.r_[index, index[0]]
        lo, hi = v[0], v[-1]
    return FileAxis(v, index, float(lo), float(hi))


def index_runs(index: NDArray[np.intp]) -> list[tuple[int, int, bool]]:
    """Split file indices into runs stepping by +1 or −1: (start, stop, descending)."""
    steps = np.diff(index)
    # A run ends where the step is not ±1: a wrapped longitude's seam (…, 359, 0, …).
    ends = np.flatnonzero(np.abs(steps) != 1)
    out = []
    for run in np.split(index, ends + 1):
        out.append((int(run.min()), int(run.max()) + 1, bool(run.size > 1 and run[1] < run[0])))
    return out


def stencil_span(p: NDArray, n: int) -> tuple[int, int]:
    """The positions [first, last] of the cells a bilinear stencil at ``p`` reads."""
    return math.floor(p.min()), min(math.ceil(p.max()), n - 1)


def lon_near(lon: NDArray | float, lo: float) -> NDArray:
    """Longitudes shifted by whole turns into [lo, lo + 360)."""
    return lo + np.mod(np.asarray(lon, dtype=np.float64) - lo, 360.0)


def not_covered(
    path: Path, lat: NDArray, lon: NDArray, file_lat: tuple, file_lon: tuple
) -> BathymetryError:
    # Both ranges in one convention: the domain's centre in −180–180, the file beside it.
    dlo, dhi = float(lon.min()), float(lon.max())
    shift = -360.0 * math.floor((0.5 * (dlo + dhi) + 180.0) / 360.0)
    dlo, dhi = dlo + shift, dhi + shift
    flo, fhi = file_lon
    fshift = 360.0 * round((0.5 * (dlo + dhi) - 0.5 * (flo + fhi)) / 360.0)
    return BathymetryError(
        path,
        f"does not cover the domain: the domain spans lat {lat.min():.4f}..{lat.max():.4f}, "
        f"lon {dlo:.4f}..{dhi:.4f}; the file lat {file_lat[0]:.4f}..{file_lat[1]:.4f}, "
        f"lon {flo + fshift:.4f}..{fhi + fshift:.4f}",
    )


def bilinear_sample(
    path: Path, values: NDArray, rows: NDArray, cols: NDArray, sampling: tuple[float, float]
) -> NDArray:
    """Bilinear samples of ``values`` at fractional (rows, cols), invalid cells filled first.

    Invalid (non-finite) cells take the value of the nearest valid cell, nearest in metres
    (``sampling``: the cell size [m] along rows, columns), so a coastline's or a survey
    gap's missing cells do not spread NaN over their neighbours' stencils.
    """
    invalid = ~np.isfinite(values)
    if invalid.all():
        raise BathymetryError(path, "no valid values over the domain")
    if invalid.any():
        nearest = ndimage.distance_transform_edt(
            invalid, sampling=sampling, return_distances=False, return_indices=True
        )
        values = values[tuple(nearest)]
    out = ndimage.map_coordinates(values, [rows.ravel(), cols.ravel()], order=1, mode="nearest")
    return out.reshape(rows.shape)


def cell_metres(dlat: float, dlon: float, lat: float) -> tuple[float, float]:
    """The size [m] of a (dlat, dlon) [deg] cell at latitude ``lat``."""
    m_lat = M_PER_DEG
    m_lon = M_PER_DEG * max(math.cos(math.radians(lat)), 1e-6)
    return abs(dlat) * m_lat or 1.0, abs(dlon) * m_lon or 1.0
