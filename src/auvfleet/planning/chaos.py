"""Chaotic initialisation and perturbation primitives of IMOPSO (paper §3.1, §3.3).

Pure functions over numpy arrays; every random draw comes from the ``numpy.random.Generator``
passed in. Positions use the optimizers' layout (n_particles, n_var).

- :func:`chebyshev_map`, :func:`chaos_order`: the Chebyshev map x ← cos(n·arccos x) and its
  density-dependent order n = 2 + 3·ρ_obs/ρ_max (§3.1.1).
- :func:`chebyshev_sequence`, :func:`chebyshev_population`: one chaotic sequence per
  dimension along the particle index, after M_pre discarded iterates (the pre-iteration
  transient elimination of §3.1.2), mapped to the box.
- :func:`bound_vertex_particles`: the N_base corner particles of the boundary injection
  (§3.1.3).
- :func:`levy_steps`: Mantegna's algorithm for Lévy-stable steps (§3.3.1).

References
----------
.. [1] B. Sun, Z. Lv, "Multi-AUV Dynamic Cooperative Path Planning with Hybrid Particle
   Swarm and Dynamic Window Algorithm in Three-Dimensional Terrain and Ocean Current
   Environment", Biomimetics 10(8):536, 2025. doi:10.3390/biomimetics10080536
.. [2] R. N. Mantegna, "Fast, accurate algorithm for numerical simulation of Lévy stable
   stochastic processes", Phys. Rev. E 49(5), pp. 4677–4683, 1994.
   doi:10.1103/PhysRevE.49.4677
.. [3] T. Geisel, V. Fairén, "Statistical properties of chaos in Chebyshev maps",
   Phys. Lett. A 105(6), pp. 263–266, 1984. doi:10.1016/0375-9601(84)90994-2
"""

from __future__ import annotations

import numpy as np
from scipy.special import gamma

__all__ = [
    "bound_vertex_particles",
    "chaos_order",
    "chebyshev_map",
    "chebyshev_population",
    "chebyshev_sequence",
    "levy_steps",
    "mantegna_sigma",
]


def chebyshev_map(x: np.ndarray | float, order: float) -> np.ndarray:
    """One step of the Chebyshev map, x ← cos(n·arccos x) (paper §3.1.1).

    Parameters
    ----------
    x : array_like
        Current values; clipped to [−1, 1] before ``arccos`` so that round-off outside the
        interval cannot produce NaN.
    order : float
        Order n > 0, integer or not.

    Returns
    -------
    numpy.ndarray
        Next values, same shape as ``x``, in [−1, 1] for every order (a cosine).

    Notes
    -----
    For an integer order this is the Chebyshev polynomial T_n(x); for n ≥ 2 it is chaotic
    with the invariant arcsine density 1/(π√(1 − x²)) [3]_. For a non-integer order the map
    in the angle θ = arccos x is the slope-n expansion folded into [0, π] with an incomplete
    last branch, still chaotic but with an invariant density that is not the arcsine one.
    """
    return np.cos(order * np.arccos(np.clip(x, -1.0, 1.0)))


def chaos_order(density_ratio: float) -> float:
    """Density-dependent Chebyshev order n = 2 + 3·clip(ρ_obs/ρ_max, 0, 1) (§3.1.1).

    Parameters
    ----------
    density_ratio : float
        ρ_obs/ρ_max of the scene; values outside [0, 1] are clipped.

    Returns
    -------
    float
        n in [2, 5]: 2 in open water, 5 at or beyond the maximum density.

    Notes
    -----
    **Decision** (docs/model.md): the paper's extraction reads "n = 2 + 3·ρ_max ρ_obs"; the ratio
    ρ_obs/ρ_max keeps n in [2, 5], the range the paper describes (low chaotic intensity in
    sparse water, high where obstacles are dense).
    """
    return 2.0 + 3.0 * float(np.clip(density_ratio, 0.0, 1.0))


def chebyshev_sequence(
    x0: np.ndarray,
    order: float,
    length: int,
    discard: int,
    rng: np.random.Generator,
) -> np.ndarray:
    """``length`` iterates of the Chebyshev map per dimension, after ``discard`` iterates.

    Parameters
    ----------
    x0 : numpy.ndarray, shape (n_var,)
        Start values in [−1, 1], one independent sequence per dimension.
    order : float
        Map order n (see :func:`chebyshev_map`).
    length : int
        Number of iterates kept, one per particle.
    discard : int
        Iterates discarded first (M_pre, the transient elimination of paper §3.1.2);
        0 keeps the sequence from ``x0`` on (``x0`` is the first iterate kept).
    rng : numpy.random.Generator
        Source of the re-seeding draws (see Notes); untouched when nothing degenerates.

    Returns
    -------
    numpy.ndarray, shape (length, n_var)
        Row k is the k-th kept iterate, in [−1, 1].

    Notes
    -----
    **Decision: degenerate sequences are re-seeded.** In exact arithmetic the orbit of a
    random start is aperiodic, but a floating-point orbit can land on a fixed point
    (x = 1 is fixed for every order; x = 0 goes −1 → 1 for even orders) or on a cycle.
    After every iterate, a value is *degenerate* if |x| = 1, or (among the kept iterates)
    if it repeats a value already kept in its dimension; each degenerate value is replaced
    by cos(π·u), u ~ U(0, 1), which is a draw from the map's invariant arcsine density,
    so the re-seeded sequence does not restart a transient. (Measured: in double precision
    cos∘arccos orbits of orders 2–5 did not degenerate in 20 000 sequences × 300 steps,
    so the guard is a safeguard; it also catches the starts 0 and ±1.)

    The recurrence is sequential along the particle index by definition; every step is
    vectorised over the dimensions.
    """
    x = np.clip(np.asarray(x0, dtype=float).copy(), -1.0, 1.0)
    if x.ndim != 1:
        raise ValueError(f"x0 must have shape (n_var,), got {x.shape}")
    if length < 0 or discard < 0:
        raise ValueError(f"length and discard must be >= 0, got {length} and {discard}")
    out = np.empty((length, x.size))
    for k in range(discard + length):
        if k > 0:
            x = chebyshev_map(x, order)
        bad = np.abs(x) == 1.0
        kept = k - discard
        if kept > 0:
            bad |= (out[:kept] == x).any(axis=0)
        if bad.any():
            x[bad] = np.cos(np.pi * rng.random(int(bad.sum())))
        if kept >= 0:
            out[kept] = x
    return out


