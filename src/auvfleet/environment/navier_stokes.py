"""Two-dimensional incompressible flow on a periodic square, in vorticity form (paper §2.3).

Each current layer is a 2-D flow governed by

    ∂ω/∂t + (U + u)·∇ω = ν ∇²ω,      ∇²ψ = −ω,   u = ∂ψ/∂y,   v = −∂ψ/∂x,

with U a uniform background current and u the velocity induced by the vorticity ω. The
solver is pseudo-spectral: derivatives in Fourier space, products on the grid, the 2/3 rule
against aliasing, and RK4 in integrating-factor form for time. The module also holds the
Lamb–Oseen vortex, the exact solution the solver is checked against and the building
block of the initial vorticity.

Arrays on the grid are indexed ``[iy, ix]``: rows along y (north), columns along x (east).
Units: metres, seconds.
"""

from __future__ import annotations

import numpy as np
import scipy.fft
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "lamb_oseen_velocity",
    "lamb_oseen_vorticity",
    "snapshot_times",
    "solve_vorticity_periodic",
]


def _vortex_arrays(centers, circulations, core_radii):
    centers = np.atleast_2d(np.asarray(centers, dtype=np.float64))
    circulations = np.atleast_1d(np.asarray(circulations, dtype=np.float64))
    core_radii = np.atleast_1d(np.asarray(core_radii, dtype=np.float64))
    if centers.ndim != 2 or centers.shape[1] != 2:
        raise ValueError(f"centers must have shape (K, 2), got {centers.shape}")
    k = centers.shape[0]
    if circulations.shape != (k,) or core_radii.shape != (k,):
        raise ValueError("centers, circulations and core_radii must describe the same vortices")
    if np.any(core_radii <= 0.0):
        raise ValueError("core radii must be positive")
    return centers, circulations, core_radii


def _core_area(core_radius: float, nu: float, t: NDArray[np.float64]) -> NDArray[np.float64]:
    a2 = core_radius**2 + 4.0 * nu * t
    if np.any(a2 <= 0.0):
        raise ValueError("r_c² + 4νt must be positive (negative time before the vortex formed)")
    return a2


