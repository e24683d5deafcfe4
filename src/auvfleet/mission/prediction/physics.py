"""The physics prior of the obstacle prediction: the noise-free model of §2.2.2.

For a moving obstacle the prior of the blend
(:func:`~auvfleet.mission.prediction.blend.predict_obstacles`) is the obstacle model of
§2.2.2 without its noise terms, rolled forward from the last observed state, vectorised
over obstacles in one compiled loop (:func:`physics_rollout`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np

from auvfleet.environment.dynamic import DynamicModel, DynamicObstacles

__all__ = ["PhysicsPrior", "physics_rollout"]


@dataclass(frozen=True)
class PhysicsPrior:
    """What the noise-free obstacle model of §2.2.2 needs to roll observed obstacles on.

    Parameters
    ----------
    model : DynamicModel
        Tendency gain κ, damping γ and damping law (the noise terms are ignored).
    waypoints : ndarray, shape (N, 3) or (N, K, 3)
        Each obstacle's current goal [m], or its whole waypoint list.
    targets : ndarray of int, shape (N,), optional
        Index of the current waypoint in each list (with (N, K, 3) waypoints; default 0).
    waypoint_counts : ndarray of int, shape (N,), optional
        Length of each list (lists are padded to K; default K).
    radii : ndarray, shape (N,), optional
        Obstacle radii [m]. When given, an obstacle that comes within its radius of its
        goal takes the next waypoint, cyclically, as in :meth:`DynamicObstacles.step`.
    """

    model: DynamicModel
    waypoints: np.ndarray
    targets: np.ndarray | None = None
    waypoint_counts: np.ndarray | None = None
    radii: np.ndarray | None = None

    @classmethod
    def from_obstacles(
        cls, obstacles: DynamicObstacles, targets, index: Sequence[int] | None = None
    ) -> PhysicsPrior:
        """The prior of ``obstacles`` with current waypoint indices ``targets`` (N_all,).

        ``index`` selects the observed obstacles (in the order of the histories).
        """
        sel = np.arange(len(obstacles)) if index is None else np.asarray(index, dtype=int)
        return cls(
            obstacles.model,
            obstacles.waypoints[sel],
            np.asarray(targets, dtype=np.int64)[sel],
            obstacles.waypoint_counts[sel],
            obstacles.radii[sel],
        )

    def rollout(self, positions, velocities, dt: float, steps: int):
        """:func:`physics_rollout` of this prior from ``positions``, ``velocities`` (N, 3)."""
        return physics_rollout(
            positions,
            velocities,
            self.model,
            self.waypoints,
            dt,
            steps,
            targets=self.targets,
            waypoint_counts=self.waypoint_counts,
            radii=self.radii,
        )


def physics_rollout(
    positions,
    velocities,
    model: DynamicModel,
    waypoints,
    dt: float,
    steps: int,
    *,
    targets=None,
    waypoint_counts=None,
    radii=None,
) -> tuple[np.ndarray, np.ndarray]:
    """Roll the noise-free obstacle model of §2.2.2 forward, vectorised over obstacles.

    With every noise term zero::

        a       = κ·(p_end − p)/‖p_end − p‖ − damping(v)
        v(t+Δt) = v + a·Δt
        p(t+Δt) = p + v·Δt + ½·a·Δt²

    damping(v) = γ·v (linear) or γ·‖v‖·v (quadratic), as :class:`DynamicObstacles`.

    Parameters
    ----------
    positions, velocities : array_like, shape (N, 3)
        Last observed state [m], [m/s].
    model : DynamicModel
    waypoints : array_like, shape (N, 3) or (N, K, 3)
        Current goal of each obstacle, or each obstacle's waypoint list [m].
    dt : float
        Step [s].
    steps : int
        Number of steps.
    targets, waypoint_counts, radii : array_like, shape (N,), optional
        See :class:`PhysicsPrior`; without ``radii`` the goal never changes.

    Returns
    -------
    positions, velocities : ndarray, shape (steps, N, 3)
        State after 1 … ``steps`` steps.

    Notes
    -----
    The terrain, surface and box clamps of :class:`DynamicObstacles` are not applied
    here: :class:`~auvfleet.mission.tracking.ObstacleTracker` applies them to the blended
    forecast (:meth:`DynamicObstacles.keep_inside`), which an obstacle sliding up rising
    ground needs.
    """
    p = np.asarray(positions, dtype=np.float64).reshape(-1, 3).copy()
    v = np.asarray(velocities, dtype=np.float64).reshape(-1, 3).copy()
    n = p.shape[0]
    wps = np.asarray(waypoints, dtype=np.float64)
    if wps.ndim == 2:
        wps = wps[:, None, :]
    if wps.shape != (n, wps.shape[1], 3):
        raise ValueError(f"waypoints: expected (N, 3) or (N, K, 3) with N = {n}, got {wps.shape}")
    k = wps.shape[1]
    tgt = np.zeros(n, np.int64) if targets is None else np.asarray(targets, np.int64).copy()
    counts = np.full(n, k) if waypoint_counts is None else np.asarray(waypoint_counts, np.int64)
    r = np.full(n, -np.inf) if radii is None else np.asarray(radii, np.float64).reshape(n)
    if model.damping_model not in ("linear", "quadratic"):
        raise ValueError(f"damping_model: unknown model {model.damping_model!r}")
    out_p = np.empty((steps, n, 3))
    out_v = np.empty((steps, n, 3))
    _physics_rollout_kernel(
        p,
        v,
        np.ascontiguousarray(wps),
        tgt,
        np.ascontiguousarray(counts, dtype=np.int64),
        r,
        float(model.tendency_gain),
        float(model.damping),
        model.damping_model == "quadratic",
        float(dt),
        out_p,
        out_v,
    )
    return out_p, out_v


@numba.njit(cache=True)
def _physics_rollout_kernel(
    p, v, wps, tgt, counts, radii, gain, damping, quadratic, dt, out_p, out_v
):  # pragma: no cover - jit
    # The arithmetic of model_acceleration and DynamicObstacles.step without noise, one
    # compiled loop (the numpy version cost ~0.5 ms per call in the mission loop).
    steps, n = out_p.shape[0], out_p.shape[1]
    for i in range(n):
        px, py, pz = p[i, 0], p[i, 1], p[i, 2]
        vx, vy, vz = v[i, 0], v[i, 1], v[i, 2]
        k = tgt[i]
        for s in range(steps):
            gx, gy, gz = wps[i, k, 0], wps[i, k, 1], wps[i, k, 2]
            dx, dy, dz = gx - px, gy - py, gz - pz
            inv = 1.0 / max(math.sqrt(dx * dx + dy * dy + dz * dz), 1e-12)
            scale = damping * math.sqrt(vx * vx + vy * vy + vz * vz) if quadratic else damping
            ax = gain * dx * inv - scale * vx
            ay = gain * dy * inv - scale * vy
            az = gain * dz * inv - scale * vz
            px = px + vx * dt + 0.5 * ax * dt * dt
            py = py + vy * dt + 0.5 * ay * dt * dt
            pz = pz + vz * dt + 0.5 * az * dt * dt
            vx = vx + ax * dt
            vy = vy + ay * dt
            vz = vz + az * dt
            ex, ey, ez = gx - px, gy - py, gz - pz
            if math.sqrt(ex * ex + ey * ey + ez * ez) < radii[i]:
                k = (k + 1) % counts[i]
            out_p[s, i, 0], out_p[s, i, 1], out_p[s, i, 2] = px, py, pz
            out_v[s, i, 0], out_v[s, i, 1], out_v[s, i, 2] = vx, vy, vz
