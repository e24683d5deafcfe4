"""Initial populations every optimizer can start from (issue 12: a fair comparison).

``uniform``, the baselines' published start: knots uniform in the whole box (below the
seabed included). ``channels``: the problem-derived start of IMOPSO (Sun & Lv 2025 §3.1) —
a Chebyshev chaotic swarm after pre-iteration, with boundary particles injected (the box's
bound vertices and particles routed through the critical channels, or along the terrain
routes of AUVs whose straight line is blocked). IMOPSO's own initialisation *is*
:func:`channel_seeded_population` with its parameters, so any optimizer given
``seeding="channels"`` and the same generator starts from exactly IMOPSO's first swarm.
"""

from __future__ import annotations

import numpy as np

from auvfleet.planning.chaos import bound_vertex_particles, chaos_order, chebyshev_population

__all__ = ["channel_seeded_population", "density_ratio", "injected_count"]


def density_ratio(problem) -> float:
    """ρ_obs/ρ_max of ``problem``: its attribute ``density_ratio``, clipped; else 0."""
    return float(np.clip(float(getattr(problem, "density_ratio", 0.0)), 0.0, 1.0))


def boundary_count(particles: int, n_base: int, k_boundary: float, ratio: float) -> int:
    """N_boundary = min(⌊P/2⌋, N_base + round(k·ρ_obs/ρ_max)) (§3.1.3)."""
    return min(particles // 2, n_base + round(k_boundary * ratio))


def injected_count(problem, particles: int, n_base: int = 2, k_boundary: float = 40.0) -> int:
    """N_boundary of :func:`channel_seeded_population`: :func:`boundary_count`, and at
    least ``problem.routed_share`` of the swarm where AUVs have terrain routes (the
    density ratio counts listed obstacles only; FleetPathProblem.routed_share)."""
    n_boundary = boundary_count(particles, n_base, k_boundary, density_ratio(problem))
    share = float(getattr(problem, "routed_share", 0.0))
    if share > 0.0:
        n_boundary = max(n_boundary, min(particles // 2, n_base + round(share * particles)))
    return n_boundary


def channel_seeded_population(
    problem,
    particles: int,
    lower: np.ndarray,
    upper: np.ndarray,
    rng: np.random.Generator,
    *,
    chebyshev: bool = True,
    pre_iteration: bool = True,
    pre_iterations: int = 50,
    boundary_injection: bool = True,
    n_base: int = 2,
    k_boundary: float = 40.0,
) -> np.ndarray:
    """IMOPSO's initial swarm (P, n_var), clipped to the box (§3.1).

    Parameters are IMOPSO's of the same names (its defaults here); with
    ``chebyshev=False`` the chaotic part is uniform in the box.
    """
    if chebyshev:
        order = chaos_order(density_ratio(problem))
        discard = pre_iterations if pre_iteration else 0
        X = chebyshev_population(particles, lower, upper, order, discard, rng)
    else:
        X = rng.uniform(lower, upper, (particles, problem.n_var))
    if not boundary_injection:
        return X
    n_boundary = injected_count(problem, particles, n_base, k_boundary)
    if n_boundary == 0:
        return X
    n_vertex = min(n_base, n_boundary)
    n_channel = n_boundary - n_vertex
    if n_channel > 0 and hasattr(problem, "boundary_candidates"):
        channel = np.asarray(problem.boundary_candidates(n_channel, rng), dtype=float)
        if channel.shape != (n_channel, problem.n_var):
            raise ValueError(
                f"problem.boundary_candidates returned shape {channel.shape}; "
                f"expected ({n_channel}, {problem.n_var})"
            )
        injected = np.concatenate([bound_vertex_particles(n_vertex, lower, upper, rng), channel])
    else:
        injected = bound_vertex_particles(n_boundary, lower, upper, rng)
    X = X.copy()
    X[particles - n_boundary :] = np.clip(injected, lower, upper)
    return X