def chebyshev_population(
    n_particles: int,
    lower: np.ndarray,
    upper: np.ndarray,
    order: float,
    pre_iterations: int,
    rng: np.random.Generator,
) -> np.ndarray:
    """Chaotic initial population: one Chebyshev sequence per dimension (paper §3.1.1–2).

    Parameters
    ----------
    n_particles : int
        P, the number of particles (iterates kept per dimension).
    lower, upper : numpy.ndarray, shape (n_var,)
        Box bounds.
    order : float
        Map order n, e.g. :func:`chaos_order` of the scene's density.
    pre_iterations : int
        M_pre, iterates discarded before the first particle (0 = no transient elimination).
    rng : numpy.random.Generator
        Draws x_0,d ~ U(−1, 1) per dimension d (and any re-seeding, see
        :func:`chebyshev_sequence`).

    Returns
    -------
    numpy.ndarray, shape (n_particles, n_var)
        X = (x + 1)/2·(ub − lb) + lb, inside the box: particle i holds iterate
        ``pre_iterations + i`` of every dimension's sequence.
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    x0 = rng.uniform(-1.0, 1.0, lower.shape[0])
    x = chebyshev_sequence(x0, order, int(n_particles), int(pre_iterations), rng)
    return np.clip((x + 1.0) / 2.0 * (upper - lower) + lower, lower, upper)


def bound_vertex_particles(
    count: int, lower: np.ndarray, upper: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """Particles at vertices of the box: the bound-vertex particles of paper §3.1.3.

    Parameters
    ----------
    count : int
        Number of particles.
    lower, upper : numpy.ndarray, shape (n_var,)
        Box bounds.
    rng : numpy.random.Generator
        Draws the mixed corners' patterns (nothing is drawn for ``count <= 2``).

    Returns
    -------
    numpy.ndarray, shape (count, n_var)
        Row 0 the all-lower corner, row 1 the all-upper corner, rows 2… mixed corners,
        each coordinate at its lower or its upper bound with probability ½ (independent
        patterns; with n_var ≥ 20 repeats are vanishingly rare).
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    count = int(count)
    fixed = np.stack([lower, upper])[: min(count, 2)]
    if count <= 2:
        return fixed.copy()
    at_upper = rng.random((count - 2, lower.shape[0])) < 0.5
    return np.concatenate([fixed, np.where(at_upper, upper, lower)])


def mantegna_sigma(beta: float) -> float:
    """σ_u of Mantegna's algorithm for the Lévy index β (paper §3.3.1).

    σ_u = [Γ(1+β)·sin(πβ/2) / (Γ((1+β)/2)·β·2^((β−1)/2))]^(1/β); 0.6966 for β = 1.5.
    """
    if not 0.0 < beta <= 2.0:
        raise ValueError(f"beta must be in (0, 2], got {beta!r}")
    num = gamma(1.0 + beta) * np.sin(np.pi * beta / 2.0)
    den = gamma((1.0 + beta) / 2.0) * beta * 2.0 ** ((beta - 1.0) / 2.0)
    return float((num / den) ** (1.0 / beta))


def levy_steps(shape: int | tuple[int, ...], beta: float, rng: np.random.Generator) -> np.ndarray:
    """Lévy-flight steps by Mantegna's algorithm: u/|v|^(1/β) (paper §3.3.1, [2]_).

    Parameters
    ----------
    shape : int or tuple of int
        Shape of the output.
    beta : float
        Lévy index β in (0, 2] (paper: 1.5).
    rng : numpy.random.Generator
        Draws u ~ N(0, σ_u²) (all of it first), then v ~ N(0, 1).

    Returns
    -------
    numpy.ndarray
        Steps whose tails fall as |s|^(−β): P(|step| > s) → (2/π)·Γ(β)·sin(πβ/2)·s^(−β),
        the tail of the standard symmetric β-stable law, which is what σ_u is chosen for.
        The paper's factor 0.01 (§3.3.1) is *not* included; the caller applies it.

    Notes
    -----
    A draw v = 0 (probability zero, but representable) is replaced by the smallest
    positive normal double, so that a step is always finite.
    """
    sigma = mantegna_sigma(beta)
    u = rng.normal(0.0, sigma, shape)
    v = np.abs(rng.normal(0.0, 1.0, shape))
    v = np.maximum(v, np.finfo(float).tiny)
    return u / v ** (1.0 / beta)
