"""The objectives and constraints (Sun & Lv 2025 §5.2), for whole populations of fleet paths.

Paths have shape (P, M, S, 3): P candidate plans (particles), M AUVs, S samples per path.
This module holds the *definitions* — :class:`FleetSettings`, the per-term arrays
:class:`FleetTerms`, the weighting into the total fitness — and :func:`evaluate_reference`,
a plain-numpy implementation written to be read against docs/model.md. The planners call the
fused numba kernels of :mod:`auvfleet.planning._fused`, which compute the same numbers about
ten times faster; the tests hold the two to each other.

Time along a path (docs/model.md) is a forward sweep: the AUV enters segment j at t_j, the current
is taken at the segment's midpoint at t_j + ‖Δp_j‖ / (2V) (the still-water estimate of the
time it reaches the midpoint), and Δt_j = ‖Δp_j‖ / v_g,j with the ground speed
v_g = (c·ê) + sqrt((c·ê)² − ‖c‖² + V²). A segment without a positive real root is infeasible
against the current; its time falls back to ‖Δp_j‖ / V so the sweep can go on, and it is
counted as a hard violation.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import get_args

import numpy as np

from auvfleet.environment.environment import Environment
from auvfleet.scenario.model import WeightSchedule

#: Share of the turning radius and climb limits kept in reserve by the planner: it
#: measures them on its S samples, the validator on the spline itself.
ENVELOPE_MARGIN = 0.05

#: The unit of every ``energy`` auvfleet reports (plans and missions): the paper's energy
#: objective f3 (§5.2) is an index, not a physical energy — α, β, γ of
#: ``[planner.energy]`` weigh squared ground speed, squared acceleration and the speed
#: through the water, so its unit is arbitrary ("a.u."), not joules.
ENERGY_UNIT = "a.u."
#: What ``energy`` is, in words, for result files and the console.
ENERGY_DEFINITION = (
    "energy index E = sum over the track of (alpha*|v|^2 + beta*|a|^2 + gamma*|v - c|)*dt "
    "(v ground velocity [m/s], a acceleration [m/s^2], c current [m/s], dt [s]; alpha, "
    "beta, gamma of [planner.energy]; Sun & Lv 2025 f3), in arbitrary units, not joules"
)

#: The schedules of J's weights over the optimiser's progress t/T (the w_i(t) of §5.2;
#: docs/model.md): ``"fixed"`` keeps them; ``"safety-first"`` starts with the threat and
#: separation weights raised and the energy weight lowered, and ends at the fixed weights.
WEIGHT_SCHEDULES: tuple[str, ...] = get_args(WeightSchedule)


@dataclass(frozen=True)
class FleetSettings:
    """Everything about the fleet and the weighting that the objectives need.

    Arrays are per AUV (M,) unless stated. Lengths in m, speeds in m/s, times in s.
    """

    starts: np.ndarray  # (M, 3)
    goals: np.ndarray  # (M, 3)
    speeds: np.ndarray  # cruise speed V through the water
    altitude_min: np.ndarray  # Δh_min
    altitude_max: np.ndarray  # Δh_max
    arrival_targets: np.ndarray  # t̂_m, NaN where none is required
    d_safe: float = 5.0
    delta_min: float = 3.0
    d_com: float = 50.0
    pairs: np.ndarray = None  # (E, 2) communication topology, i < j
    w_length: float = 1.0
    w_energy: float = 1.0
    w_smoothness: float = 1.0
    w_threat: float = 100.0
    w_separation: float = 1.0
    energy_alpha: float = 0.02
    energy_beta: float = 1.0
    energy_gamma: float = 0.1
    mu_soft: float = 1.0
    mu_violation: float = 100.0
    time_samples: int = 200  # K, points of the common time grid
    # Margins of the hard constraints as the planner counts them [m]: a sample closer than
    # this to the seabed / a solid, or two AUVs closer than d_safe + margin on the time
    # grid, is a violation. The validator checks the exact constraints densely; these
    # margins cover what falls between the planner's S samples (seabed roughness on a 1 m
    # grid, a brief close approach between grid times), so that the two agree.
    altitude_margin: float = 0.0
    clearance_margin: float = 0.0
    separation_margin: float = 0.0
    # The vehicle's envelope as the planner counts it (the validator checks it exactly on
    # the spline): samples more than ``altitude_tolerance`` below the altitude band's lower
    # edge (plus the altitude margin), turns through three samples tighter than
    # ``turn_radius`` and segments steeper than ``climb_limit`` (|dz|/ds) are violations.
    # Both limits carry the planner's ENVELOPE_MARGIN. inf / None: unchecked.
    altitude_tolerance: float = np.inf
    turn_radius: np.ndarray | None = None  # (M,) V / ω_max [m]
    climb_limit: np.ndarray | None = None  # (M,) w_max / V
    # The time-varying weights of §5.2 (see :meth:`schedule_factors`); A = ``weight_amplitude``.
    weight_schedule: str = "fixed"
    weight_amplitude: float = 1.0

    def __post_init__(self) -> None:
        if self.weight_schedule not in WEIGHT_SCHEDULES:
            raise ValueError(
                f"weight_schedule must be one of {', '.join(WEIGHT_SCHEDULES)}, "
                f"got {self.weight_schedule!r}"
            )
        if not 0.0 <= self.weight_amplitude < np.inf:
            raise ValueError(f"weight_amplitude must be >= 0, got {self.weight_amplitude!r}")

    @property
    def altitude_floor(self) -> np.ndarray:
        """(M,) least altitude of a planned sample that is not a violation [m]."""
        band = np.maximum(self.altitude_min - self.altitude_tolerance, 0.0)
        return band + self.altitude_margin

    @property
    def turn_floor(self) -> np.ndarray:
        """(M,) least turning radius the planner accepts [m] (0: unchecked)."""
        if self.turn_radius is None:
            return np.zeros(self.n_auvs)
        return np.asarray(self.turn_radius, np.float64) * (1.0 + ENVELOPE_MARGIN)

    @property
    def climb_ceiling(self) -> np.ndarray:
        """(M,) steepest |dz|/ds the planner accepts (inf: unchecked)."""
        if self.climb_limit is None:
            return np.full(self.n_auvs, np.inf)
        return np.asarray(self.climb_limit, np.float64) * (1.0 - ENVELOPE_MARGIN)

    @property
    def n_auvs(self) -> int:
        return int(self.starts.shape[0])

    @property
    def straight_times(self) -> np.ndarray:
        """(M,) time each AUV takes on its straight line at cruise speed [s]: the
        reference of the communication term."""
        return np.linalg.norm(self.goals - self.starts, axis=1) / self.speeds

    def straight_on_time_grid(self, grid: np.ndarray) -> np.ndarray:
        """(M, K, 3) the AUVs on their straight lines at the times ``grid`` (K,) [m]."""
        T = self.straight_times
        f = np.where(T[:, None] > 0, np.clip(grid[None] / np.where(T > 0, T, 1)[:, None], 0, 1), 1)
        return self.starts[:, None] + f[..., None] * (self.goals - self.starts)[:, None]

    def penalty_factor(self, progress: float) -> float:
        """The dynamic penalty's growth 1 + 9·t/T at optimiser progress t/T in [0, 1]."""
        return 1.0 + 9.0 * float(np.clip(progress, 0.0, 1.0))

    def schedule_factors(self, progress: float) -> tuple[float, float]:
        """The weight schedule's factors ``(s, e)`` at optimiser progress t/T in [0, 1].

        The threat and separation weights are s·w_T and s·w_sep, the energy weight e·w_E.
        ``"safety-first"``: s = 1 + A·(1 − t/T) and e = 1 / s, from (1 + A, 1 / (1 + A))
        at the start to exactly (1, 1), the fixed weights, at t/T = 1; ``"fixed"``: (1, 1).
        """
        if self.weight_schedule == "fixed":
            return 1.0, 1.0
        safety = 1.0 + self.weight_amplitude * (1.0 - float(np.clip(progress, 0.0, 1.0)))
        return safety, 1.0 / safety

    def part_factors(self, progress: float) -> tuple[float, ...]:
        """The factors c_k(t) of J's parts (:func:`fitness_parts`): J(t) = Σ_k c_k(t)·part_k.

        ``(1, 1 + 9·t/T)`` for the fixed weights; with a schedule
        ``(1, s − 1, e − 1, 1 + 9·t/T)``, which at t/T = 1 is ``(1, 0, 0, 10)``.
        """
        if self.weight_schedule == "fixed":
            return 1.0, self.penalty_factor(progress)
        safety, energy = self.schedule_factors(progress)
        return 1.0, safety - 1.0, energy - 1.0, self.penalty_factor(progress)


