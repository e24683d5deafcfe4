"""The blend of the prediction–correction: x = α · x̂_ARIMA + (1 − α) · x_prior (§3.1.3, §4.3).

Two priors are used, as the paper's §3.1.3 and §4.3 write them (Table 1: α = 0.7):

- for a moving obstacle (§4.3) the prior is the noise-free Newtonian model of §2.2.2
  rolled forward from the last observed state
  (:func:`~auvfleet.mission.prediction.physics.physics_rollout`), or constant velocity
  when the model is not known; the blended *velocity* is integrated to positions
  (:func:`predict_obstacles`);
- for the environment state E(t) = [ρ_obs, ‖c‖, H] (§3.1.3, used by IMOPSO's
  re-planning) the prior is the last observation x_obs
  (:func:`predict_environment_state`).
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import numba
import numpy as np

from auvfleet.mission.prediction.forecaster import ArimaForecaster
from auvfleet.mission.prediction.physics import PhysicsPrior

__all__ = [
    "EnvironmentForecast",
    "ObstaclePrediction",
    "environment_state",
    "predict_environment_state",
    "predict_obstacles",
]


# --------------------------------------------------------------------------------------
# Obstacles
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ObstaclePrediction:
    """Predicted obstacle motion over the horizon t_last + h·Δt, h = 1 … steps.

    Attributes
    ----------
    t : ndarray, shape (steps,)
        Time after the last history row [s].
    positions, velocities : ndarray, shape (steps, N, 3)
        Blended prediction [m], [m/s].
    position_std : ndarray, shape (steps, N)
        Standard deviation σ [m] of an isotropic Gaussian position error, per axis.
    velocity_std : ndarray, shape (steps, N, 3)
        ARIMA forecast standard error of each velocity component [m/s].
    methods : tuple of tuple of str
        Per obstacle, how each velocity component was forecast (:data:`FORECAST_METHODS`).
    """

    t: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    position_std: np.ndarray
    velocity_std: np.ndarray
    methods: tuple[tuple[str, ...], ...]


def predict_obstacles(
    history_positions,
    history_velocities,
    dt: float,
    steps: int,
    physics_model: PhysicsPrior | None = None,
    alpha: float = 0.7,
    forecaster: ArimaForecaster | None = None,
    *,
    keys: Sequence[Hashable] | None = None,
    position_noise: float = 0.0,
    joint_key: Hashable | None = None,
    max_gap: int | None = None,
) -> ObstaclePrediction:
    """Predict observed moving obstacles ``steps`` steps ahead (§4.3).

    Each obstacle's velocity is forecast with ARIMA, blended with the prior,

        v_h = α · v̂_ARIMA,h + (1 − α) · v_prior,h      (Table 1: α = 0.7),

    and integrated from the last observed position with the trapezoidal rule
    p_h = p_h−1 + ½·(v_h−1 + v_h)·Δt (v_0 the last observed velocity), which is exact for
    the model of §2.2.2: with α = 0 the positions are those of :func:`physics_rollout`.

    Parameters
    ----------
    history_positions : array_like, shape (T, N, 3)
        Observed positions [m] at a fixed step ``dt``, oldest first; NaN where an obstacle
        was not observed.
    history_velocities : array_like, shape (T, N, 3), or None
        Observed velocities [m/s]; None derives them from the positions by backward
        differences.
    dt : float
        Step of the history and of the prediction [s].
    steps : int
        Horizon in steps (Table 1: T_p = 10).
    physics_model : PhysicsPrior, optional
        The noise-free model and waypoints of the N observed obstacles; None means a
        constant-velocity prior (the last observed velocity).
    alpha : float
        Weight α ∈ [0, 1] of the ARIMA forecast.
    forecaster : ArimaForecaster, optional
        Reuse one forecaster across calls (with the growing histories) to benefit from its
        refit policy; None fits a fresh one (a full fit per component).
    keys : sequence of hashable, optional
        Obstacle identities for the forecaster (default 0 … N−1).
    position_noise : float
        Standard deviation of the last observed position [m] (sensor noise), added in
        quadrature to ``position_std``.
    joint_key : hashable, optional
        Forecast all obstacles' velocity components as ONE series of 3·N columns under this
        key (``keys`` is then unused): each column keeps its own model and the forecasts
        are the same, but one forecaster call replaces N — the cheap way for a simulator
        that observes the same N obstacles every step (NaN where one is out of sight).
    max_gap : int, optional
        An obstacle whose last valid row is more than ``max_gap`` rows old is treated as
        never observed (NaN prediction) instead of being bridged by the prior.

    Returns
    -------
    ObstaclePrediction

    Notes
    -----
    *Uncertainty.* With σ_j the ARIMA standard error of a velocity component at step j,
    the position error of that component after h steps is Δt·(Σ_{j<h} e_j + ½ e_h), which
    has standard deviation at most Δt·(Σ_{j<h} σ_j + ½ σ_h) whatever the correlation of the
    e_j (Minkowski's inequality); forecast errors of an integrated model are strongly
    positively correlated, so the bound is close. The prior has no error model of its own;
    taking its error as large as ARIMA's, the blend's error is again bounded by
    α·σ + (1 − α)·σ = σ, so ``position_std`` uses σ as is. The three components are
    combined into one isotropic σ by their root mean square, which keeps E‖e‖².
    A component without an ARIMA forecast ("empty") uses the prior alone, with σ = 0.

    *Gaps.* An obstacle whose last rows are NaN is bridged from its last valid state with
    the prior (without extra uncertainty), then predicted as above; an obstacle never
    observed gets NaN.
    """
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"alpha must be in [0, 1], got {alpha}")
    P = np.asarray(history_positions, dtype=np.float64)
    if P.ndim != 3 or P.shape[2] != 3:
        raise ValueError(f"history_positions must have shape (T, N, 3), got {P.shape}")
    n = P.shape[1]
    if history_velocities is None:
        V = np.full_like(P, np.nan)
        V[1:] = np.diff(P, axis=0) / dt
    else:
        V = np.asarray(history_velocities, dtype=np.float64)
        if V.shape != P.shape:
            raise ValueError(f"history_velocities shape {V.shape} != positions {P.shape}")
    keys = list(range(n)) if keys is None else list(keys)
    if len(keys) != n:
        raise ValueError(f"keys: expected {n}, got {len(keys)}")
    fc = ArimaForecaster() if forecaster is None else forecaster

    # Last valid state and the gap (rows after it) of each obstacle.
    p_last, gap_p = _last_valid(P)
    if max_gap is not None:
        stale = gap_p > max_gap
        gap_p = np.where(stale, -1, gap_p)
        p_last[stale] = np.nan
    v_last, _ = _last_valid(V)
    v_last = np.where(np.isfinite(v_last), v_last, 0.0)
    gap = np.where(gap_p < 0, 0, gap_p)
    if np.any(gap > 0):  # bridge missing trailing rows with the prior
        g_max = int(gap.max())
        bp, bv = _prior(physics_model, p_last, v_last, dt, g_max)
        rows = np.flatnonzero(gap > 0)
        p_last[rows] = bp[gap[rows] - 1, rows]
        v_last[rows] = bv[gap[rows] - 1, rows]
        physics_model = _advance_targets(physics_model, bp, rows, gap)

    # ARIMA forecast of every velocity component.
    arima = np.empty((steps, n, 3))
    arima_var = np.empty((steps, n, 3))
    methods = []
    if joint_key is not None:
        f = fc.forecast(V.reshape(V.shape[0], 3 * n), steps, key=joint_key)
        arima[:], arima_var[:] = f.mean.reshape(steps, n, 3), f.variance.reshape(steps, n, 3)
        methods = [tuple(f.methods[3 * i : 3 * i + 3]) for i in range(n)]
    for i in range(n if joint_key is None else 0):
        f = fc.forecast(V[:, i, :], steps, key=keys[i])
        arima[:, i], arima_var[:, i] = f.mean, f.variance
        methods.append(f.methods)
    _, v_prior = _prior(physics_model, p_last, v_last, dt, steps)
    # The blend and its integration (compiled: ~15 array passes in numpy): a component
    # without an ARIMA forecast takes the prior; v = α·v_ARIMA + (1 − α)·v_prior; positions
    # by the trapezoidal rule from the last state; σ per component integrated as above.
    v = np.empty((steps, n, 3))
    sigma = np.empty((steps, n, 3))
    positions = np.empty((steps, n, 3))
    position_std = np.empty((steps, n))
    _blend_kernel(
        arima, arima_var, v_prior, v_last, p_last, alpha, dt, position_noise,
        v, sigma, positions, position_std,
    )  # fmt: skip
    never = gap_p < 0
    positions[:, never] = np.nan
    position_std[:, never] = np.nan
    return ObstaclePrediction(
        t=dt * np.arange(1, steps + 1),
        positions=positions,
        velocities=v,
        position_std=position_std,
        velocity_std=sigma,
        methods=tuple(methods),
    )


@numba.njit(cache=True)
def _blend_kernel(
    arima, arima_var, v_prior, v_last, p_last, alpha, dt, noise, v, sigma, pos, pos_std
):  # pragma: no cover - jit
    steps, n = arima.shape[0], arima.shape[1]
    for i in range(n):
        for c in range(3):
            p = p_last[i, c]
            prev = v_last[i, c]
            sum_sig = 0.0
            for h in range(steps):
                a = arima[h, i, c]
                missing = not np.isfinite(a)
                va = v_prior[h, i, c] if missing else a
                var = arima_var[h, i, c]
                sg = 0.0 if (missing or not np.isfinite(var)) else math.sqrt(abs(var))
                vh = alpha * va + (1.0 - alpha) * v_prior[h, i, c]
                p = p + dt * (0.5 * (prev + vh))
                prev = vh
                sum_sig += sg
                v[h, i, c] = vh
                sigma[h, i, c] = sg
                pos[h, i, c] = p
                comp = dt * (sum_sig - 0.5 * sg)
                # The mean of comp² over the 3 components, accumulated.
                pos_std[h, i] = (pos_std[h, i] if c > 0 else 0.0) + comp * comp / 3.0
        for h in range(steps):
            pos_std[h, i] = math.sqrt(noise * noise + pos_std[h, i])


def _last_valid(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Last row (N, 3) where each obstacle's 3 values are finite, and how many rows after it.

    The gap is −1 (and the row NaN) for an obstacle with no valid row. Scans back from the
    end (compiled), so the cost is the gap, not the history's length.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    out = np.full((x.shape[1], 3), np.nan)
    gap = np.full(x.shape[1], -1, dtype=np.int64)
    _last_valid_kernel(x, out, gap)
    return out, gap


@numba.njit(cache=True)
def _last_valid_kernel(x, out, gap):  # pragma: no cover - jit
    n_rows, n = x.shape[0], x.shape[1]
    for i in range(n):
        for r in range(n_rows - 1, -1, -1):
            if np.isfinite(x[r, i, 0]) and np.isfinite(x[r, i, 1]) and np.isfinite(x[r, i, 2]):
                out[i, 0], out[i, 1], out[i, 2] = x[r, i, 0], x[r, i, 1], x[r, i, 2]
                gap[i] = n_rows - 1 - r
                break


def _prior(prior: PhysicsPrior | None, p, v, dt: float, steps: int):
    """Prior rollout (steps, N, 3): physics, or constant velocity when ``prior`` is None."""
    if prior is not None:
        return prior.rollout(p, v, dt, steps)
    h = dt * np.arange(1, steps + 1)[:, None, None]
    return p[None] + h * v[None], np.broadcast_to(v, (steps, *v.shape)).copy()


def _advance_targets(prior: PhysicsPrior | None, bridge_p, rows, gap) -> PhysicsPrior | None:
    """The prior with waypoint indices advanced along a bridged gap."""
    if prior is None or prior.radii is None:
        return prior
    wps = np.asarray(prior.waypoints)
    if wps.ndim == 2:
        return prior
    n, k = wps.shape[:2]
    tgt = np.zeros(n, np.int64) if prior.targets is None else np.array(prior.targets, np.int64)
    counts = np.full(n, k) if prior.waypoint_counts is None else prior.waypoint_counts
    radii = np.asarray(prior.radii)
    for i in rows:  # few obstacles, short gaps: replay the switching rule
        for s in range(gap[i]):
            if np.linalg.norm(wps[i, tgt[i]] - bridge_p[s, i]) < radii[i]:
                tgt[i] = (tgt[i] + 1) % counts[i]
    return PhysicsPrior(prior.model, wps, tgt, prior.waypoint_counts, prior.radii)


# --------------------------------------------------------------------------------------
# Environment state
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class EnvironmentForecast:
    """Forecast of the environment state E = [ρ_obs, ‖c‖, H] (§3.1.3).

    Attributes
    ----------
    mean : ndarray, shape (steps, 3)
        Blended forecast α·x̂ + (1 − α)·x_obs: density [–], current speed [m/s], seabed
        height [m]; ρ_obs is clipped to [0, 1] and ‖c‖ to ≥ 0.
    std : ndarray, shape (steps, 3)
        ARIMA forecast standard error (the bound argued in :func:`predict_obstacles`).
    arima : ndarray, shape (steps, 3)
        The ARIMA forecast x̂ alone.
    last_observation : ndarray, shape (3,)
        x_obs, the last valid value of each component.
    methods : tuple of str
        How each component was forecast (:data:`FORECAST_METHODS`).
    """

    mean: np.ndarray
    std: np.ndarray
    arima: np.ndarray
    last_observation: np.ndarray
    methods: tuple[str, ...]


def environment_state(environment, points, t=0.0, dynamic_positions=None) -> np.ndarray:
    """E = [ρ_obs, ‖c‖, H] at ``points`` (..., 3) and time(s) ``t`` [s], shape (..., 3).

    ρ_obs is the local density defined in docs/model.md (with the moving obstacles at
    ``dynamic_positions`` (N, 3) when given), ‖c‖ the current speed [m/s] and H the seabed
    height [m] below each point. ``environment`` is an
    :class:`auvfleet.environment.environment.Environment`.
    """
    p = np.asarray(points, dtype=np.float64)
    rho = environment.density(p, dynamic_positions)
    speed = np.linalg.norm(environment.current(p, t), axis=-1)
    return np.stack([rho, speed, environment.seabed(p)], axis=-1)


def predict_environment_state(
    history,
    steps: int,
    alpha: float = 0.7,
    forecaster: ArimaForecaster | None = None,
    *,
    key: Hashable = "environment",
) -> EnvironmentForecast:
    """Forecast E(t) = [ρ_obs, ‖c‖, H] and correct it towards the last observation.

    x_h = α · x̂_h + (1 − α) · x_obs (§3.1.3, Table 1: α = 0.7), where x̂ is the
    ARIMA forecast of each component and x_obs its last valid observation.

    Parameters
    ----------
    history : array_like, shape (T, 3)
        E sampled at a fixed step along a path or at a point over time (see
        :func:`environment_state`), oldest first; NaN = missing.
    steps : int
        Horizon in samples (Table 1: T_p = 10).
    alpha : float
        Weight of the ARIMA forecast, in [0, 1].
    forecaster : ArimaForecaster, optional
        Reuse across calls for its refit policy; None fits a fresh one.
    key : hashable
        The forecaster key of this series.

    Returns
    -------
    EnvironmentForecast
    """
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"alpha must be in [0, 1], got {alpha}")
    x = np.asarray(history, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"history must have shape (T, 3), got {x.shape}")
    fc = ArimaForecaster() if forecaster is None else forecaster
    f = fc.forecast(x, steps, key=key)
    last = np.full(3, np.nan)
    for j in range(3):
        valid = x[np.isfinite(x[:, j]), j]
        if valid.size:
            last[j] = valid[-1]
    arima = np.where(np.isfinite(f.mean), f.mean, last)
    mean = alpha * arima + (1.0 - alpha) * last
    mean[:, 0] = np.clip(mean[:, 0], 0.0, 1.0)
    mean[:, 1] = np.maximum(mean[:, 1], 0.0)
    return EnvironmentForecast(mean, f.std, f.mean, last, f.methods)