def lamb_oseen_velocity(
    x: ArrayLike,
    y: ArrayLike,
    t: ArrayLike,
    centers: ArrayLike,
    circulations: ArrayLike,
    core_radii: ArrayLike,
    nu: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Velocity of a sum of Lamb–Oseen vortices in an unbounded plane.

    Each vortex has the azimuthal velocity
    ``u_θ(r, t) = Γ / (2π r) · (1 − exp(−r² / (r_c² + 4 ν t)))``,
    counter-clockwise for Γ > 0.

    Parameters
    ----------
    x, y : array_like
        Query coordinates [m]; any shapes that broadcast together and with ``t``.
    t : array_like
        Time since the vortices had core radius ``core_radii`` [s]; scalar or broadcastable.
    centers : array_like, shape (K, 2) or (2,)
        Vortex centres (x, y) [m].
    circulations : array_like, shape (K,) or scalar
        Circulations Γ [m²/s].
    core_radii : array_like, shape (K,) or scalar
        Core radii r_c at ``t = 0`` [m], positive.
    nu : float
        Kinematic (eddy) viscosity ν [m²/s].

    Returns
    -------
    u, v : ndarray
        Velocity components along x and y [m/s], with the broadcast shape of x, y and t.
        At a vortex centre that vortex contributes exactly 0.
    """
    centers, circulations, core_radii = _vortex_arrays(centers, circulations, core_radii)
    x, y, t = np.broadcast_arrays(
        np.asarray(x, dtype=np.float64),
        np.asarray(y, dtype=np.float64),
        np.asarray(t, dtype=np.float64),
    )
    u = np.zeros(x.shape)
    v = np.zeros(x.shape)
    for (cx, cy), gamma, rc in zip(centers, circulations, core_radii, strict=True):
        a2 = _core_area(rc, nu, t)
        dx = x - cx
        dy = y - cy
        s = (dx * dx + dy * dy) / a2
        # u_θ/r = Γ/(2π a²) · (1 − e^{−s})/s; the ratio tends to 1 as s → 0, so the field is
        # smooth through the centre instead of 0/0.
        ratio = np.ones_like(s)
        nz = s > 0.0
        ratio[nz] = -np.expm1(-s[nz]) / s[nz]
        omega_over_r = gamma / (2.0 * np.pi * a2) * ratio
        u -= omega_over_r * dy
        v += omega_over_r * dx
    return u, v


def lamb_oseen_vorticity(
    x: ArrayLike,
    y: ArrayLike,
    t: ArrayLike,
    centers: ArrayLike,
    circulations: ArrayLike,
    core_radii: ArrayLike,
    nu: float,
) -> NDArray[np.float64]:
    """Vorticity of a sum of Lamb–Oseen vortices, ``ω = Γ/(π a²) · exp(−r²/a²)``.

    Parameters
    ----------
    x, y, t, centers, circulations, core_radii, nu
        As in :func:`lamb_oseen_velocity`; ``a² = r_c² + 4 ν t``.

    Returns
    -------
    ndarray
        Vorticity ω = ∂v/∂x − ∂u/∂y [1/s], with the broadcast shape of x, y and t.
    """
    centers, circulations, core_radii = _vortex_arrays(centers, circulations, core_radii)
    x, y, t = np.broadcast_arrays(
        np.asarray(x, dtype=np.float64),
        np.asarray(y, dtype=np.float64),
        np.asarray(t, dtype=np.float64),
    )
    omega = np.zeros(x.shape)
    for (cx, cy), gamma, rc in zip(centers, circulations, core_radii, strict=True):
        a2 = _core_area(rc, nu, t)
        r2 = (x - cx) ** 2 + (y - cy) ** 2
        omega += gamma / (np.pi * a2) * np.exp(-r2 / a2)
    return omega


def snapshot_times(t_end: float, snapshot_dt: float) -> NDArray[np.float64]:
    """Times at which a run of length ``t_end`` stores its state.

    Parameters
    ----------
    t_end : float
        Length of the run [s], non-negative.
    snapshot_dt : float
        Spacing of the snapshots [s], positive.

    Returns
    -------
    ndarray, shape (nt,)
        ``0, Δt, 2Δt, …`` up to ``t_end``, each an exact multiple ``k·Δt`` (not a running
        sum, so no drift), followed by ``t_end`` itself when it is not a multiple of Δt.
    """
    if not (np.isfinite(t_end) and t_end >= 0.0):
        raise ValueError(f"t_end must be finite and non-negative, got {t_end}")
    if not (np.isfinite(snapshot_dt) and snapshot_dt > 0.0):
        raise ValueError(f"snapshot_dt must be finite and positive, got {snapshot_dt}")
    # A relative slack so that e.g. t_end = 400, Δt = 0.1 does not spawn a sliver step.
    slack = 1e-9
    n_full = int(np.floor(t_end / snapshot_dt + slack))
    times = snapshot_dt * np.arange(n_full + 1, dtype=np.float64)
    if t_end - times[-1] > slack * snapshot_dt:
        times = np.append(times, t_end)
    return times


class _SpectralOperators:
    """Wavenumbers, de-aliasing mask and the linear operator of one periodic square."""

    def __init__(self, n: int, length: float, nu: float, background: tuple[float, float]):
        spacing = length / n
        # rfft2 halves the last axis (x); the full axis is y.
        kx = (2.0 * np.pi * scipy.fft.rfftfreq(n, d=spacing))[np.newaxis, :]
        ky = (2.0 * np.pi * scipy.fft.fftfreq(n, d=spacing))[:, np.newaxis]
        k2 = kx**2 + ky**2
        # ψ̂ = ω̂/|k|²; the k = 0 mode of ψ is set to zero (see solve_vorticity_periodic).
        inv_k2 = np.divide(1.0, k2, out=np.zeros_like(k2), where=k2 > 0.0)
        # 2/3 rule: with |m| ≤ M and 3M < n, a quadratic product cannot alias back into the
        # kept band, so the truncated (Galerkin) system conserves energy exactly.
        m_keep = (n - 1) // 3
        mx = np.abs(scipy.fft.rfftfreq(n, d=1.0 / n))[np.newaxis, :]
        my = np.abs(scipy.fft.fftfreq(n, d=1.0 / n))[:, np.newaxis]
        self.mask = (mx <= m_keep) & (my <= m_keep)
        # The minus sign of −u·∇ω, folded into the de-aliasing product.
        self._neg_mask = -self.mask.astype(np.float64)
        # Viscosity and the uniform background advection are both linear with constant
        # coefficients, so the integrating factor treats them exactly: the background moves
        # the field as a pure phase shift, free of time-stepping error.
        self.linear = -nu * k2 - 1j * (kx * background[0] + ky * background[1])
        self.n = n
        # Spectral multipliers ω̂ → (û, v̂, ∂ω/∂x, ∂ω/∂y), with ψ̂ = ω̂/|k|² folded in, and a
        # buffer for them: the step is a few hundred small FFTs, so allocations show.
        self._to_fields = np.stack(
            np.broadcast_arrays(1j * ky * inv_k2, -1j * kx * inv_k2, 1j * kx, 1j * ky)
        )
        self._fields_hat = np.empty(self._to_fields.shape, dtype=np.complex128)

    def velocity(self, omega_hat: NDArray[np.complex128], workers: int):
        uv_hat = omega_hat * self._to_fields[:2]
        uv = scipy.fft.irfft2(uv_hat, s=(self.n, self.n), workers=workers)
        return uv[0], uv[1]

    def advection(self, omega_hat: NDArray[np.complex128], workers: int):
        """Fourier transform of −u·∇ω, de-aliased; u is the vorticity-induced velocity only."""
        np.multiply(omega_hat, self._to_fields, out=self._fields_hat)
        u, v, wx, wy = scipy.fft.irfft2(self._fields_hat, s=(self.n, self.n), workers=workers)
        # u·∇ω, in place in the transform's output.
        u *= wx
        v *= wy
        u += v
        return scipy.fft.rfft2(u, workers=workers) * self._neg_mask


def solve_vorticity_periodic(
    omega0: ArrayLike,
    length: float,
    nu: float,
    background: tuple[float, float],
    t_end: float,
    snapshot_dt: float,
    cfl: float = 0.5,
    *,
    workers: int = 1,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Solve 2-D incompressible flow in vorticity form on a periodic square.

    Integrates ``∂ω/∂t + (U + u)·∇ω = ν ∇²ω`` with a uniform background current U, where
    u is the velocity induced by ω through ``∇²ψ = −ω``, ``u = ∂ψ/∂y``, ``v = −∂ψ/∂x``.

    Parameters
    ----------
    omega0 : array_like, shape (n, n)
        Initial vorticity ω [1/s] on the nodes ``(ix·h, iy·h)``, ``h = length/n``,
        indexed ``[iy, ix]``. It must be periodic in both directions.
    length : float
        Side of the periodic square [m].
    nu : float
        Kinematic (eddy) viscosity ν [m²/s], non-negative.
    background : tuple of float
        Uniform background current (U_x, U_y) [m/s] that advects the vorticity.
    t_end : float
        Length of the run [s].
    snapshot_dt : float
        Spacing of the stored snapshots [s]; see :func:`snapshot_times`.
    cfl : float, optional
        Courant number: the step is at most ``cfl · h / max|U + u|``.
    workers : int, optional
        Threads for ``scipy.fft``. The result does not depend on it.

    Returns
    -------
    t : ndarray, shape (nt,)
        Snapshot times [s], starting at 0.
    u, v : ndarray, shape (nt, n, n)
        Velocity induced by the vorticity [m/s], indexed ``[it, iy, ix]``. The background
        U is *not* included: the total current is ``U + u``.

    Notes
    -----
    Pseudo-spectral in space: derivatives are exact for the Fourier modes kept, products are
    formed on the grid, and only modes with ``|m| ≤ (n − 1)//3`` in each direction are
    kept (the 2/3 rule), so the quadratic term does not alias. The initial field is
    truncated the same way.

    Time stepping is classical RK4 in integrating-factor form: viscosity and the background
    advection are linear with constant coefficients and are integrated exactly by the factor
    ``exp((−ν|k|² − i k·U) Δt)``; RK4 handles the self-advection ``−u·∇ω``. The step obeys
    the CFL limit on the total velocity ``|U + u|`` (the integrating factor removes the
    stability limit of the background, but not its effect on accuracy). At the start of each
    snapshot interval the limit is recomputed and the interval is split into equal steps, so
    snapshots fall exactly on ``k·snapshot_dt``.

    A periodic square carries no net circulation: the Fourier mode k = 0 of ω cannot produce
    a periodic velocity, so ψ̂(0) = 0 and the mean vorticity is removed. A field with
    circulation Γ_net in a square of side L therefore behaves as if a uniform vorticity
    −Γ_net/L² were added, which induces a solid-body rotation of speed ≈ Γ_net·r/(2L²) at
    distance r from the centre of vorticity. Periodic images of every vortex add a
    correction of relative order (r/L)⁴ beyond that.
    """
    omega0 = np.asarray(omega0, dtype=np.float64)
    if omega0.ndim != 2 or omega0.shape[0] != omega0.shape[1]:
        raise ValueError(f"omega0 must be a square (n, n) array, got shape {omega0.shape}")
    n = omega0.shape[0]
    if n < 4:
        raise ValueError("the grid needs at least 4 points per side")
    if not np.all(np.isfinite(omega0)):
        raise ValueError("omega0 contains non-finite values")
    if not (np.isfinite(length) and length > 0.0):
        raise ValueError(f"length must be positive, got {length}")
    if not (np.isfinite(nu) and nu >= 0.0):
        raise ValueError(f"nu must be non-negative, got {nu}")
    if not (0.0 < cfl <= 2.0):
        raise ValueError(f"cfl must be in (0, 2], got {cfl}")
    ubg, vbg = (float(c) for c in background)
    times = snapshot_times(t_end, snapshot_dt)

    ops = _SpectralOperators(n, length, nu, (ubg, vbg))
    spacing = length / n
    omega_hat = scipy.fft.rfft2(omega0, workers=workers) * ops.mask
    omega_hat[0, 0] = 0.0

    u_out = np.empty((times.size, n, n))
    v_out = np.empty((times.size, n, n))
    u_out[0], v_out[0] = ops.velocity(omega_hat, workers)
    for k in range(1, times.size):
        interval = times[k] - times[k - 1]
        speed = np.sqrt(np.max((u_out[k - 1] + ubg) ** 2 + (v_out[k - 1] + vbg) ** 2))
        n_steps = max(1, int(np.ceil(interval * speed / (cfl * spacing))))
        dt = interval / n_steps
        e_full = np.exp(ops.linear * dt)
        e_half = np.exp(ops.linear * (0.5 * dt))
        for _ in range(n_steps):
            k1 = dt * ops.advection(omega_hat, workers)
            k2 = dt * ops.advection(e_half * (omega_hat + 0.5 * k1), workers)
            k3 = dt * ops.advection(e_half * omega_hat + 0.5 * k2, workers)
            k4 = dt * ops.advection(e_full * omega_hat + e_half * k3, workers)
            omega_hat = e_full * omega_hat + (e_full * k1 + 2.0 * e_half * (k2 + k3) + k4) / 6.0
        u_out[k], v_out[k] = ops.velocity(omega_hat, workers)
    return times, u_out, v_out
