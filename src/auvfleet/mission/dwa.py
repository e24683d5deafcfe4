"""Improved Dynamic Window Approach for one AUV (Sun & Lv 2025 §4, §5.4).

One call of :func:`dwa_step` samples the dynamic window
(:mod:`auvfleet.mission.dwa_candidates`), rolls every candidate out over
the horizon at once (arrays of shape (C, T_p, 3), no loop over candidates), discards the
inadmissible ones, scores the rest on the four normalised cost terms with the softmax
time-varying weights (plus the collaborative cost when a neighbour is in the trigger band)
and returns the best control — or, when nothing is admissible, the defined recovery
(brake and climb), flagged so the caller logs it.

Admissibility (hard, never traded against cost), for every rollout step:

- inside the domain, at least ``surface_margin`` below the surface;
- clearance to the static solids at least ``hard_clearance``, and altitude above the
  seabed at least the vehicle's altitude floor + ``floor_margin`` (and ``hard_clearance``)
  — or, for a vehicle already closer than that, not closer than now (so it can always
  back out, and cannot creep in);
- distance to every predicted moving obstacle's surface, less one standard deviation of
  the prediction, at least the dynamic safety distance d = v·t_resp + δ_min of that
  candidate (§4.3) — or not less than now;
- distance to every neighbour's announced rollout at least d_safe + v·t_resp, plus
  ``auv_margin`` for a neighbour with priority over this vehicle (this one yields) — or
  not less than now.

The cooperative window (§5.4) is a further constraint for the yielding vehicle while a
neighbour is in the trigger band d_safe < d < 2·d_safe
(:mod:`auvfleet.mission.cooperation`); it is dropped (and reported) only when it would
leave no admissible candidate.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from auvfleet.mission._kernels import best_candidate, rollout_kernel
from auvfleet.mission._vectors import norm as _norm
from auvfleet.mission.cooperation import Neighbour, trigger_band, window_held, window_now
from auvfleet.mission.dwa_candidates import dynamic_window, sample_controls, step_targets
from auvfleet.mission.prediction import collision_probability
from auvfleet.mission.slack import fixed_contact_slack as _fixed_contact_slack
from auvfleet.mission.slack import obstacle_contact_slack as _obstacle_contact_slack
from auvfleet.mission.slack import obstacle_risk as _obstacle_risk
from auvfleet.mission.slack import slack as _slack
from auvfleet.mission.vehicle import VehicleLimits, VehicleState

__all__ = [
    "DWAConfig",
    "Decision",
    "Hazards",
    "Neighbour",
    "cost_weights",
    "dwa_step",
]


@dataclass(frozen=True)
class DWAConfig:
    """Parameters of the local planner.

    Attributes
    ----------
    samples : int
        K, samples of (v, ω) per step (Table 1: 50).
    horizon : int
        T_p, rollout steps (Table 1: 10).
    vertical_levels : int
        Levels of the vertical speed w sampled with every (v, ω).
    yaw_resolution : float
        Δω_base [rad/s]; the resolution in force is Δω_base / (1 + ρ_obs/ρ_max).
    weight_rates : tuple of 4 float
        λ of the softmax weights of (goal, obstacle, smoothness, energy).
    progress_scale : float
        t̃ = mission progress × this scale (a decision on §4.2's t, docs/model.md).
    k_speed, k_yaw : float
        k1, k2 of C_energy = ∫ (k1 (v − V)² + k2 ω²) dt, V the cruise speed.
    epsilon : float
        ε of C_obs = 1 / (d_min + ε) [m].
    influence_distance : float
        d_min beyond which C_obs is zero; C_obs = max(0, 1/(d_min + ε) − 1/(d_infl + ε)) [m].
    hard_clearance : float
        Least clearance to solids and seabed [m].
    surface_margin : float
        Least depth below the surface [m].
    auv_margin : float
        Extra distance a yielding vehicle keeps beyond d_safe [m].
    collab_weight : float
        Weight of the normalised collaborative cost when it is active.
    theta_safe : float
        θ_safe at zero density [rad] (30°); scaled by 1 + ρ_obs/ρ_max.
    collision_threshold : float
        Collision probability above which the speed correction of §4.3 applies.
    recovery_tie : float
        A recovery prefers braking and climbing unless another candidate keeps this much
        farther inside the hard constraints [m].
    recovery_risk_tie : float
        A recovery chooses among the candidates whose risk of contact with a moving
        obstacle exceeds the least by at most this share of it.
    floor_margin : float
        Kept above the vehicle's altitude floor (``VehicleLimits.altitude_floor``) [m].
    band_hysteresis : float
        A neighbour enters the cooperative trigger band within 2·d_safe and leaves it
        beyond 2·d_safe plus this distance [m] (docs/decisions.md, "Giving way to a
        faster vehicle behind").
    """

    samples: int = 50
    horizon: int = 10
    vertical_levels: int = 3
    yaw_resolution: float = 0.1
    weight_rates: tuple[float, float, float, float] = (0.5, 1.0, 0.3, 0.7)
    progress_scale: float = 1.0
    k_speed: float = 1.0
    k_yaw: float = 1.0
    epsilon: float = 0.1
    influence_distance: float = 10.0
    hard_clearance: float = 1.0
    surface_margin: float = 0.5
    auv_margin: float = 1.0
    collab_weight: float = 0.25
    theta_safe: float = math.radians(30.0)
    collision_threshold: float = 0.5
    recovery_tie: float = 0.5
    recovery_risk_tie: float = 0.1
    floor_margin: float = 0.5
    band_hysteresis: float = 2.5


@dataclass(frozen=True)
class Safety:
    """Fleet-wide distances [m] and the reserved response time [s]."""

    d_safe: float
    delta_min: float
    t_resp: float


@dataclass(frozen=True)
class Hazards:
    """Predicted moving obstacles over the horizon, shared by the fleet for one step.

    Attributes
    ----------
    positions : ndarray, shape (T_p, N, 3)
        Predicted centres [m]; NaN for an obstacle nobody observes.
    std : ndarray, shape (T_p, N)
        Standard deviation of each predicted centre, per axis [m].
    radii : ndarray, shape (N,)
        Sphere radii [m].
    now : ndarray, shape (N, 3)
        Last observed centres [m] (NaN where unobserved).
    """

    positions: np.ndarray
    std: np.ndarray
    radii: np.ndarray
    now: np.ndarray

    def __post_init__(self):
        # What every rollout of the step needs, prepared once for the fleet: the obstacles
        # in sight, their predicted centres (T_p, n, 3) and radius + σ (T_p, n).
        seen = np.isfinite(self.now[:, 0]) if self.radii.size else np.zeros(0, bool)
        centres = np.ascontiguousarray(self.positions[:, seen])
        inflate = self.radii[seen] + np.nan_to_num(self.std[:, seen], nan=0.0)
        object.__setattr__(self, "seen", seen)
        object.__setattr__(self, "centres", centres)
        object.__setattr__(self, "inflate", np.ascontiguousarray(inflate))

    @classmethod
    def none(cls, horizon: int) -> Hazards:
        return cls(np.zeros((horizon, 0, 3)), np.zeros((horizon, 0)), np.zeros(0), np.zeros((0, 3)))


@dataclass
class Decision:
    """The outcome of one DWA step."""

    control: np.ndarray  # (3,) v, ω, w
    rollout: np.ndarray  # (T_p, 3)
    admissible: int  # candidates that passed the hard constraints
    candidates: int
    recovery: bool = False
    cooperative: bool = False  # a neighbour was in the trigger band
    cooperation_relaxed: bool = False
    speed_corrected: bool = False
    collision_probability: float = 0.0
    weights: np.ndarray = field(default_factory=lambda: np.zeros(4))
    d_safe_dynamic: float = 0.0
    band: tuple[str, ...] = ()  # the neighbours in the cooperative trigger band


def cost_weights(progress: float, rates: Sequence[float], scale: float) -> np.ndarray:
    """w_j(t) = exp(−λ_j t̃) / Σ_k exp(−λ_k t̃) with t̃ = progress · scale (§4.2)."""
    tt = min(max(float(progress), 0.0), 1.0) * scale
    z = [-float(lam) * tt for lam in rates]
    top = max(z)
    e = [math.exp(v - top) for v in z]
    total = sum(e)
    return np.array([v / total for v in e])


@dataclass
class _Rollouts:
    targets: np.ndarray  # (C, 3)
    controls: np.ndarray  # (C, T, 3) per step
    positions: np.ndarray  # (C, T, 3)
    headings: np.ndarray  # (C, T)
    least: np.ndarray  # (C, 3) least clearance, altitude, distance inside the box [m]

    @property
    def first(self) -> np.ndarray:
        """The control each candidate applies now (C, 3)."""
        return self.controls[:, 0]


def _roll(env, t: float, state: VehicleState, limits, targets, dt: float, steps: int, cfg, hazards):
    """Roll every target out (compiled: :func:`~auvfleet.mission._kernels.rollout_kernel`):
    approached at the acceleration limits, integrated in the current as the simulator
    moves the vehicle."""
    targets = np.ascontiguousarray(targets, dtype=np.float64)
    n = targets.shape[0]
    rates = np.array([limits.max_accel, limits.max_yaw_accel, limits.max_vertical_accel]) * dt
    b = env.bounds
    top = max(b[2, 1] - cfg.surface_margin, state.position[2])
    box = np.array([b[0, 0], b[0, 1], b[1, 0], b[1, 1], b[2, 0], top])
    pos = np.empty((n, steps, 3))
    head = np.empty((n, steps))
    ctrl = np.empty((n, steps, 3))
    least = np.empty((n, 4))
    centres, inflate = hazards.centres, hazards.inflate
    if centres.shape[1] and centres.shape[0] < steps:
        raise ValueError(f"hazards: {centres.shape[0]} predicted steps for a horizon of {steps}")
    rollout_kernel(
        np.asarray(state.position, dtype=np.float64),
        float(state.heading),
        state.controls,
        targets,
        rates,
        float(dt),
        float(t),
        box,
        *env.kernel_arrays,
        centres if centres.shape[1] else np.zeros((steps, 0, 3)),
        inflate if centres.shape[1] else np.zeros((steps, 0)),
        pos,
        head,
        ctrl,
        least,
    )
    return _Rollouts(targets, ctrl, pos, head, least)


def _cooperative_ok(
    state, r: _Rollouts, neighbours, limits, cfg, safety, dt, theta_safe, banded=()
):
    """Cooperative window of §5.4 for the yielding vehicle, on the control each candidate
    applies now; None when no neighbour is in the trigger band
    (:func:`~auvfleet.mission.cooperation.trigger_band`; or none holds)."""
    band = trigger_band(state.position, neighbours, safety.d_safe, cfg.band_hysteresis, banded)
    if not band:
        return None, band
    max_closing = limits.max_accel * safety.t_resp / dt
    ok = window_now(state.heading, r.first, band, state.position, dt, theta_safe, max_closing)
    return ok, band


def _held_window_ok(r: _Rollouts, band, limits, safety, dt, theta_safe) -> np.ndarray:
    """The cooperative window where each rollout's target is held
    (:func:`~auvfleet.mission.cooperation.window_held`)."""
    max_closing = limits.max_accel * safety.t_resp / dt
    return window_held(
        r.controls[:, -1], r.headings[:, -1], r.positions, band, dt, theta_safe, max_closing
    )


#: How far past a goal the vehicle passes the heading term steers, as a share of the
#: horizon's reach (at 0.5 a cross-current pushed the vehicle 5.4 m off its line;
#: docs/decisions.md, "Goals passed on the way, and the goal to stop at").
AIM_BEYOND = 0.25


def _goal_reference(position, limits: VehicleLimits, goal, beyond, reach: float):
    """Where the goal term steers and the reference speed of the energy term.

    Parameters
    ----------
    position : ndarray, shape (3,)
        The vehicle [m].
    limits : VehicleLimits
    goal : ndarray, shape (3,)
        The local goal [m].
    beyond : array_like, shape (3,) or None
        The next local goal when ``goal`` is passed on the way, else None [m].
    reach : float
        How far the horizon reaches at the top speed [m].

    Returns
    -------
    aim : ndarray, shape (3,)
        The point the heading error is measured to [m]: ``goal``, or for a goal passed on
        the way a point ``AIM_BEYOND`` of the reach past it towards ``beyond``.
    v_ref : float
        The cruise speed, or less where the goal is steeper than the vertical speed limit
        allows at cruise [m/s].

    Notes
    -----
    The global path is not planned with the vertical speed limit: at v = w_max·Δh/|Δz|
    the vehicle reaches the goal's depth as it reaches the goal, instead of passing over
    it and circling back. For a goal passed on the way the path goes on beyond it, so the
    climb can go on over the horizon's reach past it, and the heading term steers towards
    the next goal. Measured on this goal alone, Δh shrank as the vehicle neared each
    segmentation point and it slowed before every one (to 1.0–1.25 m/s) and sped up after
    it; and a rollout ending next to the goal read a small lateral offset as a large
    heading error.
    """
    to_goal = goal - position
    dz = abs(float(to_goal[2]))
    dh = math.hypot(float(to_goal[0]), float(to_goal[1]))
    passing = beyond is not None
    aim = goal
    if passing:
        on = np.asarray(beyond, dtype=np.float64) - goal
        aim = goal + on * min(1.0, AIM_BEYOND * reach / max(float(_norm(on)), 1e-9))
    v_ref = float(limits.cruise_speed)
    if dz > 1e-9:
        run = dh + reach if passing else dh
        v_ref = min(v_ref, max(0.3 * v_ref, limits.max_vertical_speed * run / dz))
    return aim, v_ref


def dwa_step(
    env,
    t: float,
    state: VehicleState,
    limits: VehicleLimits,
    goal,
    hazards: Hazards,
    neighbours: Sequence[Neighbour],
    cfg: DWAConfig,
    safety: Safety,
    *,
    dt: float,
    progress: float,
    density_ratio: float = 0.0,
    beyond=None,
    banded: Sequence[str] = (),
) -> Decision:
    """One decision of the improved DWA.

    Parameters
    ----------
    env : Environment
    t : float
        Simulation time [s].
    state : VehicleState
    limits : VehicleLimits
    goal : array_like, shape (3,)
        The local goal (the current segmentation point) [m].
    hazards : Hazards
    neighbours : sequence of Neighbour
        AUVs within d_com.
    cfg : DWAConfig
    safety : Safety
    dt : float
        Step [s].
    progress : float
        Mission progress in [0, 1] (share of the global path covered).
    density_ratio : float
        ρ_obs/ρ_max at the vehicle, in [0, 1].
    beyond : array_like, shape (3,), optional
        The next local goal [m], when ``goal`` is one the vehicle passes on its way rather
        than one it stops at (the last, or a waiting AUV's start).
    banded : sequence of str
        The neighbours in this vehicle's cooperative trigger band at its last decision
        (``Decision.band``): the band's edge has a hysteresis.

    Returns
    -------
    Decision
    """
    goal = np.asarray(goal, dtype=np.float64)
    steps = cfg.horizon
    reach = max(limits.max_speed * steps * dt, 1e-9)
    passing = beyond is not None
    aim, v_ref = _goal_reference(state.position, limits, goal, beyond, reach)
    # Targets are sampled over what the horizon can reach and approached at the
    # acceleration limits (decision, docs/decisions.md): a vehicle at rest in a current
    # can then see that speeding up takes it clear, which a control held from the
    # one-step window cannot show. The control applied now is always in that window.
    lo, hi = dynamic_window(state, limits, dt, steps)
    yaw_step = cfg.yaw_resolution / (1.0 + density_ratio)
    targets = step_targets(
        lo, hi, cfg.samples, cfg.vertical_levels, yaw_step, limits.cruise_speed, v_ref,
        speed_now=state.speed,
    )  # fmt: skip
    r = _roll(env, t, state, limits, targets, dt, steps, cfg, hazards)
    slack = _slack(env, state, r, hazards, neighbours, cfg, safety, limits)
    admissible = slack.total >= 0.0
    theta = cfg.theta_safe * (1.0 + density_ratio)
    coop, band = _cooperative_ok(
        state, r, neighbours, limits, cfg, safety, dt, theta, tuple(banded)
    )
    # What the vehicle would choose if the moving obstacles were not there: the candidate
    # the speed correction of §4.3 looks at (below).
    clear = np.minimum(slack.static, slack.auv) >= 0.0
    relaxed = False
    if coop is not None:
        # The window now and where the target is held; failing that, now only; failing
        # that, relaxed (the hard constraints still hold).
        held = coop & _held_window_ok(r, band, limits, safety, dt, theta)
        for mask in (held, coop):
            if np.any(admissible & mask):
                admissible &= mask
                break
        else:
            relaxed = True
        for mask in (held, coop):
            if np.any(clear & mask):
                clear &= mask
                break
    weights = cost_weights(progress, cfg.weight_rates, cfg.progress_scale)
    n_adm = int(admissible.sum())
    if n_adm == 0:
        return _recover(
            env, t, state, limits, lo, hi, hazards, neighbours, cfg, safety, dt, weights, band
        )

    P = r.positions
    u = r.controls
    # Physical scales of the terms (floors of their spans): a quarter turn off the goal,
    # the cost of coming from d_infl to δ_min of an obstacle, the largest change of yaw
    # rate in one step, and a 50 % speed error held over the horizon.
    floors = np.array(
        [
            0.5,
            1.0 / (safety.delta_min + cfg.epsilon) - 1.0 / (cfg.influence_distance + cfg.epsilon),
            limits.max_yaw_accel * dt * dt,
            cfg.k_speed * (0.5 * limits.cruise_speed) ** 2 * steps * dt,
            0.0,
        ]
    )
    collab = np.zeros(u.shape[0])
    for nb in band:
        d = _norm(P - nb.intent[None, :steps]).min(axis=1)
        vi = (P[:, 0] - state.position) / dt
        collab += 1.0 / np.maximum(d, 1e-6) ** 2 + _norm(vi - nb.velocity) / limits.max_speed
    # The cost terms (decisions in docs/decisions.md), in one compiled pass:
    # - goal: heading error to the local goal at the rollout's end / π, plus the distance
    #   left over the horizon's reach;
    # - obstacle: max(0, 1/(d_min + ε) − 1/(d_infl + ε)) — beyond the influence distance an
    #   obstacle costs nothing, or min–max normalisation would blow up meaningless
    #   differences (30 m vs 31 m above the seabed);
    # - smoothness: the mean change of the yaw rate per step — |θ_i+1 − θ_i| itself would
    #   charge every turn the route needs;
    # - energy: ∫ k1 (v − V)² + k2 ω² dt — ∫ k1 v² alone rewards stopping;
    # - collaborative (neighbours in the trigger band): Σ 1/d² + ‖v_i − v_j‖ / v_max.
    score = functools.partial(
        best_candidate,
        np.ascontiguousarray(P[:, -1]),
        np.ascontiguousarray(r.headings[:, -1]),
        u,
        slack.d_min,
    )
    rest = (
        collab,
        goal,
        aim,
        float(state.yaw_rate),
        weights,
        floors,
        v_ref,
        cfg.k_speed,
        cfg.k_yaw,
        cfg.epsilon,
        cfg.influence_distance,
        reach,
        float(dt),
        cfg.collab_weight if band else 0.0,
        # The goal term counts progress up to the reference speed's (kernel's notes):
        # without it, 1.75 and 2 m/s tied with the cruise speed and the speed chattered.
        max(float(_norm(goal - state.position)) - v_ref * steps * dt, 0.0),
        # A goal to stop at (the last, or a waiting AUV's start): the heading error counts
        # in proportion to the distance left, up to the horizon's reach. At full weight,
        # every rollout that moved went past a goal nearer than the least speed's reach
        # and saw it behind: a vehicle at rest 2.7 m from its last goal stayed at rest.
        not passing,
    )
    best = score(admissible, *rest)
    control = r.first[best].copy()
    rollout = P[best]
    d_dyn = float(slack.d_dyn[best])
    p_coll, corrected = 0.0, False
    if hazards.seen.any():
        # §4.3's speed correction, on the margin admissibility keeps: the probability that
        # a predicted obstacle comes within its radius + the dynamic safety distance
        # d = v·t_resp + δ_min of the rollout the vehicle would fly were the obstacles
        # not there. Above the threshold that course is in conflict: the vehicle keeps it
        # at the corrected speed if that is admissible, else takes the best admissible
        # candidate. (Measured on the admissible choice itself, the probability stays
        # below 50 %: admissibility already keeps radius + σ + d.)
        preferred = score(clear, *rest) if clear.any() else best
        p = collision_probability(
            hazards.positions,
            hazards.std,
            P[preferred][:, None, :],
            hazards.radii + slack.d_dyn[preferred],
        )
        p_coll = float(np.nanmax(p)) if np.isfinite(p).any() else 0.0
        if p_coll > cfg.collision_threshold and preferred != best:
            fix = _speed_correction(
                env, t, state, limits, r.targets[preferred], p, hazards, cfg, safety, dt,
                neighbours, theta if band else None, tuple(nb.name for nb in band),
            )  # fmt: skip
            if fix is not None:
                control, rollout, d_dyn, corrected = *fix, True
    return Decision(
        control=control,
        rollout=rollout,
        admissible=n_adm,
        candidates=u.shape[0],
        cooperative=bool(band),
        cooperation_relaxed=relaxed,
        speed_corrected=corrected,
        collision_probability=p_coll,
        weights=weights,
        d_safe_dynamic=d_dyn,
        band=tuple(nb.name for nb in band),
    )


def _speed_correction(
    env, t, state, limits, control, p, hazards, cfg, safety, dt, neighbours, theta, banded=()
):
    """§4.3: v_new = v_prev · max(0, 1 − d / ‖p̂_obs − p_AUV‖), d = v_prev·t_resp + δ_min,
    with p̂_obs the predicted centre of the obstacle most likely to conflict (at the step
    where it is) and p_AUV the vehicle now, on the course of the target ``control``
    (v, ω, w); the new speed is approached at the deceleration limit. Returns ``(control,
    rollout, d)`` with d its dynamic safety distance [m], or None when the correction
    would not slow the vehicle or its rollout is not admissible.

    ``p`` (T_p, N) are the conflict probabilities of that course's rollout; ``theta``
    the cooperative window's θ_safe when a neighbour is in the trigger band (else None),
    ``banded`` the names of the band's neighbours.
    """
    k, j = np.unravel_index(int(np.nanargmax(p)), p.shape)
    distance = float(_norm(hazards.positions[k, j] - state.position))
    d_dyn = state.speed * safety.t_resp + safety.delta_min
    v_new = state.speed * max(0.0, 1.0 - d_dyn / max(distance, 1e-9))
    if v_new >= control[0] - 1e-9:
        return None
    target = np.array(control, dtype=np.float64)
    target[0] = v_new
    r = _roll(env, t, state, limits, target[None, :], dt, cfg.horizon, cfg, hazards)
    slack = _slack(env, state, r, hazards, neighbours, cfg, safety, limits)
    if slack.total[0] < 0.0:
        return None
    if theta is not None:
        ok, _ = _cooperative_ok(state, r, neighbours, limits, cfg, safety, dt, theta, banded)
        if ok is not None and not ok[0]:
            return None
    return r.first[0].copy(), r.positions[0], float(slack.d_dyn[0])


def _recover(env, t, state, limits, lo, hi, hazards, neighbours, cfg, safety, dt, weights, band):
    """Recovery when nothing is admissible: brake and climb — towards zero speed and the
    highest vertical speed that keeps below the surface margin, at the limits — unless
    some sampled candidate keeps clearly farther inside the hard constraints (braking in
    the path of an obstacle that is overtaking the vehicle is the worst thing to do).

    Candidates are the brake-and-climb rollouts over seven yaw rates and every sampled
    target. The choice is made in three rounds (docs/decisions.md, "Recovery"):

    1. out of contact with the known lines — solids, the altitude floor, the walls, the
       neighbours' d_safe (:func:`~auvfleet.mission.slack.fixed_contact_slack`) — where
       any candidate is, else as near it as the best;
    2. of those, the candidates whose risk of contact with a moving obstacle
       (:func:`~auvfleet.mission.slack.obstacle_risk`) is within ``recovery_risk_tie`` of
       the least;
    3. of those, contact first: among the ones that keep ``hard_clearance`` from contact
       (:func:`~auvfleet.mission.slack.contact_slack`, the obstacles' surfaces inflated
       by σ included), if any, the one whose rollout stays farthest inside the hard
       constraints wins, else the one that keeps farthest from contact; the
       brake-and-climb set on near ties (within ``recovery_tie`` metres).

    The choice may still be inadmissible: the caller logs the recovery either way.
    """
    w_top = (env.bounds[2, 1] - cfg.surface_margin - state.position[2]) / (cfg.horizon * dt)
    w = float(np.clip(w_top, lo[2], hi[2]))
    omegas = np.linspace(lo[1], hi[1], 7)
    brake = np.stack([np.zeros_like(omegas), omegas, np.full_like(omegas, w)], axis=1)
    targets = np.concatenate([brake, sample_controls(
        lo, hi, cfg.samples, cfg.vertical_levels, cfg.yaw_resolution,
        extra_speeds=(limits.cruise_speed, limits.max_speed), extra_yaw=(0.0,),
    )])  # fmt: skip
    rb = _roll(env, t, state, limits, targets, dt, cfg.horizon, cfg, hazards)
    slack = _slack(env, state, rb, hazards, neighbours, cfg, safety, limits)
    # Out of contact with what is known (solids, the band's floor, the walls, the
    # neighbours' announced rollouts) where any candidate is; then the least risk of
    # contact with a moving obstacle, as the prediction's error puts it; then, among the
    # candidates within the share recovery_risk_tie of that risk, contact first (below).
    fixed = _fixed_contact_slack(env, state, rb, neighbours, safety, limits)
    risk = np.where(fixed >= min(0.0, fixed.max()), _obstacle_risk(rb, hazards), np.inf)
    least_risk = risk.min()
    near_least = risk <= least_risk + max(cfg.recovery_risk_tie * least_risk, 1e-6)
    # Contact first: where some candidates keep hard_clearance from every solid, the
    # band's floor, the domain's walls, every moving obstacle and every neighbour's
    # d_safe, the choice is among them; else the one that keeps farthest from contact.
    # Without this, a candidate deep inside an obstacle's dynamic safety distance
    # (v·t_resp + δ_min, metres) counted as worse than one a metre into a solid, and
    # recoveries drove vehicles into solids.
    # (contact_slack, from the known lines measured above and the obstacles' part).
    contact = np.minimum(fixed, _obstacle_contact_slack(state, rb, hazards))
    keep = np.minimum(contact, cfg.hard_clearance)
    keep = np.where(near_least, keep, -np.inf)
    if keep.max() >= cfg.hard_clearance:
        total = np.where(keep >= cfg.hard_clearance, slack.total, -np.inf)
    else:
        total = keep
    n_brake = brake.shape[0]
    best_brake = int(np.argmax(total[:n_brake]))
    best_any = int(np.argmax(total))
    best = best_any if total[best_any] > total[best_brake] + cfg.recovery_tie else best_brake
    return Decision(
        control=rb.first[best].copy(),
        rollout=rb.positions[best],
        admissible=0,
        candidates=0,
        recovery=True,
        cooperative=bool(band),
        weights=weights,
        d_safe_dynamic=float(slack.d_dyn[best]),
        band=tuple(nb.name for nb in band),
    )
