"""The validator's verdict: the kinds of violation, one violation, and the report.

A :class:`ValidationReport` lists :class:`Violation` runs of the :data:`KINDS` beside the
fleet's minima (clearance, altitude, separation, moving-obstacle distance) and per-AUV
measures; ``summary`` words it for stderr.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

__all__ = ["KINDS", "ValidationReport", "Violation"]

#: The kinds of hard violation the validator reports.
KINDS = (
    "below_seabed",
    "inside_solid",
    "outside_domain",
    "current_infeasible",
    "separation",
    "dynamic_obstacle",
    "below_altitude_band",
    "turn_too_tight",
    "climb_too_steep",
)


@dataclass(frozen=True)
class Violation:
    """One run of consecutive violating samples, located at its worst sample.

    Attributes
    ----------
    auv : str
        Name of the AUV (for ``separation``, the first of the pair).
    kind : str
        One of :data:`KINDS`.
    t : float
        Time of the worst sample [s] from the start of the mission.
    position : tuple of float
        (x, y, z) of the worst sample [m]; for ``separation`` and ``dynamic_obstacle``,
        the position of ``auv`` at the closest approach.
    detail : str
        What is wrong there, e.g. ``"inside cylinder 'sonar-1' by 2.31 m"``.
    other : str or None
        For ``separation``, the other AUV's name; for ``dynamic_obstacle``, the moving
        obstacle's name; otherwise None.
    count : int
        Number of samples (for ``separation`` and ``dynamic_obstacle``, time steps) in
        the run.
    """

    auv: str
    kind: str
    t: float
    position: tuple[float, float, float]
    detail: str
    other: str | None = None
    count: int = 1

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python form (floats, str, int, None) for JSON or tables."""
        return {
            "auv": self.auv,
            "kind": self.kind,
            "t": float(self.t),
            "position": [float(v) for v in self.position],
            "detail": self.detail,
            "other": self.other,
            "count": int(self.count),
        }


@dataclass
class ValidationReport:
    """The validator's verdict on a fleet's paths or tracks.

    Attributes
    ----------
    feasible : bool
        True when there are no violations.
    violations : list of Violation
        Sorted by time.
    sample_spacing : float
        Largest distance between consecutive samples actually checked [m].
    arrival_times : dict of str to float
        Per AUV, the time at which it reaches its goal [s]; ``inf`` when the current makes
        its path infeasible (it never gets there).
    min_clearance, min_altitude, min_separation : float
        Fleet-wide minima of the clearance to static solids, the altitude above the seabed
        and the distance between two AUVs at equal times [m]; ``inf`` when undefined (no
        solids, fewer than two AUVs).
    per_auv : dict of str to dict
        Per AUV: ``min_clearance``, ``min_altitude``, ``length`` [m], ``arrival_time`` [s].
    time_step : float
        Step of the common time grid used for separation [s]; the moving-obstacle check
        uses steps no longer than this too.
    min_obstacle_distance : float
        Least distance from any AUV to any moving obstacle's surface (centre distance −
        radius, negative inside) over the checked times [m]; ``inf`` when no moving
        obstacles were given or none overlaps an AUV's track in time.
    flyable : dict of str to dict
        Planned paths with envelopes: per AUV ``min_turn_radius`` [m] beside
        ``turn_radius_limit``, ``max_climb`` beside ``climb_limit`` and ``ok``
        (:func:`~auvfleet.validation.envelope.flyable_summary`).
    altitude_tolerance : float
        How far below its altitude band's lower edge an AUV was allowed [m] (``inf``: the
        band was not checked).
    """

    feasible: bool
    violations: list[Violation]
    sample_spacing: float
    arrival_times: dict[str, float]
    min_clearance: float
    min_altitude: float
    min_separation: float
    per_auv: dict[str, dict[str, float]] = field(default_factory=dict)
    time_step: float = math.nan
    min_obstacle_distance: float = math.inf
    flyable: dict[str, dict[str, float]] = field(default_factory=dict)
    altitude_tolerance: float = math.inf

    def counts(self) -> dict[str, int]:
        """Number of violations of each kind that occurs."""
        out: dict[str, int] = {}
        for v in self.violations:
            out[v.kind] = out.get(v.kind, 0) + 1
        return out

    def summary(self, max_listed: int = 10) -> str:
        """Short multi-line text for stderr: verdict, fleet minima, the first violations."""
        n = len(self.violations)
        if self.feasible:
            head = f"validation: feasible, no violations ({len(self.per_auv)} AUVs)"
        else:
            kinds = ", ".join(f"{c} {k}" for k, c in self.counts().items())
            head = f"validation: INFEASIBLE, {n} violation{'s' * (n != 1)} ({kinds})"
        band = (
            f", altitude band tolerance {self.altitude_tolerance:g} m"
            if math.isfinite(self.altitude_tolerance)
            else ""
        )
        lines = [
            f"{head}; samples <= {self.sample_spacing:.2f} m, time step {self.time_step:.3g} s"
            + band,
            f"  min clearance {_fmt_m(self.min_clearance)}, min altitude "
            f"{_fmt_m(self.min_altitude)}, min separation {_fmt_m(self.min_separation)}"
            + (
                f", min moving-obstacle distance {_fmt_m(self.min_obstacle_distance)}"
                if not math.isinf(self.min_obstacle_distance)
                else ""
            ),
        ]
        for v in self.violations[:max_listed]:
            x, y, z = v.position
            lines.append(
                f"  {v.auv}: t = {v.t:.1f} s, {v.kind} at ({x:.1f}, {y:.1f}, {z:.1f}): "
                f"{v.detail}" + (f" ({v.count} samples)" if v.count > 1 else "")
            )
        if n > max_listed:
            lines.append(f"  ... and {n - max_listed} more")
        return "\n".join(lines)


def _fmt_m(value: float) -> str:
    return "none" if math.isinf(value) else f"{value:.2f} m"
