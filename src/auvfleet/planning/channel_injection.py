"""Channel-routed particles: the scoring, routing and weight adaptation of IMOPSO's injection.

Sun & Lv 2025, §3.1.3, steps 3 to 5 (docs/model.md): the free points of the critical
channels (:mod:`auvfleet.planning.channels`, steps 1 and 2) are scored,
S(x) = w1/W(x) + w2·ρ_obs(x) + w3·‖c(x)‖, the best-scoring ones seed injected particles
whose knots are clamped into the terrain band, and the weights adapt between planning
runs, w_j ← w_j + η·∂J/∂w_j.

Decisions of this module (the paper gives the formulas, not these details):

- **Score normalisation.** The paper adds 1/W [1/m], ρ_obs [-] and ‖c‖ [m/s] as they are;
  :func:`channel_score` keeps that form when its reference scales are 1, and
  :func:`channel_particles` passes W_safe, ρ_max and the current's speed bound so that each
  term is O(1) and the weights mean what they say. A *high* score is a *critical* point
  (narrow, crowded, strong current), and the best-scoring points are the highest.
- **Routing.** For each AUV, the candidate points are the free sample points of the
  critical ridges that lie *between* its start and goal: progress along start → goal in
  [0.1, 0.9] of the way and at most half the start–goal distance off the straight line.
  Ridges are ranked by their best score; injected particle p routes AUV m through the
  ridge of rank p mod n_ridges (so the swarm covers the critical channels, best first), at
  one of that ridge's three best points, and with probability ½ through a second, different
  ridge too (one or two channel points per particle per AUV). The other knots are spread
  evenly by arc length along start → channel point(s) → goal with seeded lateral and
  vertical jitter, so no two particles coincide. An AUV with no candidate point keeps the
  straight line (jittered) and is reported as not routed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auvfleet.environment.environment import Environment
from auvfleet.planning.channels import CriticalChannels, problem_channels

__all__ = [
    "DEFAULT_WEIGHTS",
    "ChannelInjection",
    "adapt_weights",
    "channel_particles",
    "channel_score",
    "route_through_channels",
]

#: Default weights (w1, w2, w3) of the channel score: width, density, current.
DEFAULT_WEIGHTS = (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0)

# --- scoring --------------------------------------------------------------------------------


def channel_score(
    env: Environment,
    points: ArrayLike,
    width: ArrayLike,
    weights: Sequence[float] = DEFAULT_WEIGHTS,
    *,
    width_ref: float = 1.0,
    density_ref: float = 1.0,
    speed_ref: float = 1.0,
    t: float = 0.0,
) -> NDArray[np.float64]:
    """Critical score S(x) = w1·W_ref/W(x) + w2·ρ_obs(x)/ρ_ref + w3·‖c(x, t)‖/c_ref.

    Sun & Lv 2025 §3.1.3. With the reference scales at 1 (the default)
    this is the paper's S(x) = w1/W(x) + w2·ρ_obs(x) + w3·‖c(x)‖. Higher is more critical:
    narrower, more crowded, stronger current.

    Parameters
    ----------
    env : Environment
        Supplies ρ_obs (docs/model.md) and the current c (§2.3).
    points : array_like, shape (..., 3)
        Points x [m] (z matters for ρ_obs and c).
    width : array_like, shape (...)
        W(x), the free width of the channel at each point [m]; positive.
    weights : sequence of 3 floats
        (w1, w2, w3), non-negative; they are used as given (normalise them to sum 1).
    width_ref, density_ref, speed_ref : float
        W_ref [m], ρ_ref [-] and c_ref [m/s] that make the terms dimensionless.
    t : float
        Time [s] at which the current is read.

    Returns
    -------
    ndarray, shape (...)
        S(x).
    """
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (3,):
        raise ValueError(f"weights must be three numbers, got shape {w.shape}")
    p = np.asarray(points, dtype=np.float64)
    W = np.asarray(width, dtype=np.float64)
    rho = env.density(p)
    speed = np.linalg.norm(env.current(p, t), axis=-1)
    return (
        w[0] * width_ref / np.maximum(W, 1e-9)
        + w[1] * rho / density_ref
        + w[2] * speed / max(speed_ref, 1e-12)
    )


# --- routing particles through the channels ----------------------------------------------------


@dataclass(frozen=True)
class ChannelInjection:
    """Channel-routed particles and how each AUV was routed.

    Attributes
    ----------
    X : ndarray, shape (count, n_var)
        Decision vectors, (AUV, knot, coordinate) order, inside the box.
    channel_points : ndarray, shape (count, M, 2, 2)
        The channel point(s) (x, y) [m] each AUV of each particle goes through; the second
        repeats the first where only one is used.
    n_points : ndarray of int, shape (count, M)
        Channel points used: 1 or 2, or 0 where the AUV had no candidate point.
    knot_index : ndarray of int, shape (count, M, 2)
        Which knot (0 … D−1) sits on each channel point.
    scores : ndarray, shape (count, M, 2)
        S(x) of the channel points (NaN where not routed).
    """

    X: NDArray[np.float64]
    channel_points: NDArray[np.float64]
    n_points: NDArray[np.int64]
    knot_index: NDArray[np.int64]
    scores: NDArray[np.float64]

    @property
    def routed(self) -> NDArray[np.bool_]:
        """(count, M): the AUV goes through at least one critical channel."""
        return self.n_points > 0


def channel_particles(
    problem: Any,
    count: int,
    rng: np.random.Generator,
    weights: Sequence[float] = DEFAULT_WEIGHTS,
    **options: Any,
) -> NDArray[np.float64]:
    """``count`` decision vectors whose knots pass through critical channels.

    The boundary injection's channel particles (Sun & Lv 2025 §3.1.3);
    :func:`route_through_channels` does the work and documents ``options``.

    Parameters
    ----------
    problem : FleetPathProblem
        Supplies the environment, the fleet (starts, goals, altitude bands), the knot count
        and the box; optionally ``seamounts``, ``density_max`` and ``channels``
        (a cached :class:`CriticalChannels`) attributes.
    count : int
        Particles to make (≥ 0).
    rng : numpy.random.Generator
        Every random draw comes from it.
    weights : sequence of 3 floats
        (w1, w2, w3) of the channel score; renormalised to sum 1.

    Returns
    -------
    ndarray, shape (count, problem.n_var)
    """
    return route_through_channels(problem, count, rng, weights, **options).X


def route_through_channels(
    problem: Any,
    count: int,
    rng: np.random.Generator,
    weights: Sequence[float] = DEFAULT_WEIGHTS,
    *,
    channels: CriticalChannels | None = None,
    density_max: float | None = None,
    progress_range: tuple[float, float] = (0.1, 0.9),
    corridor: float = 0.5,
    top_points: int = 3,
    two_point_prob: float = 0.5,
    lateral_jitter: float = 0.04,
    vertical_jitter: float = 4.0,
) -> ChannelInjection:
    """Route every AUV's knots through the best-scoring channel points; see the module notes.

    Parameters
    ----------
    problem : FleetPathProblem
        As in :func:`channel_particles`.
    count : int
        Particles to make (≥ 0).
    rng : numpy.random.Generator
        The source of every random draw.
    weights : sequence of 3 floats
        (w1, w2, w3) of :func:`channel_score`; renormalised to sum 1.
    channels : CriticalChannels, optional
        Defaults to ``problem.channels`` if the problem has it, else
        :func:`problem_channels`.
    density_max : float, optional
        ρ_max, the density scale of the score; defaults to ``problem.density_max`` or 1.
    progress_range : (float, float)
        A candidate point must lie this far along its AUV's start → goal line (fractions).
    corridor : float
        … and at most this fraction of the start–goal distance off that line.
    top_points : int
        A particle takes one of its ridge's ``top_points`` best points (uniformly).
    two_point_prob : float
        Probability that an AUV of a particle also goes through a second, different ridge
        (when it has two and D ≥ 2).
    lateral_jitter : float
        Standard deviation of the horizontal jitter of the other knots, as a fraction of
        the route's length.
    vertical_jitter : float
        Standard deviation of the jitter of the raw heights z_raw [m] before the clamp.

    Returns
    -------
    ChannelInjection

    Notes
    -----
    z_raw is the start–goal height interpolated by progress plus jitter; every knot is then
    clamped into its AUV's band, z = max(H + Δh_min, min(z_raw, H + Δh_max)) (§3.1.3),
    and last clipped to the box, which wins where the band leaves it.
    """
    count = int(count)
    if count < 0:
        raise ValueError(f"count must be non-negative, got {count}")
    s = problem.settings
    env = problem.env
    n_m, n_d = problem.n_auvs, problem.model.n_knots
    w = np.clip(np.asarray(weights, dtype=np.float64), 0.0, None)
    w = w / w.sum() if w.sum() > 0 else np.full(3, 1.0 / 3.0)
    if channels is None:
        channels = getattr(problem, "channels", None) or problem_channels(problem)
    if density_max is None:
        density_max = float(getattr(problem, "density_max", None) or 1.0)

    starts, goals = np.asarray(s.starts, np.float64), np.asarray(s.goals, np.float64)
    xy, width, ridge = channels.candidate_points()
    z_nav = channels.nav_height if channels.nav_height is not None else float(starts[:, 2].min())
    score = channel_score(
        env,
        np.column_stack([xy, np.full(xy.shape[0], z_nav)]),
        width,
        w,
        width_ref=channels.w_safe,
        density_ref=density_max,
        speed_ref=float(env.current_field.max_speed),
    )

    # Per AUV: the channel points chosen for each particle (a loop over AUVs only).
    chosen = np.zeros((count, n_m, 2, 2))
    n_points = np.zeros((count, n_m), dtype=np.int64)
    chosen_score = np.full((count, n_m, 2), np.nan)
    for m in range(n_m):
        pick, n_pick = _pick_channel_points(
            xy,
            score,
            ridge,
            starts[m, :2],
            goals[m, :2],
            count,
            rng,
            progress_range,
            corridor,
            top_points,
            two_point_prob if n_d >= 2 else 0.0,
        )
        if n_pick is None:
            continue
        chosen[:, m] = xy[pick]
        chosen_score[:, m] = score[pick]
        chosen_score[:, m, 1] = np.where(n_pick == 2, chosen_score[:, m, 1], np.nan)
        n_points[:, m] = n_pick

    X, knot_index = _route_knots(
        problem, chosen, n_points, rng, lateral_jitter, vertical_jitter, starts, goals
    )
    return ChannelInjection(X, chosen, n_points, knot_index, chosen_score)


def _pick_channel_points(
    xy: NDArray[np.float64],
    score: NDArray[np.float64],
    ridge: NDArray[np.int64],
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    count: int,
    rng: np.random.Generator,
    progress_range: tuple[float, float],
    corridor: float,
    top_points: int,
    two_point_prob: float,
) -> tuple[NDArray[np.int64], NDArray[np.int64] | None]:
    """Indices (count, 2) into ``xy`` of the channel points of one AUV, and how many (1/2).

    The second index is ordered after the first along start → goal. Returns
    ``(zeros, None)`` when the AUV has no candidate point.
    """
    line = goal - start
    length = max(float(np.linalg.norm(line)), 1e-12)
    u = line / length
    rel = xy - start
    progress = rel @ u / length
    lateral = np.abs(rel[:, 0] * u[1] - rel[:, 1] * u[0]) / length
    ok = (progress >= progress_range[0]) & (progress <= progress_range[1]) & (lateral <= corridor)
    idx = np.flatnonzero(ok)
    if idx.size == 0 or count == 0:
        return np.zeros((count, 2), dtype=np.int64), None
    # Rank the eligible points: by ridge (best ridge first), then by score within a ridge.
    ridges, inverse = np.unique(ridge[idx], return_inverse=True)
    best = np.full(ridges.size, -np.inf)
    np.maximum.at(best, inverse, score[idx])
    ridge_rank = np.argsort(np.argsort(-best, kind="stable"), kind="stable")
    order = np.lexsort((-score[idx], ridge_rank[inverse]))
    idx, rank = idx[order], ridge_rank[inverse][order]
    n_r = ridges.size
    first = np.searchsorted(rank, np.arange(n_r))  # first (best) point of each ranked ridge
    size = np.diff(np.r_[first, idx.size])
    top = np.minimum(size, max(int(top_points), 1))

    def point_on(ranked: NDArray[np.int64]) -> NDArray[np.int64]:
        offset = np.floor(rng.random(ranked.shape) * top[ranked]).astype(np.int64)
        return idx[first[ranked] + offset]

    primary = np.arange(count) % n_r
    p1 = point_on(primary)
    if n_r >= 2:
        secondary = (primary + 1 + rng.integers(0, n_r - 1, size=count)) % n_r
        p2 = point_on(secondary)
        two = rng.random(count) < two_point_prob
    else:
        p2, two = p1, np.zeros(count, dtype=bool)
    p2 = np.where(two, p2, p1)
    # Order the pair along start → goal.
    swap = progress[p2] < progress[p1]
    pick = np.stack([np.where(swap, p2, p1), np.where(swap, p1, p2)], axis=1)
    return pick, np.where(two, 2, 1).astype(np.int64)


def _route_knots(
    problem: Any,
    chosen: NDArray[np.float64],
    n_points: NDArray[np.int64],
    rng: np.random.Generator,
    lateral_jitter: float,
    vertical_jitter: float,
    starts: NDArray[np.float64],
    goals: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Knots (count, n_var) along start → channel point(s) → goal, and the channel knots."""
    s = problem.settings
    env = problem.env
    count, n_m = n_points.shape
    n_d = problem.model.n_knots
    if count == 0:
        return np.zeros((0, problem.n_var)), np.zeros((0, n_m, 2), dtype=np.int64)
    line = goals - starts  # (M, 3)
    length2d = np.maximum(np.linalg.norm(line[:, :2], axis=1), 1e-12)

    # Channel points in 3-D; unrouted AUVs get a jittered point on the straight line.
    routed = n_points > 0
    mid = starts[:, :2] + (0.3 + 0.4 * rng.random((count, n_m)))[..., None] * line[:, :2]
    ch = np.where(routed[..., None, None], chosen, mid[:, :, None, :])
    progress = (
        np.einsum("pmck,mk->pmc", ch - starts[:, None, :2], line[:, :2]) / (length2d**2)[:, None]
    )
    z_raw = starts[:, 2, None] + np.clip(progress, 0.0, 1.0) * line[:, 2, None]
    z_raw = z_raw + vertical_jitter * rng.standard_normal((count, n_m, 1))
    ch3 = np.concatenate([ch, z_raw[..., None]], axis=-1)  # (P, M, 2, 3)

    # Polyline start → c1 → c2 → goal (c2 = c1 with one point) and its arc length.
    verts = np.concatenate(
        [
            np.broadcast_to(starts[None, :, None, :], (count, n_m, 1, 3)),
            ch3,
            np.broadcast_to(goals[None, :, None, :], (count, n_m, 1, 3)),
        ],
        axis=2,
    )
    seg = np.diff(verts, axis=2)  # (P, M, 3, 3)
    seg_len = np.linalg.norm(seg, axis=-1)
    cum = np.concatenate([np.zeros((count, n_m, 1)), np.cumsum(seg_len, axis=-1)], axis=-1)
    total = np.maximum(cum[..., -1], 1e-12)
    frac = np.arange(1, n_d + 1) / (n_d + 1)
    target = total[..., None] * frac  # (P, M, D)
    which = np.sum(target[..., None] > cum[..., None, 1:3], axis=-1)  # 0, 1 or 2
    c0 = np.take_along_axis(cum, which, axis=-1)
    lk = np.take_along_axis(seg_len, which, axis=-1)
    f = np.clip((target - c0) / np.maximum(lk, 1e-12), 0.0, 1.0)
    v0 = np.take_along_axis(verts, which[..., None], axis=2)
    dv = np.take_along_axis(seg, which[..., None], axis=2)
    knots = v0 + f[..., None] * dv  # (P, M, D, 3)

    # Jitter: across the route horizontally, and in z.
    dir_xy = dv[..., :2] / np.maximum(np.linalg.norm(dv[..., :2], axis=-1, keepdims=True), 1e-12)
    normal = np.stack([-dir_xy[..., 1], dir_xy[..., 0]], axis=-1)
    sigma = lateral_jitter * total[..., None, None]
    knots[..., :2] += normal * sigma * rng.standard_normal((count, n_m, n_d, 1))
    knots[..., 2] += vertical_jitter * rng.standard_normal((count, n_m, n_d))

    # The knots nearest (by arc length) to the channel points sit exactly on them.
    pos = np.rint(cum[..., 1:3] / total[..., None] * (n_d + 1)).astype(np.int64) - 1
    k1 = np.clip(pos[..., 0], 0, n_d - 1)
    k2 = np.clip(pos[..., 1], 0, n_d - 1)
    two = n_points == 2
    clash = two & (k2 <= k1)
    k2 = np.where(clash, np.minimum(k1 + 1, n_d - 1), k2)
    k1 = np.where(two & (k2 <= k1), k2 - 1, k1)
    k2 = np.where(two, k2, k1)
    pi, mi = np.meshgrid(np.arange(count), np.arange(n_m), indexing="ij")
    knots[pi, mi, k2] = ch3[:, :, 1]
    knots[pi, mi, k1] = ch3[:, :, 0]

    # Terrain band, then the box.
    bounds = env.bounds
    knots[..., 0] = np.clip(knots[..., 0], *bounds[0])
    knots[..., 1] = np.clip(knots[..., 1], *bounds[1])
    floor = env.seabed(knots)
    lo = floor + np.asarray(s.altitude_min, np.float64)[None, :, None]
    hi = floor + np.asarray(s.altitude_max, np.float64)[None, :, None]
    knots[..., 2] = np.clip(np.maximum(lo, np.minimum(knots[..., 2], hi)), *bounds[2])
    X = knots.reshape(count, n_m * n_d * 3)
    X = np.clip(X, problem.lower, problem.upper)
    return X, np.stack([k1, k2], axis=-1)


