"""What a mission counts while it runs, and the metrics it reports at the end.

:class:`MissionMetrics` is filled by the fleet simulation (:mod:`auvfleet.mission.fleet`)
step by step: the energy each AUV spends per segment of its route, the DWA's recoveries
and speed corrections, the re-plans made with the obstacles' forecast, the adaptations of
the channel-score weights, and the event log. :meth:`MissionMetrics.summary` turns them,
with the independent validator's report on the executed trajectories, into the
``metrics`` of :class:`~auvfleet.mission.result.MissionResult`; :func:`collisions_found`
reads the collisions from that report and :func:`deviation_markers` marks where an
executed path left its global path.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from auvfleet._polyline import arc_length
from auvfleet.mission.result import Collision

__all__ = [
    "DEVIATION_MARKER_SPACING",
    "MissionMetrics",
    "collisions_found",
    "deviation_markers",
    "speed_changes",
]

#: Spacing of the deviation markers along an excursion from the global path [m].
DEVIATION_MARKER_SPACING = 10.0


class MissionMetrics:
    """Per-AUV counters, energy per segment and the event log of one mission.

    Parameters
    ----------
    names : sequence of str
        AUV names, in fleet order.
    segments : sequence of int
        Local goals on each AUV's first route (the energy matrix's first columns).

    Attributes
    ----------
    energy : list of list of float
        Energy per AUV and segment of the routes it flew, in the order it flew them (the
        objective's energy model, α·v² + β·a² + γ·|v|, integrated over each step): a
        re-plan appends the segments of its route, which count from there on.
    recoveries, speed_corrections, predicted_replans, weight_adaptations : ndarray of int
        Per AUV: DWA recoveries, collision-probability speed corrections, re-plans made
        with the obstacles' forecast, channel-weight adaptations.
    events : list of dict
        ``{"t", "auv", "event", "detail"}`` in time order.
    """

    def __init__(self, names: Sequence[str], segments: Sequence[int]):
        self.names = tuple(names)
        M = len(self.names)
        self.energy: list[list[float]] = [[0.0] * int(k) for k in segments]
        # The column of the first segment of each AUV's route in force.
        self._route_start = [0] * M
        self.recoveries = np.zeros(M, dtype=np.int64)
        self.speed_corrections = np.zeros(M, dtype=np.int64)
        self.predicted_replans = np.zeros(M, dtype=np.int64)
        self.weight_adaptations = np.zeros(M, dtype=np.int64)
        self.events: list[dict[str, Any]] = []

    def log(self, t: float, auv: int, event: str, detail: str = "") -> None:
        """Log ``event`` of AUV ``auv`` (an index) at time ``t`` [s]."""
        self.events.append({"t": t, "auv": self.names[auv], "event": event, "detail": detail})

    def add_energy(self, auv: int, segment: int, energy: float) -> None:
        """Count ``energy`` spent by AUV ``auv`` while pursuing local goal ``segment`` of
        its route in force (its first route, or that of its last :meth:`add_route`)."""
        self.energy[auv][self._route_start[auv] + segment] += energy

    def add_route(self, auv: int, segments: int) -> None:
        """A re-plan gave AUV ``auv`` a route of ``segments`` local goals: their columns
        follow those of its earlier routes, and its energy counts on them from now on."""
        row = self.energy[auv]
        self._route_start[auv] = len(row)
        row.extend([0.0] * int(segments))

    def summary(
        self,
        report,
        deviation: Sequence[np.ndarray],
        *,
        replans: Sequence[int],
        channel_weights: Sequence[tuple[float, ...]],
        steps: int,
        sim_time: float,
        wall_time: float,
        delays: np.ndarray,
        smoothing,
    ) -> dict[str, Any]:
        """The mission's ``metrics`` dict (see :class:`~auvfleet.mission.result.MissionResult`).

        Parameters
        ----------
        report : ValidationReport
            The independent validator's report on the executed trajectories.
        deviation : sequence of ndarray
            Per AUV, the distance of each executed sample from its global path [m].
        replans : sequence of int
            Re-plans per AUV.
        channel_weights : sequence of tuple of float
            Per AUV, the channel-score weights its next re-plan would use.
        steps, sim_time, wall_time
            Control periods simulated, simulated time [s], wall time [s].
        delays : ndarray, shape (M,)
            Departure delays of the smoothing [s].
        smoothing : FleetSmoothing
            The smoothing of the global plan (its checks, jerk and time scale).
        """
        names = self.names
        all_dev = np.concatenate(deviation) if deviation else np.zeros(0)
        per_auv_energy = [float(sum(row)) for row in self.energy]
        replans = np.asarray(replans, dtype=np.int64)
        return {
            "min_clearance": float(report.min_clearance),
            "min_altitude": float(report.min_altitude),
            "min_separation": float(report.min_separation),
            "min_obstacle_distance": float(getattr(report, "min_obstacle_distance", np.inf)),
            "max_deviation": float(all_dev.max()) if all_dev.size else 0.0,
            "mean_deviation": float(all_dev.mean()) if all_dev.size else 0.0,
            "energy": float(sum(per_auv_energy)),
            "energy_per_auv": dict(zip(names, per_auv_energy, strict=True)),
            "energy_matrix": [list(row) for row in self.energy],
            "replans": int(replans.sum()),
            "replans_per_auv": dict(zip(names, replans.tolist(), strict=True)),
            "recoveries": int(self.recoveries.sum()),
            "recoveries_per_auv": dict(zip(names, self.recoveries.tolist(), strict=True)),
            "speed_corrections": int(self.speed_corrections.sum()),
            "predicted_replans": int(self.predicted_replans.sum()),
            "weight_adaptations": int(self.weight_adaptations.sum()),
            "channel_weights": dict(zip(names, [list(w) for w in channel_weights], strict=True)),
            "steps": int(steps),
            "sim_time": float(sim_time),
            "wall_time": wall_time,
            "departure_delays": dict(zip(names, delays.tolist(), strict=True)),
            "smoothing": {
                "jerk_ok": smoothing.jerk_ok,
                "geometry_ok": smoothing.geometry_ok,
                "separation_ok": smoothing.separation_ok,
                "max_jerk": smoothing.max_jerk.tolist(),
                "time_scale": smoothing.time_scale.tolist(),
            },
        }


def deviation_markers(
    points, deviation, threshold: float, spacing: float = DEVIATION_MARKER_SPACING
):
    """The paper's red balls: where the executed path is farther than ``threshold`` from
    the global path — the first point of every excursion, then one every ``spacing`` m."""
    off = deviation > threshold
    if not off.any():
        return np.zeros((0, 3))
    arc = arc_length(points)
    starts = off & ~np.concatenate([[False], off[:-1]])
    key = np.floor(arc / spacing)
    new_key = np.concatenate([[True], key[1:] != key[:-1]])
    return points[off & (starts | new_key)]


def collisions_found(report) -> list[Collision]:
    """The collisions of a validator ``report`` on executed trajectories, one per violation."""
    return [
        Collision(
            auv=v.auv,
            with_=_kind_partner(v),
            kind=v.kind,
            t=float(v.t),
            position=tuple(float(c) for c in v.position),
        )
        for v in report.violations
    ]


def _kind_partner(v) -> str:
    """The other party of a validator violation."""
    if v.kind == "below_seabed":
        return "seabed"
    if v.kind == "outside_domain":
        return "domain"
    return str(getattr(v, "other", None) or getattr(v, "subject", None) or v.kind)


def speed_changes(speeds: np.ndarray, within: int = 2) -> tuple[int, int]:
    """How much one AUV's speed chatters.

    Parameters
    ----------
    speeds : ndarray, shape (T,)
        Its speed at each logged step [m/s] (``MissionTrace.speeds`` of the steps it was
        under way).
    within : int
        A change undone — the other way — within this many steps counts as undone.

    Returns
    -------
    changes, undone : int
        Steps at which the speed changed, and changes undone within ``within`` steps.
    """
    dv = np.diff(np.asarray(speeds, dtype=np.float64))
    steps = np.flatnonzero(np.abs(dv) > 1e-9)
    undone = int(np.sum((np.diff(steps) <= within) & (np.diff(np.sign(dv[steps])) != 0)))
    return int(steps.size), undone
