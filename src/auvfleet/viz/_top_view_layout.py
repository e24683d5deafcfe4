"""What keeps the mission's top view legible at any scale: a figure sized to the domain's
aspect, deviation markers merged into stretches, and labels that say a thing once.

Used by :func:`auvfleet.viz.mission_figures.mission_top_figure` (and the label
de-duplication by the plan's top view).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["TopLayout", "away_offsets", "count_labels", "deviation_stretches", "top_layout"]

# Margins around the map [in]: the titles above; the y label left; the colour bar right;
# the x label and the legend (per row) below.
_TOP, _LEFT, _RIGHT = 1.15, 0.9, 1.3
_BOTTOM_BASE, _LEGEND_ROW = 0.75, 0.19
#: The map's longer side [in], and the shortest either side may get.
_MAP_LONG, _MAP_MIN = 8.3, 3.0
#: The narrowest figure that still holds a four-column legend [in].
_MIN_WIDTH = 10.5


class TopLayout:
    """A top view's figure size [in] and map rectangle (figure fractions).

    Attributes
    ----------
    figsize : tuple of float
        (width, height) [in].
    rect : tuple of float
        (left, bottom, width, height) of the map axes, figure fractions.
    title_y : float
        Where the title goes (figure fraction), a fixed distance below the top edge.
    verdict_gap : float
        From the title down to the verdict line (figure fraction), a fixed distance.
    """

    def __init__(self, figsize: tuple[float, float], rect: tuple[float, float, float, float]):
        self.figsize = figsize
        self.rect = rect
        self.title_y = 1.0 - 0.27 / figsize[1]
        self.verdict_gap = 0.32 / figsize[1]


def top_layout(width_m: float, height_m: float, legend_entries: int, ncol: int = 4) -> TopLayout:
    """The figure of a top view of a ``width_m`` × ``height_m`` [m] domain.

    The map keeps the domain's aspect (equal scales on both axes), its longer side
    :data:`_MAP_LONG` inches (the shorter one at least :data:`_MAP_MIN`), and the margins
    are fixed in inches, so a domain twice as wide as it is tall gets a figure about half
    as tall instead of a square one with half of it white.

    Parameters
    ----------
    width_m, height_m : float
        The extent shown along x and y [m].
    legend_entries : int
        Entries of the legend below the map (it takes ``ceil(entries / ncol)`` rows).
    ncol : int, default 4
        Legend columns.
    """
    aspect = float(height_m) / float(width_m) if width_m > 0 and height_m > 0 else 1.0
    if aspect <= 1.0:
        map_w, map_h = _MAP_LONG, max(_MAP_LONG * aspect, _MAP_MIN)
    else:
        map_w, map_h = max(_MAP_LONG / aspect, _MAP_MIN), _MAP_LONG
    bottom = _BOTTOM_BASE + _LEGEND_ROW * math.ceil(max(legend_entries, 1) / ncol)
    fig_w = max(_LEFT + map_w + _RIGHT, _MIN_WIDTH)
    fig_h = _TOP + map_h + bottom
    left = _LEFT + 0.5 * (fig_w - (_LEFT + map_w + _RIGHT))  # centred when the legend rules
    rect = (left / fig_w, bottom / fig_h, map_w / fig_w, map_h / fig_h)
    return TopLayout((fig_w, fig_h), rect)


def deviation_stretches(
    track: np.ndarray, markers: np.ndarray, spacing: float
) -> list[tuple[int, int]]:
    """Merge an AUV's deviation markers into the stretches of its track they mark.

    The simulator puts a marker at the first point of every excursion from the global
    path and then one every ``spacing`` metres along it
    (:data:`auvfleet.mission.metrics.DEVIATION_MARKER_SPACING`), so that a long
    excursion yields dozens of markers. Markers less than two spacings apart along the
    track belong to one stretch.

    Parameters
    ----------
    track : ndarray, shape (T, 3)
        The executed track [m].
    markers : ndarray, shape (n, 3)
        Its deviation markers, points of ``track`` [m].
    spacing : float
        The markers' spacing within an excursion [m].

    Returns
    -------
    list of (int, int)
        Each stretch's first and last index into ``track``, in track order.
    """
    track = np.asarray(track, dtype=np.float64).reshape(-1, 3)
    markers = np.asarray(markers, dtype=np.float64).reshape(-1, 3)
    if not len(markers) or not len(track):
        return []
    from scipy.spatial import cKDTree

    # Each marker is a track point: its index is that of the nearest point.
    index = np.sort(cKDTree(track).query(markers)[1])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(track, axis=0), axis=1))])
    stretches = [[int(index[0]), int(index[0])]]
    for i in index[1:]:
        if arc[i] - arc[stretches[-1][1]] <= 2.0 * spacing:
            stretches[-1][1] = int(i)
        else:
            stretches.append([int(i), int(i)])
    return [(a, b) for a, b in stretches]


def count_labels(texts: Sequence[str]) -> list[tuple[str, int, int]]:
    """Each distinct label text once: (text, how many, index of its first occurrence).

    Markers that share a label (five violations "below seabed") get one label, at the
    first of them, with the count, instead of five labels printed over each other.
    """
    first: dict[str, int] = {}
    counts: dict[str, int] = {}
    for i, text in enumerate(texts):
        first.setdefault(text, i)
        counts[text] = counts.get(text, 0) + 1
    return [(text, counts[text], first[text]) for text in first]


def away_offsets(direction: Sequence[float], distances: Sequence[float] = (8.0, 14.0)):
    """Label offsets [points] around a marker, best first: along ``direction`` (x, y), then
    turning away from it step by step to the opposite side, at each of ``distances``.

    An AUV's start label goes *behind* the start (away from where its track leaves) and
    its goal label *beyond* the goal, so that the labels never sit on the tracks, and the
    starts of AUVs that leave side by side are labelled on their outer sides rather than
    over each other.
    """
    u = np.asarray(direction, dtype=np.float64)[:2]
    norm = float(np.hypot(*u))
    angle0 = math.atan2(u[1], u[0]) if norm > 0 else -math.pi / 2
    turns = (0.0, 40.0, -40.0, 80.0, -80.0, 120.0, -120.0, 180.0)
    out = []
    for d in distances:
        for turn in turns:
            a = angle0 + math.radians(turn)
            out.append((round(d * math.cos(a), 2), round(d * math.sin(a), 2)))
    return out
