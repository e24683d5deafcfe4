"""Moving obstacles as time-dependent obstacles of the planning problem (Sun & Lv 2025 §3.1.3).

A re-plan during a mission knows where the moving obstacles are predicted to be over its
horizon (the mission's ARIMA + physics forecast). :class:`PredictedObstacles` holds that
forecast — centres at a time step, their spread σ and radii — and scores a whole
population of paths against it at the paths' own sample times: a sample closer than
radius + σ + margin to a predicted centre at the time the AUV is there is a hard
violation, and the band beyond it a threat, as for the static solids. It also gives the
channel search (boundary injection) the obstacles' footprints where each AUV would meet
them, corrected towards the last observation by the paper's prediction–correction,
x = α·x̂ + (1 − α)·x_obs.

Beyond the forecast's horizon an obstacle is not scored: the local planner, which sees a
fresh prediction every step, deals with it there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PredictedObstacles"]


@dataclass(frozen=True)
class PredictedObstacles:
    """Predicted moving obstacles over a re-plan's horizon.

    Attributes
    ----------
    dt : float
        Step of the forecast [s]; row k is the prediction for time (k + 1)·dt after the
        plan's start.
    centres : ndarray, shape (K, N, 3)
        Predicted centres [m] (NaN: not predicted, not scored).
    spread : ndarray, shape (K, N)
        σ of each predicted centre, per axis [m].
    radii : ndarray, shape (N,)
        Sphere radii [m].
    observed : ndarray, shape (N, 3)
        Last observed centres [m] (NaN where unobserved): x_obs of the correction.
    margin : float
        Kept beyond radius + σ [m] (the static safety margin δ_min).
    alpha : float
        α of the prediction–correction x = α·x̂ + (1 − α)·x_obs for the injection.
    names : tuple of str
        Obstacle names, for reports.
    """

    dt: float
    centres: np.ndarray
    spread: np.ndarray
    radii: np.ndarray
    observed: np.ndarray
    margin: float
    alpha: float = 0.7
    names: tuple[str, ...] = ()

    @property
    def horizon(self) -> float:
        """Time covered by the forecast [s]."""
        return self.dt * self.centres.shape[0]

    @property
    def times(self) -> np.ndarray:
        """(K,) times of the forecast's rows after the plan's start [s]."""
        return self.dt * np.arange(1, self.centres.shape[0] + 1)

    def at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centres (..., N, 3) and radius + σ (..., N) at times ``t`` (...) [s], linear
        between rows (the last observation before the first); NaN beyond the horizon."""
        t = np.asarray(t, dtype=np.float64)
        K = self.centres.shape[0]
        rows = np.concatenate([self.observed[None], self.centres])  # row 0 at t = 0
        spread = np.concatenate([self.spread[:1] * 0.0, self.spread])
        u = np.clip(t / self.dt, 0.0, K)
        k0 = np.minimum(np.floor(u).astype(np.int64), K - 1)
        w = (u - k0)[..., None]
        centre = (1.0 - w[..., None]) * rows[k0] + w[..., None] * rows[k0 + 1]
        sigma = (1.0 - w) * spread[k0] + w * spread[k0 + 1]
        beyond = t > self.horizon
        centre = np.where(beyond[..., None, None], np.nan, centre)
        return centre, self.radii + np.nan_to_num(sigma, nan=0.0)

    def name(self, j: int) -> str:
        """Obstacle ``j``'s name (``moving-<j+1>`` when the forecast has none)."""
        return self.names[j] if j < len(self.names) else f"moving-{j + 1}"

    def gaps_each(self, points: np.ndarray, t: np.ndarray) -> np.ndarray:
        """(..., N) distance of each of ``points`` (..., 3) to each predicted obstacle's
        surface less σ at its time ``t`` (...) [s], in m; inf where nothing is predicted."""
        centre, reach = self.at(t)  # (..., N, 3), (..., N)
        d = np.linalg.norm(np.asarray(points)[..., None, :] - centre, axis=-1) - reach
        return np.nan_to_num(d, nan=np.inf)

    def gaps(self, paths: np.ndarray, t_node: np.ndarray) -> np.ndarray:
        """(P, M, S) least distance of each sample to a predicted obstacle's surface less
        σ at the sample's time [m]; inf where nothing is predicted.

        ``paths`` (P, M, S, 3) and their sample times ``t_node`` (P, M, S) [s].
        """
        if self.radii.size == 0:
            return np.full(paths.shape[:-1], np.inf)
        return self.gaps_each(paths, t_node).min(axis=-1)

    def scores(self, paths: np.ndarray, t_node: np.ndarray):
        """Per AUV (P, M): violating samples, their summed shortfall [m], the threat (φ of
        the gap beyond the margin, over one margin's width) and the least gap [m]."""
        gap = self.gaps(paths, t_node)
        short = np.maximum(self.margin - gap, 0.0)
        width = max(self.margin, 1e-9)
        threat = np.clip((2.0 * self.margin - gap) / width, 0.0, 1.0) ** 2
        return (short > 0).sum(-1), short.sum(-1), threat.sum(-1), gap.min(-1)

    def _meeting(self, starts: np.ndarray, goals: np.ndarray, speeds: np.ndarray):
        """Where each obstacle comes closest to an AUV flying its straight line at cruise
        speed: per obstacle the AUV, the row of the forecast and the distance [m]."""
        N = self.radii.size
        t = self.times
        length = np.linalg.norm(goals - starts, axis=1)
        f = np.clip(t[None] * speeds[:, None] / np.maximum(length, 1e-9)[:, None], 0.0, 1.0)
        line = starts[:, None] + f[..., None] * (goals - starts)[:, None]  # (M, K, 3)
        d = np.linalg.norm(line[:, :, None] - self.centres[None], axis=-1)  # (M, K, N)
        d = np.where(np.isfinite(d), d, np.inf).reshape(-1, N)
        best = d.argmin(axis=0)  # over (AUV, time), per obstacle
        return best // t.size, best % t.size, d[best, np.arange(N)], f.reshape(-1)[best]

    def conflicts(self, starts: np.ndarray, goals: np.ndarray, speeds: np.ndarray):
        """The meetings of straight lines with predicted obstacles closer than radius + σ
        + margin: rows (auv, fraction along its line, centre x, y, grown radius)."""
        if self.radii.size == 0:
            return np.zeros((0, 5))
        auv, k, dist, frac = self._meeting(starts, goals, speeds)
        j = np.arange(self.radii.size)
        grown = self.radii + self.spread[k, j] + self.margin
        hit = np.isfinite(dist) & (dist < grown)
        rows = np.column_stack([auv, frac, self.centres[k, j, :2], grown])
        return rows[hit]

    def footprints(self, starts: np.ndarray, goals: np.ndarray, speeds: np.ndarray):
        """Discs ``(names, centres (n, 2), radii (n,))`` for the channel search: each
        obstacle where the nearest AUV on its straight line at cruise speed would meet it
        — the predicted centre at the time of closest approach, corrected towards the last
        observation, x = α·x̂ + (1 − α)·x_obs — grown by σ + margin."""
        N = self.radii.size
        if N == 0:
            return (), np.zeros((0, 2)), np.zeros(0)
        t = self.times
        length = np.linalg.norm(goals - starts, axis=1)
        f = np.clip(t[None] * speeds[:, None] / np.maximum(length, 1e-9)[:, None], 0.0, 1.0)
        line = starts[:, None] + f[..., None] * (goals - starts)[:, None]  # (M, K, 3)
        d = np.linalg.norm(line[:, :, None] - self.centres[None], axis=-1)  # (M, K, N)
        d = np.where(np.isfinite(d), d, np.inf)
        best = d.reshape(-1, N).argmin(axis=0)  # over (AUV, time), per obstacle
        k = best % t.size
        keep = np.isfinite(d.reshape(-1, N)[best, np.arange(N)]) & np.isfinite(self.observed[:, 0])
        predicted = self.centres[k, np.arange(N)]
        corrected = self.alpha * predicted + (1.0 - self.alpha) * self.observed
        grown = self.radii + self.spread[k, np.arange(N)] + self.margin
        names = tuple(self.name(j) for j in np.flatnonzero(keep))
        return names, corrected[keep, :2], grown[keep]

    def detour_knots(
        self, starts, goals, speeds, n_knots: int, count: int, rng: np.random.Generator
    ) -> np.ndarray | None:
        """(count, M, D, 3) knots that pass each predicted conflict of a straight line on
        one side or the other (alternately by particle) — the injection "by the predicted
        state" where a single moving obstacle spans no channel: the knots of the stretch
        round the meeting are pushed off the line to radius + σ + margin + 2 m from the
        predicted centre, tapering to the line over a quarter of it. None without a
        conflict."""
        rows = self.conflicts(starts, goals, speeds)
        if rows.shape[0] == 0:
            return None
        u = np.linspace(0.0, 1.0, n_knots + 2)[1:-1]
        knots = starts[None, :, None] + u[None, None, :, None] * (goals - starts)[None, :, None]
        knots = np.repeat(knots, count, axis=0)  # (count, M, D, 3)
        side = np.where(np.arange(count) % 2 == 0, 1.0, -1.0)
        for m, frac, cx, cy, grown in rows:
            m = int(m)
            line = goals[m, :2] - starts[m, :2]
            normal = np.array([-line[1], line[0]]) / max(float(np.linalg.norm(line)), 1e-9)
            meet = starts[m, :2] + frac * line
            # Lateral offset that puts the meeting point grown + 2 m from the centre.
            across = float((np.array([cx, cy]) - meet) @ normal)
            reach = grown + 2.0
            offset = np.where(side > 0, across + reach, across - reach)  # (count,)
            taper = np.clip(1.0 - np.abs(u - frac) / 0.25, 0.0, 1.0)  # (D,)
            shift = offset[:, None, None] * taper[None, :, None] * normal[None, None, :]
            knots[:, m, :, :2] += shift[:, :, :]
        jitter = rng.normal(0.0, 0.5, knots.shape) * np.array([1.0, 1.0, 0.2])
        return knots + jitter
