"""Initialisation quality: the four initial populations of IMOPSO's ablation, measured.

Sun & Lv 2025 §6.1 (Figs 3–5) show random and CPB initial swarms, with and without
pre-iteration and boundary injection, as pictures only; auvfleet *measures* them too.
This module draws the four populations the issue names and computes three measures on each:

``random``
    Uniform in the box — the baselines' initialisation.
``chebyshev``
    One Chebyshev sequence per dimension, order n = 2 + 3·ρ_obs/ρ_max, no pre-iteration
    (paper §3.1.1).
``chebyshev+pre``
    The same after M_pre discarded iterates (§3.1.2).
``cpb``
    Chebyshev + pre-iteration + boundary injection (§3.1.3): IMOPSO's own initial swarm
    (:func:`auvfleet.planning.optimizers.seeding.channel_seeded_population`, with its
    defaults M_pre = 50, N_base = 2, k = 40 unless given): the last N_boundary particles
    (:func:`~auvfleet.planning.optimizers.seeding.injected_count`) are replaced by N_base
    bound-vertex particles and particles routed through the critical channels or along
    the terrain routes.

Measures (:func:`quality_measures`), all on positions normalised to the unit box
u = (x − lb)/(ub − lb):

- ``cd_xy`` — the centred L2 discrepancy (``scipy.stats.qmc.discrepancy(method="CD")``)
  of every particle's knots projected on (x, y), per AUV (P·D points in the unit square),
  averaged over the AUVs. **This is the discrepancy reported in the tables**, and the
  (x, y) projections are what Figs 3–5 show. The CD of the full n_var-dimensional vectors
  (``cd_full``) is computed too, but in 90 dimensions it is uninformative: the formula's
  pair term is a product over the dimensions of factors up to 1.5, so a particle near a
  corner contributes up to ~1.5^90/P² ≈ 10^12 and the value is set by the few most extreme
  particles (measured on the default scene: uniform ≈ 5·10^6, Chebyshev ≈ 1.5·10^9, CPB
  with its two corner particles ≈ 1.4·10^12), not by how evenly the swarm fills the box.
- ``near_bound_particles`` — the share of *particles* with at least one coordinate within
  5 % of the box width from a bound (min over coordinates of min(u, 1 − u) ≤ 0.05). In 90
  dimensions this is ≈ 1 for any spread-out population (uniform: 1 − 0.9^90 ≈ 0.9999), so
  ``near_bound_coords`` — the share of all P·n_var *coordinates* within 5 % of a bound —
  is reported beside it and is the informative one (uniform: 0.10; the arcsine law of
  the integer-order Chebyshev map: 1 − (2/π)·arcsin 0.9 ≈ 0.29; measured 0.33 at the
  default scene's order n ≈ 3.07).
- ``nn_mean``, ``nn_std``, ``nn_cv`` — mean, standard deviation and coefficient of
  variation (std/mean) of each particle's Euclidean distance to its nearest other particle
  in the unit box (``scipy.spatial.cKDTree``): a low CV is an even spread, a high one
  clusters or duplicates.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree
from scipy.stats import qmc

from auvfleet.planning.chaos import chaos_order, chebyshev_population
from auvfleet.planning.optimizers import optimizer_parameters
from auvfleet.planning.optimizers.seeding import channel_seeded_population

__all__ = [
    "MEASURES",
    "METHODS",
    "compare_initialisations",
    "density_ratio",
    "initial_populations",
    "quality_measures",
]

#: The initialisation methods, in the order of the paper's ablation.
METHODS = ("random", "chebyshev", "chebyshev+pre", "cpb")

#: Keys of :func:`quality_measures`, in table order.
MEASURES = (
    "cd_xy",
    "cd_full",
    "near_bound_particles",
    "near_bound_coords",
    "nn_mean",
    "nn_std",
    "nn_cv",
)


def density_ratio(problem: Any, density_max: float | None = None) -> float:
    """ρ_obs/ρ_max of a planning problem, clipped to [0, 1].

    The problem's ``density_ratio`` attribute if it has one; else the environment's global
    density over ``density_max`` (or the problem's ``density_max``; 0 without either).
    """
    ratio = getattr(problem, "density_ratio", None)
    if ratio is None:
        rho_max = density_max if density_max is not None else getattr(problem, "density_max", None)
        if not rho_max:
            return 0.0
        ratio = problem.env.global_density / float(rho_max)
    return float(np.clip(float(ratio), 0.0, 1.0))


def initial_populations(
    problem: Any,
    n_particles: int,
    rng: np.random.Generator,
    *,
    methods: Sequence[str] = METHODS,
    pre_iterations: int | None = None,
    n_base: int | None = None,
    k_boundary: float | None = None,
    density_max: float | None = None,
) -> dict[str, NDArray[np.float64]]:
    """The initial populations of the four methods (paper §3.1, §6 Figs 3–5).

    Parameters
    ----------
    problem : FleetPathProblem
        The planning problem: box (``lower``, ``upper``), ``n_var``, and what the channel
        particles need (see :func:`~auvfleet.planning.channel_injection.channel_particles`).
    n_particles : int
        P.
    rng : numpy.random.Generator
        Each method draws from its own child generator spawned from ``rng``, so adding or
        leaving out a method does not change the others. ``cpb`` starts from exactly the
        ``chebyshev+pre`` population (same stream) and replaces its last N_boundary rows,
        so the two differ only by the injection (the ablation of Fig. 5).
    methods : sequence of str
        A subset of :data:`METHODS`.
    pre_iterations : int, optional
        M_pre of ``chebyshev+pre`` and ``cpb``; IMOPSO's default when not given.
    n_base, k_boundary : int, float, optional
        N_base and k of N_boundary = N_base + round(k·ρ_obs/ρ_max) (``cpb``; see
        :func:`~auvfleet.planning.optimizers.seeding.injected_count`); IMOPSO's defaults
        when not given.
    density_max : float, optional
        ρ_max, when the problem carries neither ``density_ratio`` nor ``density_max``.

    Returns
    -------
    dict of str to ndarray, shape (P, n_var)
        One population per method, inside the box.
    """
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ValueError(f"unknown initialisation method(s) {unknown}; use {list(METHODS)}")
    lower = np.asarray(problem.lower, dtype=np.float64)
    upper = np.asarray(problem.upper, dtype=np.float64)
    P = int(n_particles)
    imopso = optimizer_parameters("imopso")
    pre_iterations = imopso["pre_iterations"] if pre_iterations is None else pre_iterations
    n_base = imopso["n_base"] if n_base is None else n_base
    k_boundary = imopso["k_boundary"] if k_boundary is None else k_boundary
    ratio = density_ratio(problem, density_max)
    order = chaos_order(ratio)
    streams = dict(zip(METHODS, rng.spawn(len(METHODS)), strict=True))
    # cpb's chaotic part is chebyshev+pre's very draw, so the two differ by the injection.
    chaos_pre = copy.deepcopy(streams["chebyshev+pre"])
    out: dict[str, NDArray[np.float64]] = {}
    for method in methods:
        g = streams[method]
        if method == "random":
            X = g.uniform(lower, upper, (P, lower.size))
        elif method == "chebyshev":
            X = chebyshev_population(P, lower, upper, order, 0, g)
        elif method == "chebyshev+pre":
            X = chebyshev_population(P, lower, upper, order, pre_iterations, g)
        else:
            # IMOPSO's own initialisation, from chebyshev+pre's very stream.
            X = channel_seeded_population(
                problem,
                P,
                lower,
                upper,
                chaos_pre,
                pre_iterations=pre_iterations,
                n_base=n_base,
                k_boundary=k_boundary,
            )
        out[method] = X
    return out


def quality_measures(
    X: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    *,
    n_auvs: int = 1,
    near: float = 0.05,
) -> dict[str, float]:
    """Coverage measures of a population; see the module notes for each key.

    Parameters
    ----------
    X : array_like, shape (P, n_var)
        Positions; for ``cd_xy`` the layout is (AUV, knot, coordinate) with coordinates
        (x, y, z), so n_var = n_auvs·D·3.
    lower, upper : array_like, shape (n_var,)
        The box.
    n_auvs : int
        M, for the per-AUV (x, y) projections of ``cd_xy``.
    near : float
        The "near a bound" distance as a fraction of the box width (5 %).

    Returns
    -------
    dict of str to float
        ``cd_xy``, ``cd_full``, ``near_bound_particles``, ``near_bound_coords``,
        ``nn_mean``, ``nn_std``, ``nn_cv`` (:data:`MEASURES`). ``cd_xy`` is NaN when n_var
        is not M·D·3.
    """
    X = np.asarray(X, dtype=np.float64)
    lo = np.asarray(lower, dtype=np.float64)
    hi = np.asarray(upper, dtype=np.float64)
    if X.ndim != 2 or X.shape[1] != lo.size:
        raise ValueError(f"X must have shape (P, {lo.size}), got {X.shape}")
    span = np.where(hi > lo, hi - lo, 1.0)
    U = np.clip((X - lo) / span, 0.0, 1.0)
    P, n_var = U.shape

    edge = np.minimum(U, 1.0 - U) <= near + 1e-12
    out: dict[str, float] = {
        "cd_xy": float("nan"),
        "cd_full": float(qmc.discrepancy(U, method="CD")) if P > 0 else float("nan"),
        "near_bound_particles": float(np.mean(np.any(edge, axis=1))) if P else float("nan"),
        "near_bound_coords": float(np.mean(edge)) if P else float("nan"),
    }
    if n_var % (3 * n_auvs) == 0 and P > 0:
        knots = U.reshape(P, n_auvs, n_var // (3 * n_auvs), 3)
        cds = [
            qmc.discrepancy(knots[:, m, :, :2].reshape(-1, 2), method="CD") for m in range(n_auvs)
        ]
        out["cd_xy"] = float(np.mean(cds))
    if P >= 2:
        dist, _ = cKDTree(U).query(U, k=2)
        nn = dist[:, 1]
        mean = float(nn.mean())
        out.update(
            nn_mean=mean, nn_std=float(nn.std()), nn_cv=float(nn.std() / mean) if mean else np.inf
        )
    else:
        out.update(nn_mean=float("nan"), nn_std=float("nan"), nn_cv=float("nan"))
    return {k: out[k] for k in MEASURES}


def compare_initialisations(
    problem: Any,
    n_particles: int,
    seeds: Iterable[int],
    *,
    methods: Sequence[str] = METHODS,
    **options: Any,
) -> list[dict[str, Any]]:
    """The initialisation comparison of §6.1 (Figs 3–5): measures per method, median over seeds.

    Parameters
    ----------
    problem : FleetPathProblem
        The planning problem.
    n_particles : int
        P.
    seeds : iterable of int
        One generator ``numpy.random.default_rng(seed)`` per seed, passed to
        :func:`initial_populations`.
    methods : sequence of str
        Methods to compare (:data:`METHODS`).
    **options
        Further keyword arguments of :func:`initial_populations`.

    Returns
    -------
    list of dict
        One row per method, in ``methods`` order: ``method``, ``n_seeds``, the median over
        the seeds of every measure of :data:`MEASURES`, and ``time_ms``, the median wall
        time [ms] of drawing that method's population (the first draw of ``cpb`` includes
        the one-off computation of the critical channels unless the problem caches them).

    Notes
    -----
    Each method is drawn on its own from ``default_rng(seed)``; since
    :func:`initial_populations` gives every method its own spawned stream, that is the
    same population it draws with all methods together.
    """
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("seeds must not be empty")
    per: dict[str, list[dict[str, float]]] = {m: [] for m in methods}
    times: dict[str, list[float]] = {m: [] for m in methods}
    for seed in seeds:
        for method in methods:
            rng = np.random.default_rng(seed)
            t0 = time.perf_counter()
            X = initial_populations(problem, n_particles, rng, methods=(method,), **options)[method]
            times[method].append(1e3 * (time.perf_counter() - t0))
            per[method].append(
                quality_measures(X, problem.lower, problem.upper, n_auvs=problem.n_auvs)
            )
    rows = []
    for method in methods:
        row: dict[str, Any] = {"method": method, "n_seeds": len(seeds)}
        for key in MEASURES:
            row[key] = float(np.median([m[key] for m in per[method]]))
        row["time_ms"] = float(np.median(times[method]))
        rows.append(row)
    return rows