def topology_pairs(n_auvs: int, topology: str) -> np.ndarray:
    """Communication pairs (E, 2): every pair (``"all"``) or neighbours (``"chain"``)."""
    if topology == "chain":
        return np.array([(i, i + 1) for i in range(n_auvs - 1)], dtype=np.int64).reshape(-1, 2)
    if topology == "all":
        pairs = [(i, j) for i in range(n_auvs) for j in range(i + 1, n_auvs)]
        return np.array(pairs, dtype=np.int64).reshape(-1, 2)
    raise ValueError(f"topology: unknown topology {topology!r} (use 'all' or 'chain')")


@dataclass
class FleetTerms:
    """Every objective term of a population, before weighting.

    Per AUV, shape (P, M): ``length`` L [m], ``energy`` E, ``smoothness`` S (total turning
    angle [rad]), ``threat`` T (dimensionless penalty sum), ``arrival_time`` [s],
    ``timeliness`` |t − t̂| [s], ``violations`` (count of violating samples and segments),
    ``violation_depth`` [m] (penetration below the seabed / into solids / out of the box),
    ``min_clearance`` [m] (to solids and predicted moving obstacles; in the optimizers'
    evaluations capped at max(δ_min, clearance margin), see ``FleetPathProblem.terms``),
    ``min_altitude`` [m].
    Per plan, shape (P,): ``separation`` f2, ``communication`` g1 [m], ``min_separation``
    [m] (inf for a single AUV), ``separation_violations`` (common-grid points, per pair, at
    which two AUVs are closer than d_safe) and ``separation_shortfall`` (Σ d_safe − d [m]
    over them). Being closer than d_safe is a hard violation, as the validator judges it:
    f2 alone is a soft term of weight 1 that the threat weighting would drown.
    """

    length: np.ndarray
    energy: np.ndarray
    smoothness: np.ndarray
    threat: np.ndarray
    arrival_time: np.ndarray
    timeliness: np.ndarray
    violations: np.ndarray
    violation_depth: np.ndarray
    min_clearance: np.ndarray
    min_altitude: np.ndarray
    separation: np.ndarray
    communication: np.ndarray
    min_separation: np.ndarray
    separation_violations: np.ndarray
    separation_shortfall: np.ndarray

    def as_dict(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def total_fitness(terms: FleetTerms, settings: FleetSettings, progress: float = 1.0):
    """J (§5.2; docs/model.md) per plan, shape (P,), with the weights and the dynamic
    penalty at optimiser progress ``progress`` = t/T.

    J(t) = w_L·L + e(t)·w_E·E + w_S·S + s(t)·(w_T·T + w_sep·f2) + μ(t)·(g1 + g2) + μ_V(t)·V,
    where the per-AUV terms are summed over the fleet, V = violating samples + penetration
    depth [m] + time-grid points closer than d_safe + their shortfall [m], and (s, e) is
    the weight schedule (:meth:`FleetSettings.schedule_factors`). Reported values use
    ``progress = 1``: the fixed weights and the final penalty.
    """
    return combine_parts(fitness_parts(terms, settings), settings.part_factors(progress))


def fitness_parts(terms: FleetTerms, settings: FleetSettings) -> tuple[np.ndarray, ...]:
    """J's parts (each (P,)), to be weighted by :meth:`FleetSettings.part_factors`.

    ``(base, penalty)`` of :func:`penalty_parts` for the fixed weights; with a schedule
    ``(base, w_T·T + w_sep·f2, w_E·E, penalty)``: the terms whose weights vary, apart, so
    that optimizers can re-score remembered plans at the current weights without
    evaluating them again. The penalty is always the last part.
    """
    base, penalty = penalty_parts(terms, settings)
    if settings.weight_schedule == "fixed":
        return base, penalty
    s = settings
    safety = s.w_threat * terms.threat.sum(axis=1) + s.w_separation * terms.separation
    return base, safety, s.w_energy * terms.energy.sum(axis=1), penalty


def combine_parts(parts, factors) -> np.ndarray:
    """Σ_k factors[k]·parts[k], in order: with factors (1, c) it is base + c·penalty, bit
    for bit, and a factor of 0 adds nothing. J here and every optimizer's re-scoring of
    remembered plans (``Optimizer._rescore``) add their parts with this one function."""
    total = parts[0] * factors[0]
    for part, factor in zip(parts[1:], factors[1:], strict=True):
        total = total + factor * part
    return total


def weighted_parts(s: FleetSettings, length, energy, smoothness, threat, separation, soft, hard):
    """The weighting of J in two parts, ``(base, penalty)``, for any array shapes.

    base = w_L·L + w_E·E + w_S·S + w_T·T + w_sep·f2 and penalty = μ0·soft + μ_V0·hard, so
    that J = base + factor(t)·penalty. Used for whole plans and for per-AUV shares.
    """
    base = (
        s.w_length * length
        + s.w_energy * energy
        + s.w_smoothness * smoothness
        + s.w_threat * threat
        + s.w_separation * separation
    )
    return base, s.mu_soft * soft + s.mu_violation * hard


def penalty_parts(terms: FleetTerms, settings: FleetSettings) -> tuple[np.ndarray, np.ndarray]:
    """J split as ``base + factor(t) · penalty`` (both (P,)); see :func:`total_fitness`."""
    return weighted_parts(
        settings,
        terms.length.sum(axis=1),
        terms.energy.sum(axis=1),
        terms.smoothness.sum(axis=1),
        terms.threat.sum(axis=1),
        terms.separation,
        terms.communication + terms.timeliness.sum(axis=1),
        (terms.violations + terms.violation_depth).sum(axis=1)
        + terms.separation_violations
        + terms.separation_shortfall,
    )


def fleet_on_time_grid(paths: np.ndarray, t_node: np.ndarray, n_grid: int) -> np.ndarray:
    """Positions (M, K, 3) of one plan's AUVs at K common times from 0 to the last arrival.

    ``paths`` (M, S, 3), ``t_node`` (M, S); linear in time, an arrived AUV holds its goal.
    """
    grid = np.linspace(0.0, t_node.max(), n_grid)
    return np.stack(
        [
            np.stack([np.interp(grid, t_node[m], paths[m, :, c]) for c in range(3)], -1)
            for m in range(paths.shape[0])
        ]
    )


@dataclass(frozen=True)
class PairTerms:
    """One AUV pair's terms on the common time grid (see :class:`FleetTerms`)."""

    separation: float  # f2 share of this pair
    communication: float  # g1 share (0 when the pair is not in the topology)
    close: float  # grid points closer than d_safe + margin
    shortfall: float  # Σ (d_safe + margin − d) over them [m]
    min_separation: float  # [m]


def pair_terms(
    s: FleetSettings, rel: np.ndarray, communicates: bool, straight_rel: np.ndarray | None = None
) -> PairTerms:
    """The terms of one pair from its relative positions ``rel`` (K, 3) on the time grid.

    Separation uses each step's closest approach (:func:`closest_approach`); communication
    the distance at the grid times beyond d_com — or beyond the pair's distance on their
    straight lines at those times (``straight_rel`` (K, 3)), where that is farther: the
    mission's geometry, not the plan, puts them there — averaged over the grid [m].
    """
    d = closest_approach(rel)
    hard = s.d_safe + s.separation_margin
    g1 = 0.0
    if communicates:
        allowed = np.full(rel.shape[0], s.d_com)
        if straight_rel is not None:
            allowed = np.maximum(allowed, np.linalg.norm(straight_rel, axis=-1))
        g1 = float(np.maximum(np.linalg.norm(rel, axis=-1) - allowed, 0.0).mean())
    return PairTerms(
        separation=float((np.maximum(s.d_safe - d, 0.0) ** 2).sum() / s.d_safe**2),
        communication=g1,
        close=float((d < hard).sum()),
        shortfall=float(np.maximum(hard - d, 0.0).sum()),
        min_separation=float(d.min()),
    )


def closest_approach(rel: np.ndarray) -> np.ndarray:
    """Per grid time k, the least |r| over [t_(k−1), t_k] for relative positions rel (K, 3)
    moving linearly between grid times (at k = 0, |r_0|)."""
    d = np.linalg.norm(rel, axis=-1)
    e = rel[1:] - rel[:-1]
    ee = (e * e).sum(-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.clip(1.0 - (rel[1:] * e).sum(-1) / ee, 0.0, 1.0)
    q = rel[1:] - (1.0 - s)[:, None] * e
    between = np.where(ee > 0, np.linalg.norm(q, axis=-1), d[1:])
    return np.concatenate([d[:1], np.minimum(d[1:], between)])


def _phi(gap: np.ndarray, width: float) -> np.ndarray:
    """Threat shape: 0 for gap ≥ width, rising to 1 at gap ≤ 0, ((width − gap)/width)²; a
    band of no width (width 0) is 0 at gap ≥ 0 and 1 below."""
    gap = np.asarray(gap, dtype=np.float64)
    width = np.asarray(width, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        shape = np.clip((width - gap) / width, 0.0, 1.0) ** 2
    return np.where(gap >= width, 0.0, np.where(width > 0.0, shape, 1.0))


def planning_box(bounds: np.ndarray, margin: float) -> np.ndarray:
    """The domain box (3, 2) [m] shrunk by ``margin`` on every face: what the planner
    treats as inside, so that the validator's exact box check holds between samples."""
    b = np.asarray(bounds, dtype=np.float64)
    return np.stack([b[:, 0] + margin, b[:, 1] - margin], axis=1)


def evaluate_reference(paths: np.ndarray, env: Environment, s: FleetSettings) -> FleetTerms:
    """All terms for paths (P, M, S, 3), in plain numpy (the readable reference).

    The current is looked up with ``env.current`` — for a frozen analytic field that is the
    exact field, whereas the fused kernels use it sampled on its snapshot grid.
    """
    paths = np.asarray(paths, dtype=np.float64)
    n_p, n_m, n_s, _ = paths.shape
    V = s.speeds[None, :]  # (1, M)

    # --- points: terrain, solids, box --------------------------------------------------
    altitude = env.altitude(paths)  # (P, M, S)
    if len(env.obstacles):
        each = env.obstacles.clearance_each(paths)  # (P, M, S, n_solids)
        clearance = each.min(axis=-1)
        threat_solids = _phi(each, s.delta_min).sum(axis=(-1, -2))
    else:
        clearance = np.full(altitude.shape, np.inf)
        threat_solids = np.zeros((n_p, n_m))
    box = planning_box(env.bounds, s.clearance_margin)
    lo, hi = box[:, 0], box[:, 1]
    below_band = _phi(altitude, s.altitude_min[None, :, None])
    above_band = np.clip((altitude - s.altitude_max[None, :, None]) / s.delta_min, 0.0, 1.0) ** 2
    threat = threat_solids + (below_band + above_band).sum(axis=-1)
    outside = np.maximum(lo - paths, 0.0).sum(-1) + np.maximum(paths - hi, 0.0).sum(-1)
    floor = s.altitude_floor[None, :, None]
    h_low = altitude < floor
    near = clearance < s.clearance_margin
    violations = (h_low.sum(-1) + near.sum(-1) + (outside > 0).sum(-1)).astype(np.float64)
    depth = (
        np.maximum(floor - altitude, 0.0).sum(-1)
        + np.maximum(s.clearance_margin - clearance, 0.0).sum(-1)
        + outside.sum(-1)
    )

    # --- segments: length, turning, time in the current --------------------------------
    seg = np.diff(paths, axis=2)  # (P, M, S-1, 3)
    seg_len = np.linalg.norm(seg, axis=-1)
    # The vehicle's envelope: each segment's climb, each interior sample's turn.
    rise = np.abs(seg[..., 2])
    with np.errstate(invalid="ignore"):  # inf (unchecked) × a zero-length segment: NaN, not steep
        cap = s.climb_ceiling[None, :, None] * seg_len
    steep = rise > cap
    a, b = seg[:, :, :-1, :2], seg[:, :, 1:, :2]
    cross = np.abs(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = (
            np.linalg.norm(a, axis=-1)
            * np.linalg.norm(b, axis=-1)
            * np.linalg.norm(a + b, axis=-1)
            / (2.0 * cross)
        )
    r_min = s.turn_floor[None, :, None]
    tight = (cross > 0.0) & (radius < r_min)
    violations = violations + steep.sum(-1) + tight.sum(-1)
    depth = (
        depth
        + np.where(steep, rise - cap, 0.0).sum(-1)
        + np.where(tight, r_min - radius, 0.0).sum(-1)
    )
    tangent = seg / np.maximum(seg_len, 1e-12)[..., None]
    mid = 0.5 * (paths[:, :, 1:] + paths[:, :, :-1])
    n_seg = n_s - 1
    dt = np.empty((n_p, n_m, n_seg))
    ground = np.empty((n_p, n_m, n_seg, 3))
    rel_speed = np.empty((n_p, n_m, n_seg))
    infeasible = np.zeros((n_p, n_m))
    t_node = np.zeros((n_p, n_m, n_s))
    for j in range(n_seg):  # the forward sweep: segment j starts when segment j−1 ends
        c = env.current(mid[:, :, j], t_node[:, :, j] + seg_len[:, :, j] / (2.0 * V))
        along = (c * tangent[:, :, j]).sum(-1)
        disc = along**2 - (c * c).sum(-1) + V**2
        vg = along + np.sqrt(np.maximum(disc, 0.0))
        bad = (disc < 0) | (vg <= 0)
        infeasible += bad
        vg_used = np.where(bad, V, vg)
        dt[:, :, j] = seg_len[:, :, j] / vg_used
        ground[:, :, j] = vg_used[..., None] * tangent[:, :, j]
        rel_speed[:, :, j] = np.linalg.norm(ground[:, :, j] - c, axis=-1)
        t_node[:, :, j + 1] = t_node[:, :, j] + dt[:, :, j]
    violations = violations + infeasible

    # Acceleration by backward differences of the segment velocities (a_0 = 0).
    accel = np.zeros_like(ground)
    if n_seg > 1:
        dt_mean = 0.5 * (dt[:, :, 1:] + dt[:, :, :-1])
        accel[:, :, 1:] = (ground[:, :, 1:] - ground[:, :, :-1]) / np.maximum(dt_mean, 1e-12)[
            ..., None
        ]
    energy = (
        (
            s.energy_alpha * (ground**2).sum(-1)
            + s.energy_beta * (accel**2).sum(-1)
            + s.energy_gamma * rel_speed
        )
        * dt
    ).sum(-1)
    cosang = np.clip((tangent[:, :, 1:] * tangent[:, :, :-1]).sum(-1), -1.0, 1.0)
    smoothness = np.arccos(cosang).sum(-1)
    arrival = t_node[:, :, -1]
    timeliness = np.where(
        np.isnan(s.arrival_targets)[None, :], 0.0, np.abs(arrival - s.arrival_targets[None, :])
    )

    # --- the fleet on a common time grid ----------------------------------------------
    separation = np.zeros(n_p)
    communication = np.zeros(n_p)
    min_sep = np.full(n_p, np.inf)
    close = np.zeros(n_p)
    shortfall = np.zeros(n_p)
    if n_m > 1:
        linked = {(int(i), int(j)) for i, j in s.pairs}
        for p in range(n_p):
            pos = fleet_on_time_grid(paths[p], t_node[p], s.time_samples)
            ref = s.straight_on_time_grid(np.linspace(0.0, t_node[p].max(), s.time_samples))
            for i in range(n_m):
                for j in range(i + 1, n_m):
                    pt = pair_terms(s, pos[i] - pos[j], (i, j) in linked, ref[i] - ref[j])
                    separation[p] += pt.separation
                    communication[p] += pt.communication
                    close[p] += pt.close
                    shortfall[p] += pt.shortfall
                    min_sep[p] = min(min_sep[p], pt.min_separation)

    return FleetTerms(
        length=seg_len.sum(-1),
        energy=energy,
        smoothness=smoothness,
        threat=threat,
        arrival_time=arrival,
        timeliness=timeliness,
        violations=violations,
        violation_depth=depth,
        min_clearance=clearance.min(-1),
        min_altitude=altitude.min(-1),
        separation=separation,
        communication=communication,
        min_separation=min_sep,
        separation_violations=close,
        separation_shortfall=shortfall,
    )
