"""Labels that keep clear of each other and of what the figure draws.

Every label of a top or 3-D view (AUV names, solids, seamount depths, moving obstacles,
violations, collisions) is placed greedily by :class:`LabelPlacer`: it goes to the candidate
offset around its anchor where it overlaps least with the labels already placed, the
markers and footprints registered as blockers, and the edge of its axes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backend_bases import RendererBase
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Annotation
from matplotlib.transforms import Bbox
from mpl_toolkits.mplot3d import Axes3D, proj3d
from numpy.typing import ArrayLike

from auvfleet.environment.environment import Environment
from auvfleet.scenario.model import Scenario
from auvfleet.viz._figure import TEXT_HALO
from auvfleet.viz._top_view_layout import count_labels

__all__ = [
    "MARKER_OFFSETS",
    "Label",
    "LabelPlacer",
    "labels_once",
    "place_labels_2d",
    "place_labels_3d",
]


@dataclass
class Label:
    """A label to place: its text, anchor (data coordinates), kind and font size.

    ``kind`` is "marker" (beside a point), "solid" (inside ``patch`` if it fits, else
    beside it) or "seamount" (below a marker first).
    """

    text: str
    anchor: tuple[float, ...]
    kind: str
    patch: Any = None
    size: float = 8.0


# Offsets [points] tried around a marker, in order of preference.
MARKER_OFFSETS = ((7, 4), (7, -4), (-7, 4), (-7, -4), (0, 9), (0, -9), (10, 0), (-10, 0))
_BELOW_OFFSETS = ((0, -8), (0, 9), (9, 0), (-9, 0), (8, -6), (-8, -6))


class LabelPlacer:
    """Greedy label placement: each label goes where it overlaps least with what is drawn.

    Overlap is measured between display-space bounding boxes of the labels already placed,
    the artists registered as blockers, and the candidate positions of the new label; a
    label is also kept inside its axes.
    """

    def __init__(self, fig: Figure):
        self.renderer = fig.canvas.get_renderer()
        self.taken: list[Bbox] = []
        self.points: list[tuple[float, float]] = []  # marker centres [px]

    def block(self, bbox: Bbox) -> None:
        """Keep later labels off ``bbox`` (display coordinates)."""
        self.taken.append(bbox)

    def block_artist(self, artist: Artist) -> None:
        """Keep later labels off an artist's extent (markers by their size)."""
        if isinstance(artist, Line2D):
            pts = artist.get_transform().transform(artist.get_xydata())
            r = 0.5 * artist.get_markersize() * self.renderer.points_to_pixels(1.0) + 1.0
            for px, py in pts:
                self.block_point(px, py, r)
        else:
            self.block(artist.get_window_extent(self.renderer))

    def block_point(self, px: float, py: float, radius: float) -> None:
        """Keep later labels off a marker of ``radius`` [px] at (px, py) [px]."""
        self.block(Bbox.from_extents(px - radius, py - radius, px + radius, py + radius))
        self.points.append((px, py))

    def place(
        self,
        ax: Axes,
        label: Label,
        xy: tuple[float, float],
        candidates: Sequence[tuple[float, float]],
        own: Bbox | None = None,
    ) -> Annotation:
        """Annotate ``ax`` at ``xy`` (its data coordinates) at the best candidate offset.

        ``candidates`` are offsets (dx, dy) [points]; (0, 0) centres the label on ``xy``
        and is accepted only inside the bounding box ``own`` (a solid's footprint), which
        the other offsets must keep clear of.
        """
        ann = ax.annotate(
            label.text,
            xy,
            xytext=(0, 0),
            textcoords="offset points",
            fontsize=label.size,
            zorder=12,
            path_effects=TEXT_HALO,
            annotation_clip=False,
            ha="center",
            va="center",
            linespacing=1.0,
        )
        bounds = ax.get_window_extent(self.renderer)
        anchor = ax.transData.transform(xy)
        others = np.array([p for p in self.points if np.hypot(*(np.subtract(p, anchor))) > 0.5])
        best, best_cost = None, np.inf
        for dx, dy in candidates:
            ann.set_position((dx, dy))
            ann.set_ha("left" if dx > 0 else "right" if dx < 0 else "center")
            ann.set_va("bottom" if dy > 0 else "top" if dy < 0 else "center")
            box = ann.get_window_extent(self.renderer).padded(1.5)
            cost = sum(_overlap(box, t) for t in self.taken) + 4.0 * _outside(box, bounds)
            if own is not None:
                cost += 4.0 * _outside(box, own) if (dx, dy) == (0, 0) else _overlap(box, own)
            elif (dx, dy) == (0, 0):
                cost = np.inf
            # A label nearer to another marker than to its own would name the wrong one.
            centre = np.array([0.5 * (box.x0 + box.x1), 0.5 * (box.y0 + box.y1)])
            if others.size and np.min(np.hypot(*(others - centre).T)) < np.hypot(
                *(anchor - centre)
            ):
                cost += 100.0
            if cost < best_cost:
                best, best_cost = (dx, dy, box), cost
            if cost == 0.0:
                break
        dx, dy, box = best
        ann.set_position((dx, dy))
        ann.set_ha("left" if dx > 0 else "right" if dx < 0 else "center")
        ann.set_va("bottom" if dy > 0 else "top" if dy < 0 else "center")
        self.block(box)
        return ann


