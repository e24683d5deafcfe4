"""What a simulated mission leaves behind: per-step traces, events and metrics.

The fleet simulation (:mod:`auvfleet.mission.fleet`) fills these; exporters and figures read
them. Plain arrays and dataclasses, no behaviour, so that the core stays free of file
formats and plotting.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Collision", "MissionResult", "MissionTrace"]


@dataclass(frozen=True)
class Collision:
    """One collision found by the independent check of the executed trajectories.

    ``with_`` is the other party: an AUV name, a solid's name, a dynamic obstacle's name,
    ``"seabed"`` or ``"domain"``. ``kind`` is the validator's violation kind.
    """

    auv: str
    with_: str
    kind: str
    t: float
    position: tuple[float, float, float]

    def to_dict(self) -> dict[str, Any]:
        return {
            "auv": self.auv,
            "with": self.with_,
            "kind": self.kind,
            "t": self.t,
            "position": list(self.position),
        }


@dataclass
class MissionTrace:
    """Per-step traces of the fleet, T steps (T = steps + 1 samples, t[0] = 0).

    Attributes
    ----------
    t : ndarray, shape (T,)
        Simulation times [s].
    positions : ndarray, shape (T, M, 3)
        AUV positions [m]; after an AUV arrives its rows repeat its last position.
    headings : ndarray, shape (T, M)
        Yaw ψ [rad].
    speeds : ndarray, shape (T, M)
        Commanded speed through the water v [m/s].
    active : ndarray of bool, shape (T, M)
        True while the AUV is under way (False once it has reached its goal).
    obstacle_positions : ndarray, shape (T, N, 3)
        True positions of the dynamic obstacles [m].
    separation : ndarray, shape (T,)
        Least distance between two active AUVs at each step [m] (inf for one AUV).
    clearance : ndarray, shape (T, M)
        Least distance of each AUV to solids, seabed and dynamic obstacle surfaces [m].
    d_safe_dynamic : ndarray, shape (T, M)
        The dynamic safety distance v·t_resp + δ_min in force [m].
    segment : ndarray of int, shape (T, M)
        Index of the segment (local goal) each AUV was pursuing.
    """

    t: np.ndarray
    positions: np.ndarray
    headings: np.ndarray
    speeds: np.ndarray
    active: np.ndarray
    obstacle_positions: np.ndarray
    separation: np.ndarray
    clearance: np.ndarray
    d_safe_dynamic: np.ndarray
    segment: np.ndarray


@dataclass
class MissionResult:
    """The outcome of one mission.

    Attributes
    ----------
    names : tuple of str
        AUV names, in fleet order.
    obstacle_names : tuple of str
        Dynamic obstacle names.
    global_paths : list of ndarray (S_i, 3)
        The global path each AUV started with [m].
    executed_paths : list of ndarray (T_i, 3)
        Each AUV's executed track up to its arrival (or the end) [m].
    executed_times : list of ndarray (T_i,)
        Times of ``executed_paths`` [s].
    segmentation_points : list of ndarray (K_i, 3)
        The local goals of each AUV's route in force at the end of the mission: its global
        path's, or after a re-plan the last re-planned route's [m].
    deviation_markers : list of ndarray (n_i, 3)
        Where each executed path departs from its global path by more than the marker
        threshold (the paper's red balls) [m].
    trace : MissionTrace
    reached : dict str → bool
    arrival_times : dict str → float or None
    collisions : list of Collision
    metrics : dict
        ``min_clearance``, ``min_altitude``, ``min_separation``, ``max_deviation``,
        ``mean_deviation``, ``energy`` (total), ``energy_per_auv``, ``energy_matrix``
        (M × segments of the routes flown, a re-plan's after the earlier route's; ragged
        rows as lists), ``replans``, ``recoveries``, ``steps``,
        ``sim_time``, ``wall_time``.
    events : list of dict
        Logged events in time order: ``{"t", "auv", "event", "detail"}`` with event one of
        ``"recovery"``, ``"replan"``, ``"speed_correction"``, ``"cooperation"``,
        ``"segment"``, ``"arrived"``. A ``"segment"`` event's detail is the index of the
        local goal now pursued on the route in force, so a re-plan starts it again at 0.
    """

    names: tuple[str, ...]
    obstacle_names: tuple[str, ...]
    global_paths: list[np.ndarray]
    executed_paths: list[np.ndarray]
    executed_times: list[np.ndarray]
    segmentation_points: list[np.ndarray]
    deviation_markers: list[np.ndarray]
    trace: MissionTrace
    reached: dict[str, bool]
    arrival_times: dict[str, float | None]
    collisions: list[Collision]
    metrics: dict[str, Any]
    events: list[dict[str, Any]] = field(default_factory=list)

    @property
    def success(self) -> bool:
        """Every AUV reached its goal and the independent check found no collision."""
        return all(self.reached.values()) and not self.collisions
