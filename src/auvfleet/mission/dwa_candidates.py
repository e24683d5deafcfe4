"""The candidate controls one step of the improved DWA rolls out and scores.

:func:`dynamic_window` bounds the controls (v, ω, w) a vehicle can reach within some
steps at its acceleration limits; :func:`step_targets` gives the targets of one decision
of :func:`auvfleet.mission.dwa.dwa_step` in the window of its horizon: a grid
(:func:`sample_controls`), ω spaced by the density-scaled yaw resolution (§4.2), plus the
cruise speed, the reference speed and straight ahead. With the scenarios' limits that
window is the whole control range, so the set repeats from step to step and is cached.
"""

from __future__ import annotations

import functools

import numpy as np

from auvfleet.mission.vehicle import VehicleLimits, VehicleState

__all__ = ["dynamic_window", "sample_controls", "step_targets"]

# The reference speed joins the candidates rounded to this step [m/s] (so the cache sees
# few distinct sets), when it is at least half a step below the cruise speed.
_SPEED_STEP = 0.05


def dynamic_window(state: VehicleState, limits: VehicleLimits, dt: float, steps: int = 1):
    """Controls reachable within ``steps`` steps: (low (3,), high (3,)) of (v, ω, w).

    With ``steps = 1`` this is the paper's dynamic window [v ± a_max·Δt] × [ω ± α_max·Δt]
    × [w ± a_z·Δt] ∩ limits.
    """
    h = dt * steps
    v, om, w = state.speed, state.yaw_rate, state.vertical_speed
    lo = np.array(
        [
            max(0.0, v - limits.max_accel * h),
            max(-limits.max_yaw_rate, om - limits.max_yaw_accel * h),
            max(-limits.max_vertical_speed, w - limits.max_vertical_accel * h),
        ]
    )
    hi = np.array(
        [
            min(limits.max_speed, v + limits.max_accel * h),
            min(limits.max_yaw_rate, om + limits.max_yaw_accel * h),
            min(limits.max_vertical_speed, w + limits.max_vertical_accel * h),
        ]
    )
    return lo, np.maximum(hi, lo)


def sample_controls(
    lo, hi, samples: int, vertical_levels: int, yaw_step: float, extra_speeds=(), extra_yaw=()
) -> np.ndarray:
    """Candidate targets (C, 3): a (v, ω) grid of about ``samples`` points, ω spaced by
    about ``yaw_step`` (at least 3 values), plus the given extra speeds and yaw rates
    (e.g. the cruise speed, the controls in force) where they are inside the window,
    times ``vertical_levels`` levels of w."""
    width = hi[1] - lo[1]
    n_om = int(np.clip(np.ceil(width / max(yaw_step, 1e-9) - 1e-9) + 1, 3, max(samples // 2, 3)))
    # The extras count towards the K samples.
    extra_v = sorted({x for x in extra_speeds if lo[0] <= x <= hi[0]})
    extra_om = sorted({x for x in extra_yaw if lo[1] <= x <= hi[1]})
    n_v = max(2, round(samples / (n_om + len(extra_om))) - len(extra_v))
    v = sorted(set(_grid(lo[0], hi[0], n_v)) | set(extra_v))
    om = sorted(set(_grid(lo[1], hi[1], n_om)) | set(extra_om))
    w = _grid(lo[2], hi[2], vertical_levels) if vertical_levels > 1 else [0.5 * (lo[2] + hi[2])]
    out = np.empty((len(v), len(om), len(w), 3))
    out[..., 0] = np.array(v)[:, None, None]
    out[..., 1] = np.array(om)[None, :, None]
    out[..., 2] = np.array(w)[None, None, :]
    return out.reshape(-1, 3)


def step_targets(
    lo: np.ndarray,
    hi: np.ndarray,
    samples: int,
    vertical_levels: int,
    yaw_step: float,
    cruise_speed: float,
    v_ref: float,
    speed_now: float | None = None,
) -> np.ndarray:
    """The targets (C, 3) of one DWA decision, read-only and shared between steps.

    Parameters
    ----------
    lo, hi : ndarray, shape (3,)
        The window of (v, ω, w) the horizon can reach [m/s, rad/s, m/s].
    samples : int
        K, samples of (v, ω).
    vertical_levels : int
        Levels of w sampled with every (v, ω).
    yaw_step : float
        Spacing of ω [rad/s].
    cruise_speed, v_ref : float
        The cruise speed and the reference speed of the energy term [m/s].
    speed_now : float, optional
        The vehicle's speed now [m/s]: holding it is a candidate too (to 0.05 m/s).

    Notes
    -----
    The cruise speed, the reference speed (to 0.05 m/s) and straight ahead are always
    candidates: without the reference speed, a vehicle at rest 2.7 m from its last goal
    had only 0 and 1 m/s below cruise, the one short of the goal and the other past it,
    and stayed at rest. Holding the speed is a candidate because the grid's speeds are
    0.5 m/s apart and each step changes the speed by a_max·Δt = 0.25 m/s towards the
    target: a vehicle that had to stay above 1.5 m/s (giving way to a neighbour behind it)
    could only go up to 2.0 or down towards 1.5, and alternated 1.75 / 2.0 m/s every step
    (issue 14).
    """
    speeds = (float(cruise_speed),)
    if v_ref < cruise_speed - 0.5 * _SPEED_STEP:
        speeds += (round(v_ref / _SPEED_STEP) * _SPEED_STEP,)
    if speed_now is not None:
        speeds += (round(speed_now / _SPEED_STEP) * _SPEED_STEP,)
    return _cached_targets(
        tuple(lo.tolist()),
        tuple(hi.tolist()),
        samples,
        vertical_levels,
        round(yaw_step, 12),
        speeds,
    )


@functools.lru_cache(maxsize=256)
def _cached_targets(lo, hi, samples, levels, yaw_step, speeds) -> np.ndarray:
    out = sample_controls(np.array(lo), np.array(hi), samples, levels, yaw_step, speeds, (0.0,))
    out.flags.writeable = False
    return out


def _grid(a: float, b: float, n: int) -> list[float]:
    """n evenly spaced floats from a to b (a plain-Python linspace: cheaper for n ≈ 10)."""
    a, b = float(a), float(b)
    if n < 2 or b <= a:
        return [a]
    step = (b - a) / (n - 1)
    return [a + i * step for i in range(n - 1)] + [b]
