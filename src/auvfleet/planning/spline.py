"""The path model (docs/model.md): knots to a uniform-parameter cubic spline, as one product.

With the uniform parameter u_k = k / (D + 1) the cubic spline through the control points
[start, knot_1, ..., knot_D, goal] is *linear* in them: its samples are B · C with a fixed
(S × (D + 2)) basis matrix B. The basis is obtained from scipy itself — the spline through
each unit vector — so it reproduces ``scipy.interpolate.CubicSpline`` (boundary condition
'not-a-knot' by default) exactly, and a whole swarm's paths are one matrix product.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicSpline


@lru_cache(maxsize=32)
def _basis(n_knots: int, n_samples: int, bc_type: str, derivative: int) -> np.ndarray:
    n_ctrl = n_knots + 2
    u_ctrl = np.linspace(0.0, 1.0, n_ctrl)
    u = np.linspace(0.0, 1.0, n_samples)
    # The spline through the k-th unit vector, evaluated at the samples, is column k of B.
    spline = CubicSpline(u_ctrl, np.eye(n_ctrl), bc_type=bc_type, axis=0)
    basis = spline(u, derivative) if derivative else spline(u)
    basis = np.ascontiguousarray(basis)
    basis.flags.writeable = False
    return basis


def spline_basis(
    n_knots: int, n_samples: int, bc_type: str = "not-a-knot", derivative: int = 0
) -> np.ndarray:
    """The basis matrix B, shape (n_samples, n_knots + 2), of the uniform cubic spline.

    ``B @ C`` with control points C (n_knots + 2, 3) gives the path's samples at the
    uniform parameters u = linspace(0, 1, n_samples); with ``derivative=1`` the
    derivative d p / d u. The result is cached and read-only.
    """
    if n_knots < 0 or n_samples < 2:
        raise ValueError("need n_knots >= 0 and n_samples >= 2")
    return _basis(int(n_knots), int(n_samples), bc_type, int(derivative))


@lru_cache(maxsize=32)
def _pieces(n_knots: int, n_samples: int, bc_type: str):
    n_ctrl = n_knots + 2
    u_ctrl = np.linspace(0.0, 1.0, n_ctrl)
    spline = CubicSpline(u_ctrl, np.eye(n_ctrl), bc_type=bc_type, axis=0)
    coef = np.ascontiguousarray(spline.c)  # (4, n_ctrl − 1, n_ctrl): per piece, per unit vector
    u = np.linspace(0.0, 1.0, n_samples)
    piece = np.clip(np.searchsorted(u_ctrl, u, side="right") - 1, 0, n_ctrl - 2)
    local = np.ascontiguousarray(u - u_ctrl[piece])
    for a in (coef, piece, local):
        a.flags.writeable = False
    return coef, piece.astype(np.int64), local


def spline_pieces(
    n_knots: int, n_samples: int, bc_type: str = "not-a-knot"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The spline's cubic pieces, for derivatives at the samples from few operations.

    Returns ``(coef, piece, local)``: ``coef`` (4, D + 1, D + 2) — piece j of the spline
    through control points C is Σ_q (coef[q, j] · C) · τ^(3 − q), τ = u − u_j — and, per
    sample, its piece (S,) and τ (S,). Cached and read-only.
    """
    return _pieces(int(n_knots), int(n_samples), bc_type)


def control_points(knots: np.ndarray, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """Stack [start, knots..., goal] per AUV.

    Parameters
    ----------
    knots : ndarray, shape (..., M, D, 3)
    starts, goals : ndarray, shape (M, 3)

    Returns
    -------
    ndarray, shape (..., M, D + 2, 3)
    """
    lead = knots.shape[:-2]
    s = np.broadcast_to(starts[:, None, :], (*lead, 1, 3))
    g = np.broadcast_to(goals[:, None, :], (*lead, 1, 3))
    return np.concatenate([s, knots, g], axis=-2)


def sample_paths(ctrl: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """Paths from control points: (..., D + 2, 3) → (..., S, 3) with basis (S, D + 2)."""
    return np.matmul(basis, ctrl)
