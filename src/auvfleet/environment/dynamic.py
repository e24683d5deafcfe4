"""Moving obstacles: spheres driven by the Newtonian model of Sun & Lv 2025 §2.2.2.

For obstacle i with position p, velocity v and current waypoint p_end::

    a        = κ·(p_end − p)/‖p_end − p‖ − damping(v) + ξ_a,   ξ_a ~ N(0, diag(var_a))
    v(t+Δt)  = v + a·Δt + σ_v·N_v
    p(t+Δt)  = p + v·Δt + ½·a·Δt² + σ_p·N_p

with damping(v) = γ·v (linear, default) or γ·‖v‖·v (quadratic drag, γ = ½ C_d ρ A).
Decisions (documented in docs/model.md, docs/decisions.md and here):

- an obstacle that comes within its radius of its waypoint takes the next one of its own
  list, cyclically, so it keeps moving for the whole mission;
- the *bottom* of the sphere keeps Δh_safe above the floor (the higher of the base terrain
  and the seabed), i.e. the centre keeps z ≥ floor + R + Δh_safe, which implies the
  paper's z ≥ H_base + Δh_safe; the sphere also stays inside the domain box and below the
  surface. A clamped coordinate loses the velocity component that pushed it out.
- the noise is per step as the paper writes it (it is not rescaled with Δt).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DynamicModel:
    """Parameters shared by all moving obstacles (§2.2.2). Units in the field names."""

    tendency_gain: float = 0.3  # κ [m/s²]
    damping: float = 0.2  # γ [1/s] (linear) or [1/m] (quadratic)
    damping_model: str = "linear"
    accel_noise_var: tuple[float, float, float] = (0.2, 0.2, 0.1)  # [m²/s⁴]
    velocity_noise: float = 0.02  # σ_v [m/s]
    position_noise: float = 0.01  # σ_p [m]
    terrain_margin: float = 2.0  # Δh_safe [m]


@dataclass(frozen=True)
class ObstacleState:
    """Positions (N, 3) [m], velocities (N, 3) [m/s] and current waypoint indices (N,)."""

    positions: np.ndarray
    velocities: np.ndarray
    targets: np.ndarray


@dataclass(frozen=True)
class ObstacleTrack:
    """A simulated run: times (T,) [s], positions and velocities (T, N, 3)."""

    t: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray


def model_acceleration(
    model: DynamicModel, positions: np.ndarray, velocities: np.ndarray, goals: np.ndarray
) -> np.ndarray:
    """The noise-free acceleration of §2.2.2, (N, 3) [m/s²]: pull towards the goal
    minus damping. The stochastic step adds ξ_a to it; predictors use it as it is."""
    to_goal = goals - positions
    dist = np.linalg.norm(to_goal, axis=1, keepdims=True)
    direction = to_goal / np.maximum(dist, 1e-12)
    if model.damping_model == "linear":
        drag = model.damping * velocities
    else:
        drag = model.damping * np.linalg.norm(velocities, axis=1, keepdims=True) * velocities
    return model.tendency_gain * direction - drag


class DynamicObstacles:
    """A set of moving spheres stepped together, vectorised over obstacles.

    Parameters
    ----------
    names : sequence of str
    radii : array_like, shape (N,)
        Sphere radii R_obs [m].
    starts, velocities : array_like, shape (N, 3)
        Initial positions [m] and velocities [m/s].
    waypoints : sequence of array_like, each (K_i, 3)
        The goals each obstacle cycles through [m].
    model : DynamicModel
    floor : callable
        ``floor(xy) -> z`` [m], the height the spheres keep above (vectorised).
    bounds : array_like, shape (3, 2)
        Domain box [[x_min, x_max], [y_min, y_max], [z_min, z_max]] [m].
    """

    def __init__(
        self,
        names: Sequence[str],
        radii,
        starts,
        velocities,
        waypoints: Sequence,
        model: DynamicModel,
        floor: Callable[[np.ndarray], np.ndarray],
        bounds,
    ):
        self.names = tuple(names)
        n = len(self.names)
        self.radii = np.asarray(radii, dtype=np.float64).reshape(n)
        self.starts = np.asarray(starts, dtype=np.float64).reshape(n, 3)
        self.start_velocities = np.asarray(velocities, dtype=np.float64).reshape(n, 3)
        self.model = model
        self.floor = floor
        self.bounds = np.asarray(bounds, dtype=np.float64)
        counts = [len(w) for w in waypoints]
        self.waypoint_counts = np.asarray(counts, dtype=np.int64).reshape(n)
        k = max(counts, default=1)
        self.waypoints = np.zeros((n, k, 3))
        for i, w in enumerate(waypoints):
            self.waypoints[i, : len(w)] = np.asarray(w, dtype=np.float64)
        if self.model.damping_model not in ("linear", "quadratic"):
            raise ValueError(f"damping_model: unknown model {self.model.damping_model!r}")

    def __len__(self) -> int:
        return len(self.names)

    def initial_state(self) -> ObstacleState:
        """The state at t = 0, with each obstacle heading for its first waypoint."""
        n = len(self)
        return ObstacleState(
            self._clamp(self.starts.copy(), self.start_velocities.copy())[0],
            self.start_velocities.copy(),
            np.zeros(n, dtype=np.int64),
        )

    def step(self, state: ObstacleState, dt: float, rng: np.random.Generator) -> ObstacleState:
        """Advance every obstacle by ``dt`` [s]; all noise comes from ``rng``."""
        n = len(self)
        if n == 0:
            return state
        m = self.model
        p, v = state.positions, state.velocities
        goal = self.waypoints[np.arange(n), state.targets]
        noise = rng.standard_normal((3, n, 3))
        a = model_acceleration(m, p, v, goal) + np.sqrt(m.accel_noise_var) * noise[0]
        v_new = v + a * dt + m.velocity_noise * noise[1]
        p_new = p + v * dt + 0.5 * a * dt * dt + m.position_noise * noise[2]
        p_new, v_new = self._clamp(p_new, v_new)
        # Waypoint cycling: within one radius of the goal, take the next waypoint.
        reached = np.linalg.norm(goal - p_new, axis=1) < self.radii
        targets = np.where(reached, (state.targets + 1) % self.waypoint_counts, state.targets)
        return ObstacleState(p_new, v_new, targets)

    def _clamp(self, p: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Keep the spheres in the box, below the surface and above the floor."""
        kept = self.keep_inside(p)
        below, above = kept > p, kept < p
        # A clamped coordinate loses the velocity component that drove it out.
        v = np.where((below & (v < 0)) | (above & (v > 0)), 0.0, v)
        return kept, v

    def keep_inside(self, centres) -> np.ndarray:
        """Centres (..., N, 3) [m] moved to where the model keeps the spheres: inside the
        box by a radius, below the surface, and z ≥ floor(x, y) + R + Δh_safe. NaN centres
        (unobserved) stay NaN.

        The simulator applies it at every step, and the mission's forecasts too: an
        obstacle that meets rising ground slides up it (in a canyon scene at ~4 m/s, its
        velocity's z still 0), which a forecast without the floor did not foresee.
        """
        p = np.asarray(centres, dtype=np.float64)
        r = self.radii[:, None]
        lo = np.broadcast_to(self.bounds[:, 0] + r, p.shape).copy()
        hi = np.broadcast_to(self.bounds[:, 1] - r, p.shape)
        finite = np.isfinite(p[..., 0])
        ground = np.full(p.shape[:-1], -np.inf)
        if finite.any():
            ground[finite] = self.floor(p[finite][:, :2])
        lo[..., 2] = np.maximum(lo[..., 2], ground + self.radii + self.model.terrain_margin)
        return np.where(p < lo, lo, np.where(p > hi, hi, p))

    def simulate(self, duration: float, dt: float, rng: np.random.Generator) -> ObstacleTrack:
        """Step from the initial state for ``duration`` [s] at ``dt`` [s]."""
        steps = int(np.ceil(duration / dt - 1e-9))
        state = self.initial_state()
        n = len(self)
        positions = np.empty((steps + 1, n, 3))
        velocities = np.empty((steps + 1, n, 3))
        positions[0], velocities[0] = state.positions, state.velocities
        for k in range(steps):
            state = self.step(state, dt, rng)
            positions[k + 1], velocities[k + 1] = state.positions, state.velocities
        return ObstacleTrack(np.arange(steps + 1) * dt, positions, velocities)
