"""The frozen analytic mode of the layered current (paper §2.3): Lamb–Oseen vortices carried
by each layer's background, with no solver."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auvfleet.environment.current_kernels import bracket_numpy, flatten_query
from auvfleet.environment.currents import Vortex, check_box, layer_setup
from auvfleet.environment.navier_stokes import lamb_oseen_velocity, snapshot_times

__all__ = ["FrozenLambOseenCurrent"]

# max over s of (1 − exp(−s²))/s, reached at s ≈ 1.1209: the peak azimuthal speed of a
# Lamb–Oseen vortex is this times Γ/(2π a). Rounded up so that bounds built on it hold.
_LAMB_OSEEN_PEAK = 0.63818


class FrozenLambOseenCurrent:
    """Analytic layered current: background plus Lamb–Oseen vortices, no solver.

    In layer l at time t the velocity is ``U_l + Σ_k u_LO(x − c_k − U_l·t, t)``: each
    vortex's centre is carried by the layer's background and its core spreads as
    ``a² = r_c² + 4νt``. Between layers the velocity is linear in z; below the lowest and
    above the highest layer it is that layer's. Time is clamped to ``[0, duration]``, as the
    stored field of :class:`LayeredCurrent` is held outside its snapshots.

    Parameters
    ----------
    layers_z : array_like, shape (nl,)
        Strictly increasing layer heights [m].
    backgrounds : array_like, shape (nl, 2)
        Uniform background current (U_x, U_y) of each layer [m/s].
    vortices : sequence of Vortex
        The vortices; each lives in the layers it names (all when ``layers`` is None).
    nu : float
        Eddy viscosity ν [m²/s], non-negative.
    domain_x, domain_y : tuple of float
        The domain box (min, max) along x and y [m]; used for :meth:`snapshots`.
    duration : float
        Time span covered [s].
    snapshot_dt : float
        Spacing of the snapshots that :meth:`snapshots` samples [s].
    spacing : float, optional
        Largest node spacing of the :meth:`snapshots` grid [m]; the grid spans the box
        exactly, so the actual spacing may be slightly smaller.

    Notes
    -----
    Unlike the periodic solver this is the free-space solution: no images, no removed net
    circulation, and no interaction between vortices (each keeps its shape and only drifts
    with the background). It is the exact solution for a single vortex and a cheap
    approximation for several well-separated ones.
    """

    def __init__(
        self,
        layers_z: ArrayLike,
        backgrounds: ArrayLike,
        vortices: Sequence[Vortex],
        nu: float,
        domain_x: tuple[float, float],
        domain_y: tuple[float, float],
        duration: float,
        snapshot_dt: float,
        spacing: float = 2.0,
    ) -> None:
        self.layers_z, self.backgrounds, self._groups = layer_setup(layers_z, backgrounds, vortices)
        self.vortices = tuple(vortices)
        if not (math.isfinite(nu) and nu >= 0.0):
            raise ValueError(f"nu must be non-negative, got {nu}")
        self.nu = float(nu)
        self.domain_x = check_box("domain_x", domain_x)
        self.domain_y = check_box("domain_y", domain_y)
        if not (math.isfinite(spacing) and spacing > 0.0):
            raise ValueError(f"spacing must be positive, got {spacing}")
        self.spacing = float(spacing)
        self.duration = float(duration)
        self.snapshot_dt = float(snapshot_dt)
        self.t = snapshot_times(self.duration, self.snapshot_dt)
        self.x = self._axis(self.domain_x)
        self.y = self._axis(self.domain_y)
        for array in (self.layers_z, self.backgrounds, self.t, self.x, self.y):
            array.flags.writeable = False

    def _axis(self, interval: tuple[float, float]) -> NDArray[np.float64]:
        lo, hi = interval
        count = math.ceil((hi - lo) / self.spacing - 1e-9) + 1
        return np.linspace(lo, hi, max(count, 2))

    def _layer_velocity(self, layer: int, x, y, t) -> tuple[NDArray, NDArray]:
        ubg, vbg = self.backgrounds[layer]
        group = self._groups[layer]
        x, y, t = np.broadcast_arrays(x, y, t)
        if group.circulations.size == 0:
            return np.full(x.shape, ubg), np.full(x.shape, vbg)
        # Moving the query point back by U·t is the same as moving every centre forward.
        u, v = lamb_oseen_velocity(
            x - ubg * t,
            y - vbg * t,
            t,
            group.centers,
            group.circulations,
            group.core_radii,
            self.nu,
        )
        return u + ubg, v + vbg

    @property
    def max_speed(self) -> float:
        """Upper bound on the current speed [m/s], valid for every query.

        Per layer, ``|U_l| + Σ_k 0.6382·|Γ_k| / (2π r_c,k)``: each vortex peaks at the
        start, when its core is smallest. Linear blending in z cannot exceed the larger
        of the two layers.
        """
        bounds = []
        for bg, group in zip(self.backgrounds, self._groups, strict=True):
            peaks = _LAMB_OSEEN_PEAK * np.abs(group.circulations) / (2.0 * np.pi * group.core_radii)
            bounds.append(float(np.hypot(*bg)) + float(np.sum(peaks)))
        return max(bounds)

    def velocity(self, points: ArrayLike, t: ArrayLike = 0.0) -> NDArray[np.float64]:
        """Current velocity at points and times.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Positions (x, y, z) [m], any leading shape.
        t : array_like, optional
            Time [s]: a scalar, or an array broadcastable to ``points.shape[:-1]``;
            clamped to ``[0, duration]``.

        Returns
        -------
        ndarray, shape (..., 3)
            Velocity (u, v, w) [m/s] with w = 0; NaN where a coordinate or the time is NaN.
        """
        flat, tq, lead = flatten_query(points, t)
        tq = np.clip(np.broadcast_to(tq, flat.shape[:1]), 0.0, self.duration)
        iz0, iz1, wz = bracket_numpy(self.layers_z, flat[:, 2])
        out = np.zeros(flat.shape)
        for layer in range(self.layers_z.size):
            # With a single layer iz0 = iz1 = 0 and wz = 0, so the weight is 1 everywhere.
            weight = np.where(iz0 == layer, 1.0 - wz, 0.0) + np.where(iz1 == layer, wz, 0.0)
            used = weight > 0.0
            if not np.any(used):
                continue
            u, v = self._layer_velocity(layer, flat[used, 0], flat[used, 1], tq[used])
            out[used, 0] += weight[used] * u
            out[used, 1] += weight[used] * v
        out[np.isnan(flat).any(axis=1) | np.isnan(tq)] = np.nan
        return out.reshape((*lead, 3))

    def snapshots(self) -> dict[str, NDArray[np.float64]]:
        """The analytic field sampled on the layer grid, in :class:`LayeredCurrent`'s layout.

        Returns
        -------
        dict
            ``x`` (nx,), ``y`` (ny,), ``layers_z`` (nl,) [m], ``t`` (nt,) [s], and ``u``,
            ``v`` (nt, nl, ny, nx) [m/s], where x, y span the domain box at no more than
            ``spacing`` and t is every ``snapshot_dt`` up to ``duration``.
        """
        shape = (self.t.size, self.layers_z.size, self.y.size, self.x.size)
        u = np.empty(shape)
        v = np.empty(shape)
        gx, gy = np.meshgrid(self.x, self.y)
        tt = self.t[:, np.newaxis, np.newaxis]
        for layer in range(self.layers_z.size):
            u[:, layer], v[:, layer] = self._layer_velocity(layer, gx, gy, tt)
        return {
            "x": self.x.copy(),
            "y": self.y.copy(),
            "layers_z": np.array(self.layers_z),
            "t": self.t.copy(),
            "u": u,
            "v": v,
        }
