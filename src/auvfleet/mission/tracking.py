"""Sensing and prediction of the moving obstacles for the fleet (Sun & Lv 2025 §4.3).

Every step each active AUV senses the obstacles within its sensing range; neighbours
share what they see, and (decision) the fleet pools its observations into one history —
the AUVs of the default scenarios stay within d_com of one another most of the time, and
a pooled history gives each obstacle one ARIMA model instead of one per observer.
Observations carry Gaussian noise (position and velocity, drawn from the mission's
generator). The prediction is :func:`~auvfleet.mission.prediction.predict_obstacles`:
ARIMA on the observed velocities (refitted every ``refit_every`` steps, the fitted model
applied in between), blended with the noise-free physics prior.
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np

from auvfleet.environment.dynamic import DynamicObstacles, ObstacleState
from auvfleet.mission.dwa import Hazards
from auvfleet.mission.prediction import ArimaForecaster, PhysicsPrior, predict_obstacles
from auvfleet.planning.moving import PredictedObstacles

__all__ = ["ObstacleTracker"]


class ObstacleTracker:
    """Pooled observation history and per-step prediction of the moving obstacles.

    Parameters
    ----------
    obstacles : DynamicObstacles
    dt : float
        Step [s].
    horizon : int
        Prediction steps T_p.
    alpha : float
        Weight of the ARIMA forecast in the blend.
    position_noise, velocity_noise : float
        Sensor noise standard deviations [m], [m/s].
    refit_every : int
        Steps between ARIMA refits.
    memory : float
        An obstacle unseen for longer than this is no longer predicted [s].
    history : int
        Rows kept for the forecaster.
    fit_method : str
        ARIMA estimation method for windows without gaps (see :class:`ArimaForecaster`).
    """

    def __init__(
        self,
        obstacles: DynamicObstacles,
        dt: float,
        horizon: int,
        *,
        alpha: float = 0.7,
        position_noise: float = 0.1,
        velocity_noise: float = 0.05,
        refit_every: int = 40,
        memory: float = 10.0,
        history: int = 120,
        fit_method: str = "hannan_rissanen",
    ):
        self.obstacles = obstacles
        self.dt = float(dt)
        self.horizon = int(horizon)
        self.alpha = float(alpha)
        self.position_noise = float(position_noise)
        self.velocity_noise = float(velocity_noise)
        self.memory_steps = max(1, round(memory / dt))
        self.history = int(history)
        # Hannan–Rissanen fits of the pure AR order (1, 1, 0) cost a third of the exact MLE
        # (ArimaForecaster's notes); windows with gaps fall back to the state-space MLE.
        self.forecaster = ArimaForecaster(
            refit_every=refit_every, max_history=history, fit_method=fit_method
        )
        n = len(obstacles)
        # Append-only histories in buffers that double when full (a list stacked every
        # step cost O(T) per step).
        self._pos = np.full((64, n, 3), np.nan)
        self._vel = np.full((64, n, 3), np.nan)
        self._rows = 0
        self._last_seen = np.full(n, -(10**9), dtype=np.int64)
        self._step = -1

    def observe(
        self, state: ObstacleState, auv_positions, ranges, rng: np.random.Generator
    ) -> np.ndarray:
        """Record one step of observations; returns which obstacles were seen (N,)."""
        self._step += 1
        n = len(self.obstacles)
        noise = rng.standard_normal((2, n, 3))
        a = np.asarray(auv_positions, dtype=np.float64).reshape(-1, 3)
        r = np.asarray(ranges, dtype=np.float64).reshape(-1)
        if n == 0:
            return np.zeros(0, bool)
        d = np.linalg.norm(state.positions[None] - a[:, None], axis=-1)  # (M, N)
        seen = (d <= r[:, None]).any(axis=0) if a.size else np.zeros(n, bool)
        p = np.where(seen[:, None], state.positions + self.position_noise * noise[0], np.nan)
        v = np.where(seen[:, None], state.velocities + self.velocity_noise * noise[1], np.nan)
        if self._rows == self._pos.shape[0]:
            grow = np.full_like(self._pos, np.nan)
            self._pos = np.concatenate([self._pos, grow])
            self._vel = np.concatenate([self._vel, grow.copy()])
        self._pos[self._rows] = p
        self._vel[self._rows] = v
        self._rows += 1
        self._last_seen[seen] = self._step
        return seen

    @property
    def observed_positions(self) -> np.ndarray:
        """(T, N, 3) noisy observed positions so far [m] (NaN where unseen)."""
        return self._pos[: self._rows]

    @property
    def observed_velocities(self) -> np.ndarray:
        """(T, N, 3) noisy observed velocities so far [m/s] (NaN where unseen)."""
        return self._vel[: self._rows]

    def predict(self, state: ObstacleState) -> Hazards:
        """Predicted obstacles over the horizon from the observations so far.

        ``state`` supplies only what the physics prior assumes known: each obstacle's
        current waypoint (the model and waypoint lists are the scenario's).
        """
        n = len(self.obstacles)
        if n == 0 or self._rows == 0:
            return Hazards.none(self.horizon)
        pred = self._predict(state, self.horizon)
        if pred is None:
            return Hazards(
                np.full((self.horizon, n, 3), np.nan),
                np.full((self.horizon, n), np.nan),
                self.obstacles.radii,
                np.full((n, 3), np.nan),
            )
        # max_gap = the memory: obstacles not seen lately are already NaN (not hazards).
        positions, std = pred.positions, pred.position_std
        # The estimate of "now": one step back from the first predicted position.
        now = positions[0] - pred.velocities[0] * self.dt
        return Hazards(positions, std, self.obstacles.radii, now)

    def forecast(
        self, state: ObstacleState, steps: int, *, margin: float, alpha: float
    ) -> PredictedObstacles | None:
        """The obstacles predicted ``steps`` steps ahead, for a re-plan (None when none is
        observed lately): the same ARIMA + physics blend as :meth:`predict`, over a
        longer horizon, with the last observation as the correction's x_obs."""
        if len(self.obstacles) == 0 or self._rows == 0:
            return None
        pred = self._predict(state, int(steps))
        if pred is None:
            return None
        now = pred.positions[0] - pred.velocities[0] * self.dt
        return PredictedObstacles(
            dt=self.dt,
            centres=pred.positions,
            spread=np.nan_to_num(pred.position_std, nan=0.0),
            radii=self.obstacles.radii,
            observed=now,
            margin=float(margin),
            alpha=float(alpha),
            names=tuple(self.obstacles.names),
        )

    def _predict(self, state: ObstacleState, steps: int):
        """:func:`predict_obstacles` over ``steps`` steps, or None if no obstacle was seen
        within the memory."""
        recent = (self._step - self._last_seen) <= self.memory_steps
        if not recent.any():
            return None
        # All obstacles as one series (append-only, one forecaster call).
        hp = self._pos[: self._rows]
        hv = self._vel[: self._rows]
        prior = PhysicsPrior.from_obstacles(self.obstacles, state.targets)
        with warnings.catch_warnings():
            # statsmodels' fits on short noisy windows divide by zero in their diagnostics
            # (numerical, not a failure: failed fits are caught and counted).
            warnings.simplefilter("ignore", RuntimeWarning)
            pred = predict_obstacles(
                hp,
                hv,
                self.dt,
                steps,
                physics_model=prior,
                alpha=self.alpha,
                forecaster=self.forecaster,
                position_noise=self.position_noise,
                joint_key="obstacles",
                max_gap=self.memory_steps,
            )
        # Where the obstacle model keeps the spheres (above the floor, in the box): the
        # blend knows the model's pull and damping, not its clamps.
        return replace(pred, positions=self.obstacles.keep_inside(pred.positions))
