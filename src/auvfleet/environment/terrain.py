"""The seabed: a height map on a regular grid with bilinear queries (Sun & Lv 2025 §2.1)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter

from auvfleet.environment._grid import bilinear


@dataclass(frozen=True)
class SeamountShape:
    """A Gaussian seamount: H = h·exp(−(x−x0)²/(2σx²) − (y−y0)²/(2σy²)) [m]."""

    center: tuple[float, float]
    height: float
    sigma: tuple[float, float]


def base_wave(x: np.ndarray, y: np.ndarray, amplitude: float, scale: float, offset: float):
    """The deterministic part of H_base of §2.1 [m] at (x, y) [m]."""
    xs = x / scale
    ys = y / scale
    rs = np.hypot(xs, ys)
    return (
        amplitude
        * (
            np.sin(ys + 10.0)
            + 0.2 * np.sin(xs)
            + 0.1 * np.cos(0.6 * rs)
            + 1.1 * np.cos(ys)
            + np.sin(0.1 * rs)
        )
        + offset
    )


def smoothed_noise(
    shape: tuple[int, int], std: float, length_cells: float, rng: np.random.Generator
) -> np.ndarray:
    """White noise smoothed by a Gaussian kernel, rescaled to standard deviation ``std``.

    Decision (docs/model.md, §2.1): per-cell white noise of the paper's size would be a bed
    of spikes, so the noise has correlation length ``length_cells`` (kernel sigma, in grid
    cells).
    """
    if std == 0.0:
        return np.zeros(shape)
    white = rng.standard_normal(shape)
    smooth = gaussian_filter(white, sigma=length_cells, mode="reflect")
    return smooth * (std / smooth.std())


class Terrain:
    """Seabed height H(x, y) on a regular grid, queried by bilinear interpolation.

    Parameters
    ----------
    x, y : ndarray, shapes (nx,) and (ny,)
        Uniformly spaced node coordinates [m].
    heights : ndarray, shape (ny, nx)
        Seabed height z [m] (positive up) at the nodes, row index along y.
    base : ndarray, shape (ny, nx), optional
        The base terrain H_base without seamounts (procedural terrain only); dynamic
        obstacles keep their clearance above it (§2.2.2). Defaults to ``heights``.
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, heights: np.ndarray, base=None):
        self.x = np.asarray(x, dtype=np.float64)
        self.y = np.asarray(y, dtype=np.float64)
        self.heights = np.ascontiguousarray(heights, dtype=np.float64)
        if self.heights.shape != (self.y.size, self.x.size):
            raise ValueError(
                f"heights has shape {self.heights.shape}, expected {(self.y.size, self.x.size)}"
            )
        self.base = self.heights if base is None else np.ascontiguousarray(base, np.float64)
        # The floor that moving obstacles keep above: the higher of base and seabed, so
        # neither the base terrain of §2.2.2 nor a seamount is entered.
        self.floor = np.maximum(self.base, self.heights)

    @property
    def resolution(self) -> tuple[float, float]:
        """Grid spacing (dx, dy) [m]."""
        return float(self.x[1] - self.x[0]), float(self.y[1] - self.y[0])

    def height(self, xy) -> np.ndarray:
        """Seabed height z [m] at points ``xy`` of shape (..., 2) or (..., 3) (z ignored)."""
        xy = np.asarray(xy, dtype=np.float64)
        return bilinear(self.heights, self.x, self.y, xy[..., 0], xy[..., 1])

    def floor_height(self, xy) -> np.ndarray:
        """Height [m] that moving obstacles must keep above (before their margin)."""
        xy = np.asarray(xy, dtype=np.float64)
        return bilinear(self.floor, self.x, self.y, xy[..., 0], xy[..., 1])

    @classmethod
    def procedural(
        cls,
        x: np.ndarray,
        y: np.ndarray,
        *,
        amplitude: float,
        scale: float,
        offset: float,
        noise_std: float,
        noise_length: float,
        roughness_std: float,
        seamounts: Sequence[SeamountShape] = (),
        rng: np.random.Generator,
    ) -> Terrain:
        """The composite terrain H_total of §2.1 on the grid ``x`` × ``y``.

        H_total = max(H_base, max_i H_peak_i) + roughness, with H_base the base wave
        plus smoothed noise. Both noise fields are drawn once from ``rng``.
        """
        gx, gy = np.meshgrid(x, y)
        dx = float(x[1] - x[0])
        base = base_wave(gx, gy, amplitude, scale, offset)
        base = base + smoothed_noise(gx.shape, noise_std, noise_length / dx, rng)
        composite = base.copy()
        for mount in seamounts:
            # A seamount far off (centre 1e300 m) or a needle (sigma 1e-300 m) overflows
            # to exp(-inf) = 0, harmlessly; only its centre's 0/0 needs its height back.
            with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
                peak = mount.height * np.exp(
                    -((gx - mount.center[0]) ** 2) / (2.0 * mount.sigma[0] ** 2)
                    - (gy - mount.center[1]) ** 2 / (2.0 * mount.sigma[1] ** 2)
                )
            peak[np.isnan(peak)] = mount.height
            np.maximum(composite, peak, out=composite)
        if roughness_std > 0:
            composite = composite + rng.normal(0.0, roughness_std, gx.shape)
        return cls(x, y, composite, base=base)
