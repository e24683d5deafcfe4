"""The scene's current: a frozen stack of 2–3 uniform layers with 2–4 Lamb–Oseen vortices."""

from __future__ import annotations

import math

import numpy as np

from auvfleet.environment.random_scenes.render import _v
from auvfleet.environment.random_scenes.scales import _Scales, _sig


def _current_lines(
    rng: np.random.Generator, s: _Scales, max_current: float | None = None
) -> tuple[list[str], str]:
    """The [current] section: frozen, 2–3 layers, 2–4 vortices; and a summary.

    ``max_current`` (a fraction of the AUVs' cruise speed ``s.speed``), when given, scales
    every layer's background and every vortex's swirl by one factor ≤ 1 so that the
    current's speed stays below it everywhere: on each layer the background plus the
    peak swirl of every vortex on that layer bounds the speed (the triangle inequality),
    and between layers the current is interpolated. The draws are the same with or without
    it (the scaling comes after them), so only the current's strength changes.
    """
    L, D, nd = s.size, s.depth, s.decimals
    n_layers = int(rng.integers(2, 4))
    if n_layers == 2:
        bands = [(0.15, 0.35), (0.65, 0.85)]
    else:
        bands = [(0.1, 0.25), (0.4, 0.6), (0.75, 0.9)]
    zs = [_sig(rng.uniform(a, b) * D) for a, b in bands]
    speeds = np.sort(rng.uniform(0.0, 0.5, n_layers)) * s.speed  # stronger towards the top
    heading = rng.uniform(0.0, 2.0 * math.pi)
    angles = [heading + rng.normal(0.0, 0.4) for _ in range(n_layers)]
    n_vortices = int(rng.integers(2, 5))
    vortices = []
    for _ in range(n_vortices):
        core = _sig(rng.uniform(0.06, 0.12) * L)
        peak = rng.uniform(0.1, 0.25) * s.speed  # the Lamb–Oseen vortex's fastest swirl
        sign = 1.0 if rng.random() < 0.5 else -1.0
        first = int(rng.integers(n_layers))
        last = int(rng.integers(first, n_layers))
        center = [round(float(c), nd) for c in rng.uniform(0.1 * L, 0.9 * L, 2)]
        vortices.append((core, peak, sign, first, last, center))
    scale = 1.0
    if max_current is not None:
        bound = max(
            speeds[k] + sum(v[1] for v in vortices if v[3] <= k <= v[4]) for k in range(n_layers)
        )
        # 1 % below the cap: the rounding of the written values must not cross it.
        scale = min(1.0, 0.99 * max_current * s.speed / bound) if bound > 0 else 1.0
    lines = [
        "[current]",
        'mode = "frozen"            # analytic Lamb–Oseen vortices on uniform layers, no solver',
        f"viscosity = {_v(s.viscosity)}",
        f"duration = {_v(s.duration)}",
        f"snapshot_dt = {_v(s.snapshot_dt)}",
        "grid = 128",
        f"margin = {_v(s.current_margin)}",
    ]
    for z, speed, angle in zip(zs, speeds * scale, angles, strict=True):
        bg = [round(float(speed * math.cos(angle)), 3), round(float(speed * math.sin(angle)), 3)]
        lines += ["", "[[current.layers]]", f"z = {_v(z)}", f"background = {_v(bg)}   # [m/s]"]
    for core, peak, sign, first, last, center in vortices:
        circulation = _sig(sign * peak * scale * 2.0 * math.pi * core / 0.638)
        lines += [
            "",
            "[[current.vortices]]",
            f"center = {_v(center)}",
            f"circulation = {_v(circulation)}   # [m²/s]",
            f"core_radius = {_v(core)}",
            f"layers = {_v(list(range(first, last + 1)))}",
        ]
    top = float(np.max(speeds)) * scale
    return lines, f"{n_layers} layers (background up to {top:.2f} m/s), {n_vortices} vortices"
