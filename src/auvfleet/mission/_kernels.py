"""Compiled rollout of DWA candidates with their static clearances.

Why by hand: every AUV and step rolls ~150 candidates over T_p = 10 steps, each step
needing the current at the vehicle, the clearance to every solid and the seabed height.
In numpy that is a dozen small array passes plus two current lookups (first pass, then
along it) — about 0.5 ms of Python overhead per decision. One compiled loop integrates
each candidate exactly as the simulator moves the vehicle (current looked up at the
start of each step, mid-step heading) and keeps the least clearance, altitude, distance
to the domain's faces and gap to the predicted moving obstacles on the way.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from auvfleet.environment._grid import _bilinear_at
from auvfleet.environment.current_kernels import current_at
from auvfleet.environment.obstacles import _cuboid_sdf, _cylinder_sdf

__all__ = ["best_candidate", "rollout_kernel", "static_at"]


@numba.njit(cache=True, parallel=True)
def rollout_kernel(
    p0,  # (3,)
    psi0,
    u0,  # (3,) controls in force
    targets,  # (C, 3)
    rates,  # (3,) largest change of (v, ω, w) per step
    dt,
    t0,
    box,  # (6,) x_min, x_max, y_min, y_max, z_min, z_top
    heights,
    tgeom,
    cyl,
    cub,
    cgeom,
    czs,
    cts,
    cuv,
    obstacles,  # (T, n, 3) predicted centres of the moving obstacles in sight
    inflate,  # (T, n) their radius plus the prediction's σ [m]
    pos,  # out (C, T, 3)
    head,  # out (C, T)
    ctrl,  # out (C, T, 3)
    least,  # out (C, 4): clearance to solids, altitude, distance inside the box, gap to
    #               the moving obstacles (centre distance − inflate)
):  # pragma: no cover - jit
    n_c = targets.shape[0]
    steps = pos.shape[1]
    ncyl = cyl.shape[0]
    ncub = cub.shape[0]
    cuv_flat = cuv.reshape(-1)  # current_at reads the field through it
    for c in numba.prange(n_c):  # candidates are independent: same result on any threads
        x = p0[0]
        y = p0[1]
        z = p0[2]
        psi = psi0
        v = u0[0]
        om = u0[1]
        w = u0[2]
        min_clear = np.inf
        min_alt = np.inf
        min_box = np.inf
        min_gap = np.inf
        for k in range(steps):
            # Towards the target at the acceleration limits, then held.
            v += min(max(targets[c, 0] - v, -rates[0]), rates[0])
            om += min(max(targets[c, 1] - om, -rates[1]), rates[1])
            w += min(max(targets[c, 2] - w, -rates[2]), rates[2])
            cu, cv = current_at(x, y, z, t0 + k * dt, cgeom, czs, cts, cuv, cuv_flat)
            mid = psi + 0.5 * om * dt
            x += (v * math.cos(mid) + cu) * dt
            y += (v * math.sin(mid) + cv) * dt
            z += w * dt
            psi += om * dt
            pos[c, k, 0] = x
            pos[c, k, 1] = y
            pos[c, k, 2] = z
            head[c, k] = psi
            ctrl[c, k, 0] = v
            ctrl[c, k, 1] = om
            ctrl[c, k, 2] = w
            alt = z - _bilinear_at(heights, tgeom[0], tgeom[2], tgeom[1], tgeom[3], x, y)
            min_alt = min(min_alt, alt)
            for j in range(ncyl):
                d = _cylinder_sdf(x, y, z, cyl[j, 0], cyl[j, 1], cyl[j, 2], cyl[j, 3])
                min_clear = min(min_clear, d)
            for j in range(ncub):
                d = _cuboid_sdf(x, y, z, cub[j, 0], cub[j, 1], cub[j, 2], cub[j, 3], cub[j, 4])
                min_clear = min(min_clear, d)
            inside = min(
                min(x - box[0], box[1] - x),
                min(min(y - box[2], box[3] - y), min(z - box[4], box[5] - z)),
            )
            min_box = min(min_box, inside)
            for j in range(obstacles.shape[1]):
                ox = x - obstacles[k, j, 0]
                oy = y - obstacles[k, j, 1]
                oz = z - obstacles[k, j, 2]
                d2 = ox * ox + oy * oy + oz * oz
                reach = min_gap + inflate[k, j]
                if reach > 0.0 and d2 >= reach * reach:
                    continue  # cannot beat the least gap so far: skip the square root
                min_gap = min(min_gap, math.sqrt(d2) - inflate[k, j])
        least[c, 0] = min_clear
        least[c, 1] = min_alt
        least[c, 2] = min_box
        least[c, 3] = min_gap


@numba.njit(cache=True)
def static_at(p, heights, tgeom, cyl, cub, cgeom, czs, cts, cuv):  # pragma: no cover - jit
    """(clearance to the solids, altitude above the seabed) [m] at one point ``p`` (3,).

    Takes :attr:`Environment.kernel_arrays` as :func:`rollout_kernel` does (the current's
    are unused)."""
    x, y, z = p[0], p[1], p[2]
    clear = np.inf
    for j in range(cyl.shape[0]):
        clear = min(clear, _cylinder_sdf(x, y, z, cyl[j, 0], cyl[j, 1], cyl[j, 2], cyl[j, 3]))
    for j in range(cub.shape[0]):
        d = _cuboid_sdf(x, y, z, cub[j, 0], cub[j, 1], cub[j, 2], cub[j, 3], cub[j, 4])
        clear = min(clear, d)
    alt = z - _bilinear_at(heights, tgeom[0], tgeom[2], tgeom[1], tgeom[3], x, y)
    return clear, alt


@numba.njit(cache=True)
def best_candidate(
    end,  # (C, 3) rollout end points
    head_end,  # (C,) heading at the end [rad]
    ctrl,  # (C, T, 3) per-step controls
    d_min,  # (C,) closest approach to solids, seabed and obstacles [m]
    admissible,  # (C,) bool
    collab,  # (C,) collaborative cost (used when collab_weight > 0)
    goal,  # (3,)
    aim,  # (3,) the point the heading term steers towards (the goal, or the next one)
    yaw_rate0,
    weights,  # (4,) goal, obstacle, smoothness, energy
    floors,  # (5,) least span of each term's min–max normalisation (collab last)
    cruise,
    k_speed,
    k_yaw,
    eps,
    d_infl,
    reach,
    dt,
    collab_weight,
    d_floor,
    stop,  # bool: a goal to stop at, whose bearing matters less as it comes near
):  # pragma: no cover - jit
    """Index of the admissible candidate of least weighted, normalised cost (−1 if none).

    The cost terms of :func:`auvfleet.mission.dwa.dwa_step` (see its comments), each
    normalised by min–max over the admissible candidates with its span no smaller than its
    floor — a physical scale of the term: without it, min–max normalisation blows up
    differences that do not matter (a turn of 0.01 rad per step would weigh as much as
    heading for the goal or away from it). One compiled pass instead of ~30 numpy calls
    per decision.

    ``d_floor`` [m] is the distance to the goal the rollout leaves at the reference speed
    straight towards it: the goal term counts progress only up to it, so that speeding
    past the reference speed buys nothing (the energy term charges it), and the choice of
    speed does not flip between near-tied candidates from step to step.
    """
    n_c, steps = ctrl.shape[0], ctrl.shape[1]
    costs = np.empty((5, n_c))
    lo = np.full(5, np.inf)
    hi = np.full(5, -np.inf)
    cut = 1.0 / (d_infl + eps)
    for c in range(n_c):
        bearing = math.atan2(aim[1] - end[c, 1], aim[0] - end[c, 0])
        gx = goal[0] - end[c, 0]
        gy = goal[1] - end[c, 1]
        gz = goal[2] - end[c, 2]
        err = (head_end[c] - bearing) % (2.0 * math.pi)
        err = min(err, 2.0 * math.pi - err)
        dist = math.sqrt(gx * gx + gy * gy + gz * gz)
        if stop:
            err *= min(1.0, dist / reach)
        left = max(dist, d_floor)
        costs[0, c] = err / math.pi + left / reach
        costs[1, c] = max(1.0 / (max(d_min[c], 0.0) + eps) - cut, 0.0)
        smooth = 0.0
        energy = 0.0
        prev = yaw_rate0
        for k in range(steps):
            om = ctrl[c, k, 1]
            smooth += abs(om - prev)
            prev = om
            dv = ctrl[c, k, 0] - cruise
            energy += k_speed * dv * dv + k_yaw * om * om
        costs[2, c] = smooth / steps * dt
        costs[3, c] = energy * dt
        costs[4, c] = collab[c]
        if admissible[c]:
            for j in range(5):
                lo[j] = min(lo[j], costs[j, c])
                hi[j] = max(hi[j], costs[j, c])
    best = -1
    best_cost = np.inf
    for c in range(n_c):
        if not admissible[c]:
            continue
        total = 0.0
        for j in range(5):
            w = weights[j] if j < 4 else collab_weight
            if w == 0.0:
                continue
            span = max(hi[j] - lo[j], floors[j])
            if span > 1e-12:
                total += w * (costs[j, c] - lo[j]) / span
        if total < best_cost:
            best_cost = total
            best = c
    return best
