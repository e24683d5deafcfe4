"""Layered ocean currents (paper §2.3): the Navier–Stokes field and the frozen analytic mode.

The current is horizontal and organised in layers at heights ``z_l``. Each layer is a 2-D
flow: a uniform background ``U_l`` plus the flow of a set of Lamb–Oseen vortices.

- :class:`LayeredCurrent` stores snapshots of every layer on a regular (x, y) grid and
  interpolates them: bilinear in (x, y), linear in z between layers, linear in t between
  snapshots, held constant outside the grid, the layers and the snapshot times.
  :meth:`LayeredCurrent.from_navier_stokes` fills it by solving each layer with
  :func:`~auvfleet.environment.navier_stokes.solve_vorticity_periodic`.
- :class:`~auvfleet.environment.frozen_current.FrozenLambOseenCurrent` evaluates the
  vortices analytically, with no solver: centres carried by the background, cores
  spreading with time.

Both answer ``velocity(points, t)`` for points of shape ``(..., 3)`` in the ENU frame
(x east, y north, z up, metres; t in seconds) and return ``(..., 3)`` velocities [m/s]
with a zero vertical component.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auvfleet.environment.current_kernels import flatten_query, velocity_parallel, velocity_range
from auvfleet.environment.navier_stokes import (
    lamb_oseen_vorticity,
    solve_vorticity_periodic,
)

__all__ = ["LayeredCurrent", "Vortex", "as_gridded", "check_box", "layer_setup"]

# Below this many points, waking the worker threads costs more than it saves; on a shared
# machine the wake-up can take milliseconds.
_PARALLEL_MIN_POINTS = 8192


@dataclass(frozen=True)
class Vortex:
    """A Lamb–Oseen vortex of the initial current.

    Parameters
    ----------
    center : tuple of float
        Centre (x, y) at t = 0 [m].
    circulation : float
        Circulation Γ [m²/s]; positive is counter-clockwise seen from above.
    core_radius : float
        Core radius r_c at t = 0 [m], positive.
    layers : tuple of int or None
        Indices of the current layers the vortex lives in; None for every layer.
    """

    center: tuple[float, float]
    circulation: float
    core_radius: float
    layers: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        cx, cy = (float(c) for c in self.center)
        if not (math.isfinite(cx) and math.isfinite(cy)):
            raise ValueError(f"vortex centre must be finite, got {self.center}")
        if not math.isfinite(float(self.circulation)):
            raise ValueError("vortex circulation must be finite")
        if not (math.isfinite(float(self.core_radius)) and self.core_radius > 0.0):
            raise ValueError(f"vortex core radius must be positive, got {self.core_radius}")
        # Normalise so that equal vortices compare and hash equal whatever was passed in.
        object.__setattr__(self, "center", (cx, cy))
        object.__setattr__(self, "circulation", float(self.circulation))
        object.__setattr__(self, "core_radius", float(self.core_radius))
        if self.layers is not None:
            object.__setattr__(self, "layers", tuple(int(k) for k in self.layers))


@dataclass(frozen=True)
class _LayerVortices:
    """The vortices of one layer as arrays, shapes (K, 2), (K,), (K,)."""

    centers: NDArray[np.float64]
    circulations: NDArray[np.float64]
    core_radii: NDArray[np.float64]


def layer_setup(
    layers_z: ArrayLike, backgrounds: ArrayLike, vortices: Sequence[Vortex]
) -> tuple[NDArray[np.float64], NDArray[np.float64], list[_LayerVortices]]:
    """Validate the layer description and sort the vortices into their layers."""
    zs = np.asarray(layers_z, dtype=np.float64)
    if zs.ndim != 1 or zs.size < 1:
        raise ValueError("layers_z must be a non-empty 1-D sequence of heights")
    if zs.size > 1 and np.any(np.diff(zs) <= 0.0):
        raise ValueError("layers_z must be strictly increasing (bottom to top)")
    bg = np.asarray(backgrounds, dtype=np.float64)
    if bg.shape != (zs.size, 2):
        raise ValueError(f"backgrounds must have shape ({zs.size}, 2), got {bg.shape}")
    if not (np.all(np.isfinite(zs)) and np.all(np.isfinite(bg))):
        raise ValueError("layer heights and backgrounds must be finite")
    per_layer: list[list[Vortex]] = [[] for _ in range(zs.size)]
    for vortex in vortices:
        members = range(zs.size) if vortex.layers is None else vortex.layers
        for k in members:
            if not 0 <= k < zs.size:
                raise ValueError(f"vortex layer index {k} is not in [0, {zs.size})")
            per_layer[k].append(vortex)
    groups = [
        _LayerVortices(
            centers=np.array([vx.center for vx in group], dtype=np.float64).reshape(-1, 2),
            circulations=np.array([vx.circulation for vx in group], dtype=np.float64),
            core_radii=np.array([vx.core_radius for vx in group], dtype=np.float64),
        )
        for group in per_layer
    ]
    return zs, bg, groups


def check_box(name: str, interval: ArrayLike) -> tuple[float, float]:
    lo, hi = (float(c) for c in interval)
    if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
        raise ValueError(f"{name} must be an interval (min, max) with max > min, got {interval}")
    return lo, hi


def as_gridded(field) -> LayeredCurrent:
    """A :class:`LayeredCurrent` for ``field``: itself, or the analytic field sampled on its
    snapshot grid (what compiled kernels can look up)."""
    if isinstance(field, LayeredCurrent):
        return field
    return LayeredCurrent(**field.snapshots())


def _inverse_mean_step(nodes: NDArray[np.float64]) -> float:
    """(n − 1)/span of increasing nodes, the kernel's first guess of a cell; 0 for one node."""
    return (nodes.size - 1) / float(nodes[-1] - nodes[0]) if nodes.size > 1 else 0.0


