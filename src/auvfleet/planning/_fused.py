"""Fused numba kernels for the objectives of :mod:`auvfleet.planning.objectives`.

Why by hand: the planners evaluate ~10⁴ fleets of 3 × 200 points per run, and every point
needs a seabed lookup, the clearance to every solid and a current lookup in (x, y, z, t),
with time accumulating along the path. In plain numpy these are a dozen passes over
(P, M, S) arrays plus a Python loop over segments for the time sweep; fused into one loop
per path, parallel over paths, the same arithmetic runs about ten times faster
(``benchmarks/bench_planning.py``). The numbers are the reference's
(:func:`~auvfleet.planning.objectives.evaluate_reference`) to round-off — the tests hold
them to it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from auvfleet.environment._grid import _bilinear_at
from auvfleet.environment.current_kernels import current_at
from auvfleet.environment.obstacles import _cuboid_sdf, _cylinder_sdf


@numba.njit(cache=True)
def _cubic_pieces(ctrl, p, m, coef):  # pragma: no cover - jit
    """(4, C − 1, 3): the coefficients (a, b, c, d) of every cubic piece of path (p, m)
    with control points ctrl[p, m] (C, 3), from ``coef`` (4, C − 1, C) of
    ``spline.spline_pieces``."""
    n_c = ctrl.shape[2]
    pc = np.zeros((4, n_c - 1, 3))
    for q in range(4):
        for j in range(n_c - 1):
            for k in range(n_c):
                w = coef[q, j, k]
                if w != 0.0:
                    for c in range(3):
                        pc[q, j, c] += w * ctrl[p, m, k, c]
    return pc


@numba.njit(cache=True, parallel=True)
def sample_paths_kernel(ctrl, coef, piece, local, out):  # pragma: no cover - jit
    """out (P, M, S, 3): the spline of every path through its control points ctrl
    (P, M, C, 3), at the samples, from its cubic pieces (``spline.spline_pieces``:
    ``coef`` (4, C − 1, C), each sample's ``piece`` and ``local`` parameter).

    Per path the pieces cost 4·(C − 1)·C products, then three per coordinate and sample,
    against C per coordinate and sample for the basis product B · C (``spline.sample_paths``,
    the same numbers to round-off); a batched numpy matmul costs about three times that.
    """
    n_p, n_m, _, _ = ctrl.shape
    n_s = piece.shape[0]
    for pm in numba.prange(n_p * n_m):
        p = pm // n_m
        m = pm % n_m
        pc = _cubic_pieces(ctrl, p, m, coef)
        for i in range(n_s):
            j = piece[i]
            tau = local[i]
            for c in range(3):
                out[p, m, i, c] = (
                    (pc[0, j, c] * tau + pc[1, j, c]) * tau + pc[2, j, c]
                ) * tau + pc[3, j, c]


@numba.njit(cache=True, inline="always")
def _phi(gap, width):  # pragma: no cover - jit
    if gap >= width:
        # Clear of the solid or the band, the common case: (width − gap)/width ≤ 0, so
        # the division would give 0 as well.
        return 0.0
    if width <= 0.0:
        # A band of no width (an altitude band whose lower edge is the seabed): below
        # its edge is the whole threat, and no division by 0 (at gap = 0 it gave NaN).
        return 1.0
    r = (width - gap) / width
    if r <= 0.0:
        return 0.0
    if r >= 1.0:
        return 1.0
    return r * r


@numba.njit(cache=True, parallel=True)
def fleet_path_terms(
    paths,  # (P, M, S, 3)
    speeds,  # (M,)
    alt_min,  # (M,)
    alt_max,  # (M,)
    delta_min,
    margins,  # (3,): altitude, clearance, separation margins of the hard constraints [m]
    alt_floor,  # (M,): samples lower than this above the seabed are violations [m]
    turn_min,  # (M,): least horizontal turning radius of the samples [m] (0: unchecked)
    climb_max,  # (M,): steepest |dz|/ds of a segment (inf: unchecked)
    e_alpha,
    e_beta,
    e_gamma,
    bounds,  # (3, 2)
    heights,  # (ny, nx)
    tgeom,  # (x0, 1/dx, y0, 1/dy)
    cyl,  # (nc, 4)
    cub,  # (nk, 5)
    cgeom,
    czs,
    cts,
    cuv,  # (nt, ny, nx, nl, 2): LayeredCurrent.kernel_arrays
    out,  # (P, M, 9): length, energy, smoothness, threat, arrival, violations, depth,
    #                   min clearance, min altitude
    t_node,  # (P, M, S) output: time at each sample
    ctrl,  # (P, M, C, 3) the splines' control points, or (0, 0, 0, 3): envelope from samples
    coef,  # (4, C − 1, C) the spline's cubic pieces per control point (spline_pieces)
    piece,  # (S,) each sample's piece
    local,  # (S,) its parameter within the piece. The derivatives are computed here from
    #        the pieces, not stored: two (P, M, S, 3) arrays cost more to write and read.
    clear_cap,  # min clearance is exact up to max(delta_min, margins[1], clear_cap) [m]
):  # pragma: no cover - jit
    n_p, n_m, n_s, _ = paths.shape
    ncyl = cyl.shape[0]
    ncub = cub.shape[0]
    # A solid farther than its threat band (δ_min) and the clearance margin adds neither
    # threat nor a violation; only the least clearance could still need its distance, up
    # to ``clear_cap``. Beyond ``reach`` a solid is passed over on a lower bound of its
    # distance (a cylinder: height above its top, or horizontal distance to its axis; a
    # cuboid: the largest of its per-axis gaps), without the square roots of its exact
    # distance. The terms are the same bits; the least clearance is min(exact, reach).
    # The slack (10⁻¹² relative) covers the round-off of the exact distance.
    reach = max(delta_min, margins[1], clear_cap)
    skip = reach * (1.0 + 1e-12) + 1e-12
    analytic = ctrl.shape[0] > 0
    du = 1.0 / max(n_s - 1, 1)
    cuv_flat = cuv.reshape(-1)
    for pm in numba.prange(n_p * n_m):
        p = pm // n_m
        m = pm % n_m
        V = speeds[m]
        a_lo = alt_min[m]
        a_hi = alt_max[m]
        threat = 0.0
        viol = 0.0
        depth = 0.0
        min_clear = np.inf
        min_alt = np.inf
        finite = True
        # The cubic pieces of this path, a·τ³ + b·τ² + c·τ + d per coordinate.
        pc = _cubic_pieces(ctrl, p, m, coef) if analytic else np.zeros((4, 0, 3))
        # --- points -------------------------------------------------------------------
        for i in range(n_s):
            px = paths[p, m, i, 0]
            py = paths[p, m, i, 1]
            pz = paths[p, m, i, 2]
            if not (np.isfinite(px) and np.isfinite(py) and np.isfinite(pz)):
                finite = False
                break
            alt = pz - _bilinear_at(heights, tgeom[0], tgeom[2], tgeom[1], tgeom[3], px, py)
            min_alt = min(min_alt, alt)
            if alt < alt_floor[m]:
                viol += 1.0
                depth += alt_floor[m] - alt
            threat += _phi(alt, a_lo)
            over = (alt - a_hi) / delta_min
            if over > 0.0:
                threat += min(over, 1.0) ** 2
            clear = np.inf
            for j in range(ncyl):
                if pz - cyl[j, 3] >= skip:
                    continue
                rx = px - cyl[j, 0]
                ry = py - cyl[j, 1]
                rs = cyl[j, 2] + skip
                if rx * rx + ry * ry >= rs * rs:
                    continue
                d = _cylinder_sdf(px, py, pz, cyl[j, 0], cyl[j, 1], cyl[j, 2], cyl[j, 3])
                threat += _phi(d, delta_min)
                clear = min(clear, d)
            for k in range(ncub):
                gap = max(max(cub[k, 0] - px, px - cub[k, 2]), max(cub[k, 1] - py, py - cub[k, 3]))
                if max(gap, pz - cub[k, 4]) >= skip:
                    continue
                d = _cuboid_sdf(px, py, pz, cub[k, 0], cub[k, 1], cub[k, 2], cub[k, 3], cub[k, 4])
                threat += _phi(d, delta_min)
                clear = min(clear, d)
            min_clear = min(min_clear, clear)
            if clear < margins[1]:
                viol += 1.0
                depth += margins[1] - clear
            outside = 0.0
            for c in range(3):
                q = paths[p, m, i, c]
                if q < bounds[c, 0]:
                    outside += bounds[c, 0] - q
                elif q > bounds[c, 1]:
                    outside += q - bounds[c, 1]
            if outside > 0.0:
                viol += 1.0
                depth += outside
            if analytic:
                # The vehicle's envelope on the spline itself: climb |z'|/|p'| and the
                # horizontal turning radius (x'² + y'²)^1.5 / |x'y'' − y'x''|.
                j = piece[i]
                tau = local[i]
                # p' = 3a·τ² + 2b·τ + c, p'' = 6a·τ + 2b.
                ax = (3.0 * pc[0, j, 0] * tau + 2.0 * pc[1, j, 0]) * tau + pc[2, j, 0]
                ay = (3.0 * pc[0, j, 1] * tau + 2.0 * pc[1, j, 1]) * tau + pc[2, j, 1]
                az = (3.0 * pc[0, j, 2] * tau + 2.0 * pc[1, j, 2]) * tau + pc[2, j, 2]
                bx = 6.0 * pc[0, j, 0] * tau + 2.0 * pc[1, j, 0]
                by = 6.0 * pc[0, j, 1] * tau + 2.0 * pc[1, j, 1]
                speed = math.sqrt(ax * ax + ay * ay + az * az)
                if abs(az) > climb_max[m] * speed:
                    viol += 1.0
                    depth += (abs(az) - climb_max[m] * speed) * du
                h2 = ax * ax + ay * ay
                cross = abs(ax * by - ay * bx)
                if turn_min[m] > 0.0 and cross > 0.0:
                    r = h2 * math.sqrt(h2) / cross
                    if r < turn_min[m]:
                        viol += 1.0
                        depth += turn_min[m] - r
        if not finite:
            # A NaN point, or a segment between infinite ones (inf − inf), has no cell to
            # look the terrain or the current up in: the index would be undefined and the
            # read out of bounds. The plan's terms, and so its fitness, are NaN.
            out[p, m, :] = np.nan
            t_node[p, m, :] = np.nan
            continue
        # --- segments: the forward time sweep -------------------------------------------
        length = 0.0
        energy = 0.0
        smooth = 0.0
        t = 0.0
        t_node[p, m, 0] = 0.0
        pvx = 0.0
        pvy = 0.0
        pvz = 0.0
        pdt = 0.0
        pex = 0.0
        pey = 0.0
        pez = 0.0
        r_min = turn_min[m]
        c_max = climb_max[m]
        qdx = 0.0
        qdy = 0.0
        for j in range(n_s - 1):
            dx = paths[p, m, j + 1, 0] - paths[p, m, j, 0]
            dy = paths[p, m, j + 1, 1] - paths[p, m, j, 1]
            dz = paths[p, m, j + 1, 2] - paths[p, m, j, 2]
            seg = math.sqrt(dx * dx + dy * dy + dz * dz)
            length += seg
            # The vehicle's envelope: climb of the segment, turn through its start sample
            # (the circumradius of the three samples in the horizontal plane).
            if not analytic and abs(dz) > c_max * seg:
                viol += 1.0
                depth += abs(dz) - c_max * seg
            if not analytic and j > 0 and r_min > 0.0:
                cross = abs(qdx * dy - qdy * dx)
                if cross > 0.0:
                    sx = qdx + dx
                    sy = qdy + dy
                    r = (
                        math.sqrt(qdx * qdx + qdy * qdy)
                        * math.sqrt(dx * dx + dy * dy)
                        * math.sqrt(sx * sx + sy * sy)
                        / (2.0 * cross)
                    )
                    if r < r_min:
                        viol += 1.0
                        depth += r_min - r
            qdx = dx
            qdy = dy
            inv = 1.0 / max(seg, 1e-12)
            ex = dx * inv
            ey = dy * inv
            ez = dz * inv
            mx = paths[p, m, j, 0] + 0.5 * dx
            my = paths[p, m, j, 1] + 0.5 * dy
            mz = paths[p, m, j, 2] + 0.5 * dz
            cu, cv = current_at(mx, my, mz, t + seg / (2.0 * V), cgeom, czs, cts, cuv, cuv_flat)
            along = cu * ex + cv * ey
            disc = along * along - (cu * cu + cv * cv) + V * V
            vg = along + math.sqrt(max(disc, 0.0))
            if disc < 0.0 or vg <= 0.0:
                viol += 1.0
                vg = V
            dt = seg / vg
            vx = vg * ex
            vy = vg * ey
            vz = vg * ez
            rx = vx - cu
            ry = vy - cv
            rel = math.sqrt(rx * rx + ry * ry + vz * vz)
            acc2 = 0.0
            if j > 0:
                h = max(0.5 * (dt + pdt), 1e-12)
                ax = (vx - pvx) / h
                ay = (vy - pvy) / h
                az = (vz - pvz) / h
                acc2 = ax * ax + ay * ay + az * az
                cosang = ex * pex + ey * pey + ez * pez
                smooth += math.acos(min(1.0, max(-1.0, cosang)))
            energy += (e_alpha * vg * vg + e_beta * acc2 + e_gamma * rel) * dt
            t += dt
            t_node[p, m, j + 1] = t
            pvx = vx
            pvy = vy
            pvz = vz
            pdt = dt
            pex = ex
            pey = ey
            pez = ez
        o = out[p, m]
        o[0] = length
        o[1] = energy
        o[2] = smooth
        o[3] = threat
        o[4] = t
        o[5] = viol
        o[6] = depth
        o[7] = min(min_clear, reach)
        o[8] = min_alt


@numba.njit(cache=True, inline="always")
def _beyond_reach(dd, ref, a, b, d_com):  # pragma: no cover - jit
    """How far [m] a pair at squared distance ``dd`` is beyond what it must accept: d_com,
    or its straight-line separation at that time (rows a, b of ``ref``), if farther."""
    rx = ref[a, 0] - ref[b, 0]
    ry = ref[a, 1] - ref[b, 1]
    rz = ref[a, 2] - ref[b, 2]
    rr = rx * rx + ry * ry + rz * rz
    # Within its straight-line separation a pair is settled without the square roots:
    # the rounded square of the rounded √rr is at least rr·(1 − 4·2⁻⁵³), so below
    # rr·(1 − 10⁻¹⁵) the test on it below would give 0 as well.
    if dd <= rr * (1.0 - 1e-15):
        return 0.0
    allowed = max(d_com, math.sqrt(rr))
    if dd <= allowed * allowed:
        return 0.0
    return math.sqrt(dd) - allowed


@numba.njit(cache=True, parallel=True)
def fleet_pair_terms(
    paths, t_node, n_grid, d_safe, margin, d_com, comm, starts, goals, t_straight, out
):  # pragma: no cover
    """Separation, communication and min separation on a common time grid per plan.

    Separation terms use, at each grid time, the closest approach of the pair since the
    previous grid time (linear motion in between); communication uses the grid distance,
    beyond d_com or the pair's straight-line separation at that time (AUV m flying from
    ``starts[m]`` to ``goals[m]`` in ``t_straight[m]`` seconds), whichever is farther, and
    is the mean over the grid [m] (docs/model.md, "Communication").

    ``comm`` (M, M) is 1 for the pairs of the communication topology. Positions are
    interpolated linearly in time; an AUV that has arrived holds its goal. ``out`` (P, 5):
    separation f2, communication g1, min separation, grid points closer than d_safe
    + ``margin`` (counted per pair), and their summed shortfall d_safe + margin − d [m].
    """
    n_p, n_m, n_s, _ = paths.shape
    # Within d_com a pair adds nothing to the communication term, whatever its
    # straight-line separation (which can only raise the distance allowed): exactly so on
    # squares too, fl(allowed²) ≥ fl(d_com²). Most pairs are settled without the square
    # root of that separation, and the sum gets the same terms in the same order.
    d_com2 = d_com * d_com
    for p in numba.prange(n_p):
        t_end = 0.0
        for m in range(n_m):
            t_end = max(t_end, t_node[p, m, n_s - 1])
        cursor = np.zeros(n_m, dtype=np.int64)
        pos = np.empty((n_m, 3))
        prev = np.empty((n_m, 3))
        ref = np.empty((n_m, 3))
        sep = 0.0
        com = 0.0
        min_sep = np.inf
        close = 0.0
        shortfall = 0.0
        for k in range(n_grid):
            tk = t_end * k / (n_grid - 1) if n_grid > 1 else 0.0
            for m in range(n_m):
                # Advance this AUV's cursor to the sample interval containing tk.
                i = cursor[m]
                while i < n_s - 2 and t_node[p, m, i + 1] < tk:
                    i += 1
                cursor[m] = i
                t0 = t_node[p, m, i]
                t1 = t_node[p, m, i + 1]
                if tk >= t1:
                    w = 1.0
                elif tk <= t0 or t1 <= t0:
                    w = 0.0
                else:
                    w = (tk - t0) / (t1 - t0)
                for c in range(3):
                    pos[m, c] = (1.0 - w) * paths[p, m, i, c] + w * paths[p, m, i + 1, c]
                f = min(tk / t_straight[m], 1.0) if t_straight[m] > 0.0 else 1.0
                for c in range(3):
                    ref[m, c] = starts[m, c] + f * (goals[m, c] - starts[m, c])
            # Twice the longest step of any AUV since the previous grid time bounds how
            # much closer than at the grid time a pair can have come in between.
            reach = 0.0
            if k > 0:
                for m in range(n_m):
                    ux = pos[m, 0] - prev[m, 0]
                    uy = pos[m, 1] - prev[m, 1]
                    uz = pos[m, 2] - prev[m, 2]
                    reach = max(reach, ux * ux + uy * uy + uz * uz)
                reach = 2.0 * math.sqrt(reach)
            far = max(min_sep, d_safe + margin) + reach
            far2 = far * far
            for a in range(n_m):
                for b in range(a + 1, n_m):
                    dx = pos[a, 0] - pos[b, 0]
                    dy = pos[a, 1] - pos[b, 1]
                    dz = pos[a, 2] - pos[b, 2]
                    dd = dx * dx + dy * dy + dz * dz
                    if k > 0 and dd >= far2:
                        # Too far apart to have come close or to lower the least separation.
                        if dd > d_com2 and comm[a, b]:
                            com += _beyond_reach(dd, ref, a, b, d_com)
                        continue
                    d_grid = math.sqrt(dd)
                    d = d_grid
                    if k > 0:
                        # The closest approach since the previous grid time, with both
                        # AUVs moving linearly in between: no pass goes unseen.
                        ex = dx - (prev[a, 0] - prev[b, 0])
                        ey = dy - (prev[a, 1] - prev[b, 1])
                        ez = dz - (prev[a, 2] - prev[b, 2])
                        ee = ex * ex + ey * ey + ez * ez
                        # It is at least d_grid − |e|: when that cannot lower the least
                        # separation nor come within d_safe + margin, skip the exact one.
                        gap = d_grid - max(min_sep, d_safe + margin)
                        if ee > 0.0 and (gap < 0.0 or gap * gap < ee):
                            # r(s) = r_k − (1 − s)·e, s ∈ [0, 1]; minimise |r(s)|².
                            s = 1.0 - (dx * ex + dy * ey + dz * ez) / ee
                            s = min(1.0, max(0.0, s))
                            qx = dx - (1.0 - s) * ex
                            qy = dy - (1.0 - s) * ey
                            qz = dz - (1.0 - s) * ez
                            d = min(d, math.sqrt(qx * qx + qy * qy + qz * qz))
                    if d < min_sep:
                        min_sep = d
                        far = max(min_sep, d_safe + margin) + reach
                        far2 = far * far
                    if d < d_safe:
                        sep += (d_safe - d) ** 2
                    if d < d_safe + margin:
                        close += 1.0
                        shortfall += d_safe + margin - d
                    if dd > d_com2 and comm[a, b]:
                        com += _beyond_reach(dd, ref, a, b, d_com)
            for m in range(n_m):
                for c in range(3):
                    prev[m, c] = pos[m, c]
        out[p, 0] = sep / (d_safe * d_safe)
        out[p, 1] = com / n_grid
        out[p, 2] = min_sep
        out[p, 3] = close
        out[p, 4] = shortfall