# --- weight adaptation between runs ---------------------------------------------------------


def adapt_weights(
    weights: Sequence[float],
    quality_fn: Callable[[NDArray[np.float64]], float],
    eta: float = 0.8,
    h: float = 0.02,
    *,
    relative: bool = True,
) -> NDArray[np.float64]:
    """One between-runs update of the channel-score weights (Sun & Lv 2025 §3.1.3).

    The paper's rule is w_j ← w_j + η·∂J/∂w_j with J the path-quality index (weighted length
    + energy + safety margin). In auvfleet J is a cost, minimised like the fitness, and the
    "+" would *raise* it; this function therefore descends, w_j ← w_j − η·∂J/∂w_j (the
    paper's sign is the same update if J is read as a quality to maximise). Then the
    weights are clipped at 0 and renormalised to sum 1.

    Parameters
    ----------
    weights : sequence of floats
        Current weights (w1, w2, w3) ≥ 0 (any number n ≥ 2 of them); normalised first.
    quality_fn : callable
        J(w) for weights w ≥ 0 summing to 1, a float to minimise — e.g. a planning run with
        those score weights returning the weighted length + energy + safety term. It is
        called at most 2·n + 1 times.
    eta : float
        η, the learning rate (Table 1: 0.8).
    h : float
        Finite-difference step along the simplex.
    relative : bool
        Use the gradient of J / |J(w)| (default), so that η does not depend on J's units.

    Returns
    -------
    ndarray
        The new weights, ≥ 0, summing to 1.

    Notes
    -----
    The weights live on the simplex Σw = 1, so ∂J/∂w_j is taken as the derivative along the
    simplex direction t_j = e_j − (1/n)·1, which keeps Σw = 1 exactly: a central difference
    [J(w + h·t_j) − J(w − h·t_j)] / (2h), one-sided where a side would make a weight
    negative (and 0 where neither side is admissible). The gradient then sums to zero, and
    the step is the projected-gradient step of J on the simplex.
    """
    w = np.clip(np.asarray(weights, dtype=np.float64), 0.0, None)
    if w.ndim != 1 or w.size < 2:
        raise ValueError("weights must be a 1-D sequence of at least two numbers")
    n = w.size
    w = w / w.sum() if w.sum() > 0 else np.full(n, 1.0 / n)
    j0: float | None = None
    grad = np.zeros(n)
    for j in range(n):  # 2n planning runs at most: a loop over the weights only
        t = -np.full(n, 1.0 / n)
        t[j] += 1.0
        plus, minus = w + h * t, w - h * t
        ok_plus, ok_minus = bool(np.all(plus >= 0.0)), bool(np.all(minus >= 0.0))
        if ok_plus and ok_minus:
            grad[j] = (quality_fn(plus) - quality_fn(minus)) / (2.0 * h)
            continue
        if j0 is None and (ok_plus or ok_minus):
            j0 = float(quality_fn(w))
        if ok_plus:
            grad[j] = (quality_fn(plus) - j0) / h
        elif ok_minus:
            grad[j] = (j0 - quality_fn(minus)) / h
    if relative:
        if j0 is None:
            j0 = float(quality_fn(w))
        grad = grad / max(abs(j0), 1e-12)
    new = np.clip(w - eta * grad, 0.0, None)
    return new / new.sum() if new.sum() > 0 else np.full(n, 1.0 / n)
