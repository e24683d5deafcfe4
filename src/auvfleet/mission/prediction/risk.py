"""Collision risk of a predicted obstacle: the probability it comes within reach (§4.3).

:func:`collision_probability` turns a predicted position and its standard deviation into
the probability that an obstacle comes within a given distance of an AUV.

References
----------
.. [1] Johnson, N. L., Kotz, S. & Balakrishnan, N. (1995). *Continuous Univariate
   Distributions*, vol. 2, 2nd ed. Wiley, ch. 29 (non-central χ² and χ).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["collision_probability"]


def collision_probability(pred_positions, pred_std, auv_positions, radius_sum) -> np.ndarray:
    """Probability that an obstacle comes within ``radius_sum`` of an AUV (§4.3).

    The obstacle's centre is X ~ N(μ, σ²·I₃) (isotropic Gaussian, σ per axis); the AUV is
    at a. With δ = ‖μ − a‖/σ and ρ = r/σ, ‖X − a‖/σ follows the non-central chi
    distribution with 3 degrees of freedom, whose CDF has the closed form

        P(‖X − a‖ ≤ r) = Φ(ρ − δ) − Φ(−ρ − δ) − [φ(ρ − δ) − φ(ρ + δ)] / δ,

    equal to ``scipy.stats.ncx2.cdf(ρ², 3, δ²)`` (Johnson, Kotz & Balakrishnan 1995,
    ch. 29) but cheaper to evaluate; at δ → 0 it tends to
    2Φ(ρ) − 1 − 2ρφ(ρ) (the central chi CDF), used for δ < 1e−6; at σ = 0 it is the
    indicator of ‖μ − a‖ ≤ r; where δ − ρ > 9 it is below Φ(−9) ≈ 1e−19 and returned as
    0. One compiled pass per element (a numba ufunc).

    Parameters
    ----------
    pred_positions : array_like, shape (..., 3)
        Predicted obstacle centres μ [m], e.g. (steps, N, 3).
    pred_std : array_like
        σ [m], broadcastable to ``pred_positions.shape[:-1]``, e.g. (steps, N).
    auv_positions : array_like, shape (..., 3)
        AUV positions a [m], broadcastable against ``pred_positions`` — e.g. (steps, 1, 3)
        for one AUV's rollout, or (K, steps, 1, 3) for K candidate rollouts.
    radius_sum : float or array_like
        Collision distance r [m] (obstacle radius + AUV radius, plus any margin),
        broadcastable against the result.

    Returns
    -------
    ndarray
        Probabilities in [0, 1] of the broadcast shape (a scalar for scalar inputs); NaN
        where an input is NaN.
    """
    mu = np.asarray(pred_positions, dtype=np.float64)
    a = np.asarray(auv_positions, dtype=np.float64)
    dist = np.sqrt(np.sum((mu - a) ** 2, axis=-1))
    return _noncentral_chi3_cdf(dist, np.asarray(pred_std, np.float64), radius_sum)


_SQRT_HALF = math.sqrt(0.5)
_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)


@numba.vectorize(["float64(float64, float64, float64)"], cache=True)
def _noncentral_chi3_cdf(dist, sigma, r):  # pragma: no cover - jit
    """P(‖X − a‖ ≤ r) for X ~ N(μ, σ² I₃), ‖μ − a‖ = dist: the closed form above."""
    if math.isnan(dist) or math.isnan(sigma) or math.isnan(r):
        return math.nan
    if sigma <= 0.0:
        return 1.0 if dist <= r else 0.0
    delta = dist / sigma
    rho = r / sigma
    if delta - rho > 9.0:  # p <= Φ(ρ − δ) < 1.2e−19: far away, skip the special functions
        return 0.0
    if delta < 1e-6:  # central chi: 2Φ(ρ) − 1 − 2ρφ(ρ)
        p = math.erf(rho * _SQRT_HALF) - 2.0 * rho * _INV_SQRT_2PI * math.exp(-0.5 * rho * rho)
    else:
        lo = rho - delta
        hi = rho + delta
        p = (
            0.5 * math.erfc(-lo * _SQRT_HALF)
            - 0.5 * math.erfc(hi * _SQRT_HALF)
            - _INV_SQRT_2PI * (math.exp(-0.5 * lo * lo) - math.exp(-0.5 * hi * hi)) / delta
        )
    return min(max(p, 0.0), 1.0)
