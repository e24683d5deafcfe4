"""The trace recorder of a mission: one row per control period, the trajectories at the end.

:class:`TraceRecorder` keeps what the fleet simulation (:mod:`auvfleet.mission.fleet`)
hands it at every sample time — the AUVs' poses and speeds, which are under way, the true
obstacle positions, the dynamic safety distance and the local goal pursued — and turns
the rows into the :class:`~auvfleet.mission.result.MissionTrace` and each AUV's executed
track.
"""

from __future__ import annotations

import numpy as np

from auvfleet.mission.result import MissionTrace

__all__ = ["TraceRecorder"]


class TraceRecorder:
    """Rows of the fleet's state, one per sample time t_k = k·Δt, in time order."""

    def __init__(self):
        self._t: list[float] = []
        self._positions: list[np.ndarray] = []
        self._headings: list[list[float]] = []
        self._speeds: list[list[float]] = []
        self._active: list[np.ndarray] = []
        self._obstacles: list[np.ndarray] = []
        self._d_safe: list[np.ndarray] = []
        self._segments: list[list[int]] = []

    def __len__(self) -> int:
        return len(self._t)

    def record(
        self,
        t: float,
        positions: np.ndarray,
        headings,
        speeds,
        active: np.ndarray,
        obstacle_positions: np.ndarray,
        d_safe_dynamic: np.ndarray,
        segments,
    ) -> None:
        """Add the row of time ``t`` [s].

        Parameters
        ----------
        t : float
        positions : ndarray, shape (M, 3)
            AUV positions [m].
        headings, speeds : sequence of float, length M
            Yaw [rad] and speed through the water [m/s].
        active : ndarray of bool, shape (M,)
            Which AUVs are under way (not yet arrived).
        obstacle_positions : ndarray, shape (N, 3)
            True positions of the moving obstacles [m] (copied).
        d_safe_dynamic : ndarray, shape (M,)
            The dynamic safety distance in force [m] (copied).
        segments : sequence of int, length M
            The local goal each AUV pursues.
        """
        self._t.append(t)
        self._positions.append(positions)
        self._headings.append(list(headings))
        self._speeds.append(list(speeds))
        self._active.append(active)
        self._obstacles.append(np.array(obstacle_positions, copy=True))
        self._d_safe.append(np.array(d_safe_dynamic, copy=True))
        self._segments.append(list(segments))

    @property
    def times(self) -> np.ndarray:
        """(T,) sample times so far [s]."""
        return np.asarray(self._t)

    @property
    def positions(self) -> np.ndarray:
        """(T, M, 3) AUV positions so far [m]."""
        return np.asarray(self._positions)

    @property
    def active(self) -> np.ndarray:
        """(T, M) which AUVs were under way at each sample."""
        return np.asarray(self._active)

    def obstacle_positions(self, n_obstacles: int) -> np.ndarray:
        """(T, N, 3) true obstacle positions so far [m]."""
        return np.asarray(self._obstacles).reshape(len(self._t), n_obstacles, 3)

    def trace(self, env, radii: np.ndarray) -> MissionTrace:
        """The :class:`MissionTrace` of the rows so far, with the least separation and the
        clearances computed in ``env`` against obstacles of radii ``radii`` (N,) [m]."""
        positions = self.positions
        obstacle_positions = self.obstacle_positions(len(radii))
        return MissionTrace(
            t=self.times,
            positions=positions,
            headings=np.asarray(self._headings),
            speeds=np.asarray(self._speeds),
            active=self.active,
            obstacle_positions=obstacle_positions,
            separation=_least_separation(positions),
            clearance=_clearance_trace(env, positions, obstacle_positions, radii),
            d_safe_dynamic=np.asarray(self._d_safe),
            segment=np.asarray(self._segments, dtype=np.int64),
        )

    def executed(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Each AUV's executed track up to the sample after its last one under way (its
        arrival), or to the end: times (T_i,) [s] and positions (T_i, 3) [m]."""
        T = self.times
        positions = self.positions
        active = self.active
        times, tracks = [], []
        for m in range(positions.shape[1]):
            last = int(np.flatnonzero(active[:, m])[-1]) + 1 if active[:, m].any() else 0
            last = min(last, T.size - 1)
            times.append(T[: last + 1])
            tracks.append(positions[: last + 1, m])
        return times, tracks


def _least_separation(positions: np.ndarray) -> np.ndarray:
    """(T,) least distance between two AUVs at each step (an arrived AUV holds its goal)."""
    M = positions.shape[1]
    if M < 2:
        return np.full(positions.shape[0], np.inf)
    d = np.linalg.norm(positions[:, :, None] - positions[:, None], axis=-1)
    d[:, np.arange(M), np.arange(M)] = np.inf
    return d.min(axis=(1, 2))


def _clearance_trace(env, positions, obstacle_positions, radii) -> np.ndarray:
    """(T, M) least distance to solids, seabed and moving-obstacle surfaces [m]."""
    c = np.minimum(env.clearance(positions), env.altitude(positions))
    if radii.size:
        d = np.linalg.norm(positions[:, :, None] - obstacle_positions[:, None], axis=-1) - radii
        c = np.minimum(c, d.min(axis=-1))
    return c