def _uniform_axis(name: str, nodes: ArrayLike) -> NDArray[np.float64]:
    axis = np.array(nodes, dtype=np.float64)
    if axis.ndim != 1 or axis.size < 2:
        raise ValueError(f"{name} must be 1-D with at least 2 nodes")
    steps = np.diff(axis)
    if not (np.all(np.isfinite(axis)) and np.all(steps > 0.0)):
        raise ValueError(f"{name} must be finite and strictly increasing")
    # The kernel locates cells by index arithmetic, which needs equal spacing.
    if np.max(np.abs(steps - steps.mean())) > 1e-6 * steps.mean():
        raise ValueError(f"{name} must be uniformly spaced")
    return axis


def _increasing_axis(name: str, nodes: ArrayLike) -> NDArray[np.float64]:
    axis = np.array(nodes, dtype=np.float64)
    if axis.ndim != 1 or axis.size < 1:
        raise ValueError(f"{name} must be 1-D and non-empty")
    if not np.all(np.isfinite(axis)) or np.any(np.diff(axis) <= 0.0):
        raise ValueError(f"{name} must be finite and strictly increasing")
    return axis


class LayeredCurrent:
    """Layered current stored as snapshots on a regular grid, interpolated on demand.

    Parameters
    ----------
    x : array_like, shape (nx,)
        Uniformly spaced, increasing grid coordinates along x (east) [m], nx ≥ 2.
    y : array_like, shape (ny,)
        Uniformly spaced, increasing grid coordinates along y (north) [m], ny ≥ 2.
    layers_z : array_like, shape (nl,)
        Strictly increasing layer heights [m] (z up).
    t : array_like, shape (nt,)
        Strictly increasing snapshot times [s].
    u, v : array_like, shape (nt, nl, ny, nx)
        East and north velocity [m/s] at every snapshot, layer and node.
    snapshot_dt : float, optional
        Nominal spacing of the snapshots [s]; by default ``t[1] − t[0]`` (0 for a single
        snapshot).

    Attributes
    ----------
    x, y, layers_z, t : ndarray
        As given, read-only.
    u, v : ndarray, shape (nt, nl, ny, nx)
        Read-only float64 views of the stored field [m/s].
    snapshot_dt : float
        Snapshot spacing [s].

    Notes
    -----
    :meth:`velocity` interpolates bilinearly in (x, y), clamping to the grid's edge values
    outside it, linearly in z between layers (constant below the lowest and above the
    highest), and linearly in t between snapshots (held before ``t[0]`` and after
    ``t[-1]``). Every interpolated value is a convex combination of stored vectors, so its
    speed never exceeds :attr:`max_speed`.

    Instances are immutable; ``LayeredCurrent(**current.snapshots())`` rebuilds one.
    """

    def __init__(
        self,
        x: ArrayLike,
        y: ArrayLike,
        layers_z: ArrayLike,
        t: ArrayLike,
        u: ArrayLike,
        v: ArrayLike,
        snapshot_dt: float | None = None,
    ) -> None:
        self.x = _uniform_axis("x", x)
        self.y = _uniform_axis("y", y)
        self.layers_z = _increasing_axis("layers_z", layers_z)
        self.t = _increasing_axis("t", t)
        shape = (self.t.size, self.layers_z.size, self.y.size, self.x.size)
        u = np.asarray(u, dtype=np.float64)
        v = np.asarray(v, dtype=np.float64)
        if u.shape != shape or v.shape != shape:
            raise ValueError(f"u and v must have shape (nt, nl, ny, nx) = {shape}")
        if not (np.all(np.isfinite(u)) and np.all(np.isfinite(v))):
            raise ValueError("u and v must be finite")
        # u and v interleaved in one array: the kernel then fetches both components of a
        # node from the same cache line, which matters for random access to a large field.
        self._uv = np.empty((*shape, 2))
        self._uv[..., 0] = u
        self._uv[..., 1] = v
        for array in (self.x, self.y, self.layers_z, self.t, self._uv):
            array.flags.writeable = False
        self.u = self._uv[..., 0]
        self.v = self._uv[..., 1]
        # What the kernel needs to locate a query: x and y cells by index arithmetic on the
        # uniform grid, and first guesses for the z and t brackets.
        self._geometry = np.array(
            [
                self.x[0],
                (self.x.size - 1) / (self.x[-1] - self.x[0]),
                self.y[0],
                (self.y.size - 1) / (self.y[-1] - self.y[0]),
                _inverse_mean_step(self.layers_z),
                _inverse_mean_step(self.t),
            ]
        )
        if snapshot_dt is None:
            snapshot_dt = float(self.t[1] - self.t[0]) if self.t.size > 1 else 0.0
        self.snapshot_dt = float(snapshot_dt)

    @classmethod
    def from_navier_stokes(
        cls,
        layers_z: ArrayLike,
        backgrounds: ArrayLike,
        vortices: Sequence[Vortex],
        nu: float,
        domain_x: tuple[float, float],
        domain_y: tuple[float, float],
        margin: float,
        grid: int,
        duration: float,
        snapshot_dt: float,
        cfl: float = 0.5,
    ) -> LayeredCurrent:
        """Solve every layer on a periodic square around the domain and store the result.

        Parameters
        ----------
        layers_z : array_like, shape (nl,)
            Strictly increasing layer heights [m].
        backgrounds : array_like, shape (nl, 2)
            Uniform background current (U_x, U_y) of each layer [m/s], bottom to top.
        vortices : sequence of Vortex
            Initial vortices; each lives in the layers it names (all when ``layers`` is None).
        nu : float
            Eddy viscosity ν [m²/s].
        domain_x, domain_y : tuple of float
            The domain box (min, max) along x and y [m].
        margin : float
            Extra water on each side of the box inside the periodic square [m].
        grid : int
            Solver nodes per side of the periodic square.
        duration : float
            Simulated time [s]; the field is held constant after it.
        snapshot_dt : float
            Spacing of the stored snapshots [s].
        cfl : float, optional
            Courant number of the solver.

        Returns
        -------
        LayeredCurrent
            The stored field covers the box with at least one node beyond each side.

        Notes
        -----
        The periodic square has side ``S = max(x_max − x_min, y_max − y_min) + 2·margin``
        and is centred on the box; its spacing is ``S / grid``. The initial vorticity of a
        layer is the sum of its Lamb–Oseen vortices and their eight nearest periodic images,
        so it is smooth across the periodic boundary. Consequences of periodicity, all
        documented in :func:`solve_vorticity_periodic`: a layer's net circulation Γ_net is
        removed (a solid-body correction of about Γ_net·r/(2S²)), and a vortex carried out
        of the square by the background re-enters it on the opposite side after travelling
        S. A larger margin reduces both.
        """
        zs, bg, groups = layer_setup(layers_z, backgrounds, vortices)
        x_lo, x_hi = check_box("domain_x", domain_x)
        y_lo, y_hi = check_box("domain_y", domain_y)
        if not (math.isfinite(margin) and margin >= 0.0):
            raise ValueError(f"margin must be non-negative, got {margin}")
        if int(grid) != grid or grid < 8:
            raise ValueError(f"grid must be an integer ≥ 8, got {grid}")
        grid = int(grid)
        side = max(x_hi - x_lo, y_hi - y_lo) + 2.0 * margin
        spacing = side / grid
        origin = np.array([0.5 * (x_lo + x_hi - side), 0.5 * (y_lo + y_hi - side)])
        nodes = np.arange(grid) * spacing
        sq_x, sq_y = np.meshgrid(origin[0] + nodes, origin[1] + nodes)

        def covering(lo: float, hi: float, start: float) -> NDArray[np.int64]:
            # Node indices from one beyond `lo` to one beyond `hi`; the slack keeps a node
            # that sits on the boundary up to round-off from being counted as outside it.
            first = math.floor((lo - start) / spacing + 1e-9) - 1
            last = math.ceil((hi - start) / spacing - 1e-9) + 1
            return np.arange(first, last + 1)

        kx = covering(x_lo, x_hi, origin[0])
        ky = covering(y_lo, y_hi, origin[1])
        # Indices wrap because the field is periodic; this also holds for a zero margin.
        take = np.ix_(ky % grid, kx % grid)
        shifts = spacing * grid * np.array([(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)])

        u_layers, v_layers = [], []
        for group, (ubg, vbg) in zip(groups, bg, strict=True):
            omega0 = np.zeros((grid, grid))
            if group.circulations.size:
                # Bring each centre into the square first, then add its 3 × 3 images.
                centers = origin + np.mod(group.centers - origin, side)
                omega0 = lamb_oseen_vorticity(
                    sq_x,
                    sq_y,
                    0.0,
                    (centers[np.newaxis, :, :] + shifts[:, np.newaxis, :]).reshape(-1, 2),
                    np.tile(group.circulations, len(shifts)),
                    np.tile(group.core_radii, len(shifts)),
                    nu,
                )
            times, u, v = solve_vorticity_periodic(
                omega0, side, nu, (ubg, vbg), duration, snapshot_dt, cfl
            )
            u_layers.append(u[:, take[0], take[1]] + ubg)
            v_layers.append(v[:, take[0], take[1]] + vbg)
        return cls(
            x=origin[0] + kx * spacing,
            y=origin[1] + ky * spacing,
            layers_z=zs,
            t=times,
            u=np.stack(u_layers, axis=1),
            v=np.stack(v_layers, axis=1),
            snapshot_dt=snapshot_dt,
        )

    @cached_property
    def max_speed(self) -> float:
        """Largest stored current speed ``max sqrt(u² + v²)`` [m/s]; no query exceeds it."""
        return float(np.sqrt(np.max(np.einsum("...c,...c->...", self._uv, self._uv))))

    def velocity(self, points: ArrayLike, t: ArrayLike = 0.0) -> NDArray[np.float64]:
        """Current velocity at points and times.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Positions (x, y, z) [m], any leading shape.
        t : array_like, optional
            Time [s]: a scalar, or an array broadcastable to ``points.shape[:-1]``.

        Returns
        -------
        ndarray, shape (..., 3)
            Velocity (u, v, w) [m/s] with w = 0; NaN where a coordinate or the time is NaN.
        """
        flat, tq, lead = flatten_query(points, t)
        out = np.empty(flat.shape)
        inputs = (flat, tq, self._geometry, self.layers_z, self.t, self._uv, out)
        if flat.shape[0] < _PARALLEL_MIN_POINTS:
            velocity_range(0, flat.shape[0], *inputs)
        else:
            velocity_parallel(*inputs)
        return out.reshape((*lead, 3))

    def kernel_arrays(self) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """``(geometry, layers_z, t, uv)`` for numba kernels that look the current up inline.

        ``geometry`` is (x0, 1/dx, y0, 1/dy, first-guess 1/dz, first-guess 1/dt); ``uv`` is
        the field laid out (nt, ny, nx, nl, 2). Use with :func:`current_at` (and
        ``uv.reshape(-1)``, taken once) inside a jitted loop. A path looks up nodes close
        to its last ones at a slowly advancing time; with the layers of a node side by side
        (and a clamped bracket read at one end only) a planner's swarm misses the cache
        about a quarter less often in this large field than with the (nt, nl, ny, nx)
        layout of :attr:`u`, :attr:`v`. The copy is made once and kept.
        """
        return self._geometry, self.layers_z, self.t, self._uv_by_node

    @cached_property
    def _uv_by_node(self) -> NDArray[np.float64]:
        uvn = np.ascontiguousarray(self._uv.transpose(0, 2, 3, 1, 4))
        uvn.flags.writeable = False
        return uvn

    def snapshots(self) -> dict[str, NDArray[np.float64]]:
        """The stored field for export: fresh, writable copies.

        Returns
        -------
        dict
            ``x`` (nx,), ``y`` (ny,), ``layers_z`` (nl,) [m], ``t`` (nt,) [s], and ``u``,
            ``v`` (nt, nl, ny, nx) [m/s].
        """
        return {
            "x": self.x.copy(),
            "y": self.y.copy(),
            "layers_z": self.layers_z.copy(),
            "t": self.t.copy(),
            "u": np.ascontiguousarray(self.u),
            "v": np.ascontiguousarray(self.v),
        }