def _overlap(a: Bbox, b: Bbox) -> float:
    """Area [px²] shared by two boxes."""
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return max(w, 0.0) * max(h, 0.0)


def _outside(a: Bbox, bounds: Bbox) -> float:
    """Area [px²] of ``a`` outside ``bounds``."""
    return a.width * a.height - _overlap(a, bounds)


def _edge_offsets(own: Bbox, renderer: RendererBase, gap: float = 3.0) -> list[tuple[float, float]]:
    """Offsets [points] from a footprint's centre to just outside its four sides."""
    half_w = 0.5 * own.width / renderer.points_to_pixels(1.0) + gap
    half_h = 0.5 * own.height / renderer.points_to_pixels(1.0) + gap
    return [(0, half_h), (0, -half_h), (half_w, 0), (-half_w, 0)]


def place_labels_2d(
    placer: LabelPlacer, ax: Axes, labels: list[Label], blockers: list[Artist]
) -> None:
    """Place the top view's labels clear of its markers, footprints and each other."""
    ax.apply_aspect()
    own = {
        id(lab.patch): lab.patch.get_window_extent(placer.renderer)
        for lab in labels
        if lab.patch is not None
    }
    for artist in blockers:
        if id(artist) not in own:
            placer.block_artist(artist)
    # Footprint labels first (inside their footprint where they fit), then the rest.
    for lab in sorted(labels, key=lambda lab: lab.kind != "solid"):
        if lab.kind == "solid":
            box = own[id(lab.patch)]
            placer.place(ax, lab, lab.anchor, [(0, 0), *_edge_offsets(box, placer.renderer)], box)
            placer.block(box)
        else:
            offsets = _BELOW_OFFSETS if lab.kind == "seamount" else MARKER_OFFSETS
            placer.place(ax, lab, lab.anchor, offsets)


def place_labels_3d(
    placer: LabelPlacer, ax: Axes3D, env: Environment, scenario: Scenario, labels: list
) -> None:
    """Place the 3-D view's labels at the projected anchors, clear of markers and each other.

    The labels are 2-D annotations at the projection of their 3-D anchor, as matplotlib's
    own 3-D text is; the view is fixed by then, so they stay on their anchors.
    """
    ax.apply_aspect()
    proj = ax.get_proj()

    def to_2d(points: ArrayLike) -> np.ndarray:
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        x, y, _ = proj3d.proj_transform(p[:, 0], p[:, 1], p[:, 2], proj)
        return np.column_stack([x, y])

    pix = placer.renderer.points_to_pixels(1.0)
    points = [p for lab in labels if lab[2] == "marker" for p in [lab[1]]]
    points += [tuple(s) for s in env.dynamic.starts]
    for px, py in ax.transData.transform(to_2d(points)) if points else ():
        placer.block_point(px, py, 6.0 * pix)
    for text, anchor, kind in labels:
        lab = Label(text, anchor, kind, size=8.0)
        xy = tuple(to_2d(anchor)[0])
        if kind == "solid":
            placer.place(ax, lab, xy, ((0, 6), (8, 4), (-8, 4), (0, -8)))
        else:
            placer.place(ax, lab, xy, MARKER_OFFSETS)


def labels_once(texts: Sequence[str], positions: Sequence[Sequence[float]]) -> list[Label]:
    """Marker labels that say each text once: at the first of its ``positions`` (x, y, …)
    [m], with the count when it names several ("below seabed (3)" once, not three labels
    printed over each other)."""
    labels = []
    for text, count, k in count_labels(texts):
        x, y = (float(c) for c in positions[k][:2])
        shown = text if count == 1 else f"{text} ({count})"
        labels.append(Label(shown, (x, y), "marker", None, 7.5))
    return labels
