"""The fleet mission (Sun & Lv 2025 §5, Algorithm 1): fly the global plan in simulated time.

:func:`run_mission` takes a feasible global plan and executes it at Δt:

1. the plan's paths are smoothed together (:mod:`auvfleet.mission.smoothing`) into the
   reference trajectories, with departure delays where the timing needs adjusting;
2. segmentation points on each reference are the local goals, pursued in turn;
3. every step the moving obstacles are sensed (pooled by the fleet) and predicted; the
   AUVs decide in priority order — more remaining path first (it keeps course), ties by
   fleet order — each with the improved DWA, seeing the fresh intents of those before it
   (to which it yields) and the previous intents of those after it; then all move in the
   true current and the obstacles step on;
4. an AUV that strays more than ``replan_deviation`` from its reference, or makes no
   progress along it for ``stuck_time``, has its remainder re-planned (rolling, validated);
5. at the end the executed trajectories go to the independent validator, extended to
   the moving obstacles: its findings, not the planner's belief, are the collisions.

Every random draw (obstacle motion, sensor noise, re-planning) comes from generators
spawned from the mission seed.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from auvfleet.mission.dwa import DWAConfig, Hazards, Neighbour, Safety, dwa_step
from auvfleet.mission.replan import adapt_replan_weights, replan_remaining
from auvfleet.mission.result import Collision, MissionResult, MissionTrace
from auvfleet.mission.segmentation import segmentation_indices
from auvfleet.mission.smoothing import smooth_fleet
from auvfleet.mission.tracking import ObstacleTracker
from auvfleet.mission.vehicle import VehicleLimits, VehicleState, advance
from auvfleet.planning.channel_injection import DEFAULT_WEIGHTS
from auvfleet.planning.moving import PredictedObstacles
from auvfleet.planning.plan import PlanResult, full_params, scenario_envelopes
from auvfleet.scenario.model import Scenario
from auvfleet.validation import ObstacleTracks, validate_trajectories

__all__ = ["dwa_config", "polyline_distance", "run_mission"]

# Streams of the mission generator: obstacle motion, sensor noise, re-planning seeds.
_MOTION, _SENSING, _REPLAN = range(3)
# Steps between updates of the local obstacle density at each AUV (it changes slowly and
# costs a disc integral).
_DENSITY_EVERY = 8
# Steps between checks of each AUV's remaining route against the obstacles' forecast.
_CONFLICT_EVERY = 10
# Longest detour a re-plan for a predicted conflict may add, in units of d_safe.
_DETOUR_LIMIT = 4.0


def dwa_config(scenario: Scenario) -> DWAConfig:
    """The DWA parameters of a scenario's ``[dwa]`` section."""
    d = scenario.dwa
    return DWAConfig(
        samples=d.samples,
        horizon=d.horizon,
        vertical_levels=d.vertical_levels,
        yaw_resolution=d.yaw_resolution,
        weight_rates=tuple(d.weight_rates),
        progress_scale=d.progress_scale,
    )


def polyline_distance(points, line) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each of ``points`` (N, 3) to the polyline ``line`` (S, 3), and the
    arc-length position of the nearest point on it (N,) [m]."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    a = line[:-1]
    ab = line[1:] - a
    ll = np.einsum("ij,ij->i", ab, ab)
    s = np.einsum("nij,ij->ni", p[:, None] - a[None], ab) / np.maximum(ll, 1e-12)
    s = np.clip(s, 0.0, 1.0)
    q = a[None] + s[..., None] * ab[None]
    d = np.linalg.norm(p[:, None] - q, axis=-1)
    k = np.argmin(d, axis=1)
    arc = np.concatenate([[0.0], np.cumsum(np.sqrt(ll))])
    rows = np.arange(p.shape[0])
    return d[rows, k], arc[k] + s[rows, k] * np.sqrt(ll[k])


@dataclass
class _Route:
    """The path an AUV is following and its local goals."""

    points: np.ndarray  # (S, 3)
    t: np.ndarray  # (S,)
    seg_idx: np.ndarray  # (K,) indices into points
    arc: np.ndarray  # (S,) cumulative length
    segment: int = 0  # local goal being pursued (into seg_idx)

    @property
    def length(self) -> float:
        return float(self.arc[-1])

    @property
    def local_goal(self) -> np.ndarray:
        return self.points[self.seg_idx[self.segment]]


def _route(env, points, t, scenario: Scenario) -> _Route:
    m = scenario.mission
    idx = segmentation_indices(
        env,
        points,
        t,
        spacing=m.segment_spacing,
        alpha=m.segment_alpha,
        density_max=scenario.density_max,
    )
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    return _Route(np.asarray(points, np.float64), np.asarray(t, np.float64), idx, arc)


def _initial_heading(points: np.ndarray) -> float:
    for k in range(1, points.shape[0]):
        d = points[k] - points[0]
        if math.hypot(d[0], d[1]) > 1.0:
            return math.atan2(d[1], d[0])
    return 0.0


def _kind_partner(v) -> str:
    """The other party of a validator violation."""
    if v.kind == "below_seabed":
        return "seabed"
    if v.kind == "outside_domain":
        return "domain"
    return str(getattr(v, "other", None) or getattr(v, "subject", None) or v.kind)


def run_mission(
    scenario: Scenario,
    env,
    plan: PlanResult,
    *,
    seed: int = 0,
    algorithm: str = "imopso",
    progress: Callable[[float, float, int, int], None] | None = None,
    initial_headings=None,
) -> MissionResult:
    """Fly ``plan`` in ``env`` and judge the executed trajectories independently.

    Parameters
    ----------
    scenario : Scenario
    env : Environment
    plan : PlanResult
        The fleet's global plan (its paths and timing).
    seed : int
        Seeds obstacle motion, sensor noise and re-planning.
    algorithm : str
        Global planner used for re-planning.
    progress : callable, optional
        ``progress(sim_time, max_time, arrived, fleet_size)`` after every step.
    initial_headings : array_like, shape (M,), optional
        Yaw of each AUV at the start [rad]; by default along its reference path.

    Returns
    -------
    MissionResult
    """
    wall0 = time.perf_counter()
    ms = scenario.mission
    dt = ms.dt
    cfg = dwa_config(scenario)
    safety = Safety(scenario.safety.d_safe, scenario.safety.delta_min, scenario.safety.t_resp)
    streams = np.random.SeedSequence([seed, 5]).spawn(3)
    rng_motion = np.random.default_rng(streams[_MOTION])
    rng_sense = np.random.default_rng(streams[_SENSING])
    replan_seeds = np.random.default_rng(streams[_REPLAN])
    names = tuple(a.name for a in scenario.auvs)
    M = len(names)
    limits = [VehicleLimits.from_auv(a, scenario.safety.altitude_tolerance) for a in scenario.auvs]
    goals = np.array([a.goal for a in scenario.auvs], dtype=np.float64)
    starts = np.array([a.start for a in scenario.auvs], dtype=np.float64)
    e = scenario.planner.energy

    # 1. Reference trajectories and 2. their local goals.
    smooth = smooth_fleet(
        env,
        [p.t for p in plan.paths],
        [p.points for p in plan.paths],
        jerk_limit=ms.jerk_limit,
        d_safe=safety.d_safe,
        eta=ms.separation_eta,
        max_delay=ms.max_departure_delay,
    )
    routes = [_route(env, smooth.points[m], smooth.t[m], scenario) for m in range(M)]
    global_paths = [np.asarray(p.points, dtype=np.float64) for p in plan.paths]
    delays = smooth.delays
    planned_end = max(float(r.t[-1]) for r in routes)
    t_max = ms.max_duration if ms.max_duration is not None else 3.0 * planned_end + 60.0

    if initial_headings is None:
        headings = [_initial_heading(routes[m].points) for m in range(M)]
    else:
        headings = [float(h) for h in np.asarray(initial_headings, dtype=np.float64).reshape(M)]
    states = [VehicleState(position=starts[m].copy(), heading=headings[m]) for m in range(M)]
    dyn = env.dynamic
    ostate = dyn.initial_state()
    tracker = ObstacleTracker(
        dyn,
        dt,
        cfg.horizon,
        alpha=ms.prediction_blend,
        position_noise=ms.sensor_noise[0],
        velocity_noise=ms.sensor_noise[1],
        refit_every=ms.arima_refit,
    )
    ranges = np.array([lim.sensing_range for lim in limits])
    arrived = np.zeros(M, dtype=bool)
    arrival: dict[str, float | None] = dict.fromkeys(names)
    intents = [np.repeat(starts[m][None], cfg.horizon, axis=0) for m in range(M)]
    ground_v = np.zeros((M, 3))
    energy_rows: list[list[float]] = [[0.0] * len(r.seg_idx) for r in routes]
    best_arc = np.zeros(M)
    last_progress_t = np.zeros(M)
    last_replan_t = np.full(M, -np.inf)
    replans = np.zeros(M, dtype=np.int64)
    recoveries = np.zeros(M, dtype=np.int64)
    in_band = np.zeros(M, dtype=bool)
    rho = np.full(M, np.nan)
    lookahead = np.array(
        [max(2.0 * ms.goal_tolerance, lim.max_speed * cfg.horizon * dt) for lim in limits]
    )
    events: list[dict] = []
    # Re-planning with prediction (§3.1.3): the forecast over the re-plan's horizon, and
    # the channel-score weights each AUV's re-plans adapt.
    predictive = ms.replan_prediction and len(dyn) > 0
    forecast_steps = max(1, round(ms.replan_horizon / dt))
    replan_params = full_params(scenario, algorithm, {})
    adapts = replan_params.get("seeding") == "channels" and "eta" in replan_params
    channel_weights = [DEFAULT_WEIGHTS] * M
    predicted_replans = np.zeros(M, dtype=np.int64)
    adaptations = np.zeros(M, dtype=np.int64)
    corrections = np.zeros(M, dtype=np.int64)
    handled: list[set[str]] = [set() for _ in range(M)]

    rows_t, rows_pos, rows_head, rows_speed, rows_active = [], [], [], [], []
    rows_obs, rows_dsafe, rows_seg = [], [], []
    d_dyn = np.array([safety.delta_min] * M)
    t = 0.0
    step = 0
    while True:
        pos = np.array([s.position for s in states])
        rows_t.append(t)
        rows_pos.append(pos)
        rows_head.append([s.heading for s in states])
        rows_speed.append([s.speed for s in states])
        rows_active.append(~arrived)
        rows_obs.append(ostate.positions.copy())
        rows_dsafe.append(d_dyn.copy())
        rows_seg.append([r.segment for r in routes])
        if arrived.all() or t >= t_max - 1e-9:
            break

        tracker.observe(ostate, pos[~arrived], ranges[~arrived], rng_sense)
        hazards = tracker.predict(ostate) if len(dyn) else Hazards.none(cfg.horizon)
        remaining = np.array([routes[m].length - best_arc[m] for m in range(M)])
        order = sorted(np.flatnonzero(~arrived), key=lambda m: (-remaining[m], m))
        new_intents = [None] * M
        controls = [np.zeros(3) for _ in range(M)]
        decided: set[int] = set()
        holding = np.zeros(M, dtype=bool)
        for m in order:
            st = states[m]
            waiting = t < delays[m]
            if waiting and not _must_give_way(st, starts[m], hazards, safety, ms.goal_tolerance):
                # Waiting for its departure: station keeping at the start.
                new_intents[m] = np.repeat(st.position[None], cfg.horizon, axis=0)
                holding[m] = True
                decided.add(m)
                continue
            neighbours = []
            for j in range(M):
                if j == m or np.linalg.norm(pos[j] - st.position) > scenario.safety.d_com:
                    continue
                if j in decided or arrived[j]:
                    intent = new_intents[j] if new_intents[j] is not None else intents[j]
                    holds = True
                else:
                    prev = intents[j]
                    intent = np.vstack([prev[1:], prev[-1] + ground_v[j] * dt])
                    holds = False
                neighbours.append(
                    Neighbour(names[j], pos[j], ground_v[j], intent, holds, parked=bool(arrived[j]))
                )
            route = routes[m]
            if step % _DENSITY_EVERY == 0 or np.isnan(rho[m]):
                rho[m] = float(env.density(st.position[None])[0]) / scenario.density_max
            decision = dwa_step(
                env,
                t,
                st,
                limits[m],
                starts[m] if waiting else route.local_goal,  # a waiting AUV gives way
                hazards,
                neighbours,
                cfg,
                safety,
                dt=dt,
                progress=best_arc[m] / max(route.length, 1e-9),
                density_ratio=min(max(rho[m], 0.0), 1.0),
            )
            if decision.recovery:
                recoveries[m] += 1
                events.append({"t": t, "auv": names[m], "event": "recovery", "detail": ""})
            if decision.speed_corrected:
                corrections[m] += 1
                events.append(
                    {
                        "t": t,
                        "auv": names[m],
                        "event": "speed_correction",
                        "detail": f"p={decision.collision_probability:.2f}",
                    }
                )
            if decision.cooperative and not in_band[m]:
                events.append({"t": t, "auv": names[m], "event": "cooperation", "detail": ""})
            in_band[m] = decision.cooperative
            controls[m] = decision.control
            new_intents[m] = decision.rollout
            d_dyn[m] = decision.d_safe_dynamic
            decided.add(m)

        # Everyone moves in the true current; the obstacles step on.
        for m in order:
            if holding[m]:
                continue
            st = states[m]
            c = env.current(st.position[None], t)[0]
            new = advance(st, controls[m], c, dt)
            v_new = (new.position - st.position) / dt
            acc = np.linalg.norm(v_new - ground_v[m]) / dt
            through = math.hypot(new.speed, new.vertical_speed)
            energy = (e.alpha * float(v_new @ v_new) + e.beta * acc**2 + e.gamma * through) * dt
            energy_rows[m][
                routes[m].segment if routes[m].segment < len(energy_rows[m]) else -1
            ] += energy
            ground_v[m] = v_new
            states[m] = new
        for m in range(M):
            if new_intents[m] is not None:
                intents[m] = new_intents[m]
        ostate = dyn.step(ostate, dt, rng_motion) if len(dyn) else ostate
        t = (step + 1) * dt
        step += 1

        # Arrivals, local goals, deviation and re-planning.
        forecast: PredictedObstacles | None = None
        forecast_made = False
        for m in order:
            st = states[m]
            route = routes[m]
            if np.linalg.norm(st.position - goals[m]) <= ms.goal_tolerance:
                arrived[m] = True
                arrival[names[m]] = t
                states[m] = VehicleState(st.position, st.heading)  # stops
                # It holds its goal from now on: that, not its last rollout, is what its
                # neighbours must keep clear of.
                intents[m] = np.repeat(st.position[None], cfg.horizon, axis=0)
                ground_v[m] = 0.0
                events.append({"t": t, "auv": names[m], "event": "arrived", "detail": ""})
                continue
            if t < delays[m]:
                continue
            dev, arc = polyline_distance(st.position, route.points)
            dev, arc = float(dev[0]), float(arc[0])
            if arc > best_arc[m] + 0.5:
                best_arc[m] = arc
                last_progress_t[m] = t
            # Pursue the next local goal once the current one is within the horizon's reach
            # (so no rollout overshoots its goal and the vehicle does not slow down at every
            # segmentation point) or already passed along the path.
            while route.segment < len(route.seg_idx) - 1 and (
                np.linalg.norm(st.position - route.local_goal) < lookahead[m]
                or best_arc[m] >= route.arc[route.seg_idx[route.segment]]
            ):
                route.segment += 1
                events.append(
                    {"t": t, "auv": names[m], "event": "segment", "detail": str(route.segment)}
                )
            stuck = t - last_progress_t[m] > ms.stuck_time
            strayed = dev > ms.replan_deviation
            may_replan = replans[m] < ms.max_replans and t - last_replan_t[m] >= 0.5 * ms.stuck_time
            if not may_replan:
                continue
            if (
                predictive
                and not forecast_made
                and (stuck or strayed or step % _CONFLICT_EVERY == 0)
            ):
                forecast = tracker.forecast(
                    ostate, forecast_steps, margin=safety.delta_min, alpha=ms.prediction_blend
                )
                forecast_made = True
            conflict = None
            if forecast is not None and not (stuck or strayed) and step % _CONFLICT_EVERY == 0:
                met = _route_conflict(
                    route, best_arc[m], limits[m].cruise_speed, forecast, 0.5 * ms.replan_horizon
                )
                # Once per obstacle and AUV until that conflict clears: the local planner
                # handles what a re-plan could not.
                if met is None:
                    handled[m].clear()
                elif met not in handled[m]:
                    conflict = met
                    handled[m].add(met)
            if not (stuck or strayed or conflict):
                continue
            last_replan_t[m] = t
            new_route = replan_remaining(
                scenario,
                env,
                m,
                st.position,
                algorithm=algorithm,
                seed=int(replan_seeds.integers(2**31)),
                particles=ms.replan_particles,
                iterations=ms.replan_iterations,
                forecast=forecast,
                weights=channel_weights[m],
            )
            why = (
                "stuck"
                if stuck
                else f"deviation {dev:.1f} m"
                if strayed
                else f"predicted conflict with {conflict}"
            )
            if forecast is not None:
                why += f"; forecast of {int(np.isfinite(forecast.observed[:, 0]).sum())} obstacles"
            if not new_route.feasible:
                if new_route.predicted_conflicts:
                    why += f"; {new_route.predicted_conflicts} predicted conflicts"
                events.append({"t": t, "auv": names[m], "event": "replan_failed", "detail": why})
                continue
            longer = _length(new_route.points) - (route.length - best_arc[m])
            if conflict and longer > _DETOUR_LIMIT * scenario.safety.d_safe:
                # A way round an obstacle that is still ahead is worth a detour of a few
                # d_safe, not a new route: the local planner yields to it instead.
                why += f"; {longer:.0f} m longer, kept the route"
                events.append({"t": t, "auv": names[m], "event": "replan_failed", "detail": why})
                continue
            replans[m] += 1
            predicted_replans[m] += forecast is not None
            routes[m] = _route(env, new_route.points, t + new_route.t, scenario)
            energy_rows[m].extend([0.0] * len(routes[m].seg_idx))
            best_arc[m] = 0.0
            last_progress_t[m] = t
            events.append({"t": t, "auv": names[m], "event": "replan", "detail": why})
            if adapts:
                # The weights for this AUV's next re-plan (§3.1.3).
                w = adapt_replan_weights(
                    new_route.problem, channel_weights[m], float(replan_params["eta"])
                )
                channel_weights[m] = tuple(float(v) for v in w)
                adaptations[m] += 1
                events.append(
                    {
                        "t": t,
                        "auv": names[m],
                        "event": "weights",
                        "detail": ", ".join(f"{v:.3f}" for v in channel_weights[m]),
                    }
                )
        if progress is not None:
            progress(t, t_max, int(arrived.sum()), M)

    # --- the record ----------------------------------------------------------------------
    T = np.asarray(rows_t)
    positions = np.asarray(rows_pos)
    active = np.asarray(rows_active)
    obstacle_positions = np.asarray(rows_obs).reshape(T.size, len(dyn), 3)
    trace = MissionTrace(
        t=T,
        positions=positions,
        headings=np.asarray(rows_head),
        speeds=np.asarray(rows_speed),
        active=active,
        obstacle_positions=obstacle_positions,
        separation=_least_separation(positions),
        clearance=_clearance_trace(env, positions, obstacle_positions, dyn.radii),
        d_safe_dynamic=np.asarray(rows_dsafe),
        segment=np.asarray(rows_seg, dtype=np.int64),
    )
    executed_t, executed_p = [], []
    for m in range(M):
        last = int(np.flatnonzero(active[:, m])[-1]) + 1 if active[:, m].any() else 0
        last = min(last, T.size - 1)
        executed_t.append(T[: last + 1])
        executed_p.append(positions[: last + 1, m])
    report = validate_trajectories(
        env,
        list(zip(executed_t, executed_p, strict=True)),
        names,
        safety.d_safe,
        obstacles=ObstacleTracks(T, obstacle_positions, dyn.radii, dyn.names) if len(dyn) else None,
        envelopes=scenario_envelopes(scenario),
    )
    collisions = [
        Collision(
            auv=v.auv,
            with_=_kind_partner(v),
            kind=v.kind,
            t=float(v.t),
            position=tuple(float(c) for c in v.position),
        )
        for v in report.violations
    ]
    deviation = [polyline_distance(executed_p[m], global_paths[m])[0] for m in range(M)]
    all_dev = np.concatenate(deviation) if deviation else np.zeros(0)
    markers = [
        _deviation_markers(executed_p[m], deviation[m], ms.deviation_marker) for m in range(M)
    ]
    per_auv_energy = [float(sum(row)) for row in energy_rows]
    metrics = {
        "min_clearance": float(report.min_clearance),
        "min_altitude": float(report.min_altitude),
        "min_separation": float(report.min_separation),
        "min_obstacle_distance": float(getattr(report, "min_obstacle_distance", np.inf)),
        "max_deviation": float(all_dev.max()) if all_dev.size else 0.0,
        "mean_deviation": float(all_dev.mean()) if all_dev.size else 0.0,
        "energy": float(sum(per_auv_energy)),
        "energy_per_auv": dict(zip(names, per_auv_energy, strict=True)),
        "energy_matrix": [list(row) for row in energy_rows],
        "replans": int(replans.sum()),
        "replans_per_auv": dict(zip(names, replans.tolist(), strict=True)),
        "recoveries": int(recoveries.sum()),
        "recoveries_per_auv": dict(zip(names, recoveries.tolist(), strict=True)),
        "speed_corrections": int(corrections.sum()),
        "predicted_replans": int(predicted_replans.sum()),
        "weight_adaptations": int(adaptations.sum()),
        "channel_weights": dict(zip(names, [list(w) for w in channel_weights], strict=True)),
        "steps": int(step),
        "sim_time": float(T[-1]),
        "wall_time": time.perf_counter() - wall0,
        "departure_delays": dict(zip(names, delays.tolist(), strict=True)),
        "smoothing": {
            "jerk_ok": smooth.jerk_ok,
            "geometry_ok": smooth.geometry_ok,
            "separation_ok": smooth.separation_ok,
            "max_jerk": smooth.max_jerk.tolist(),
            "time_scale": smooth.time_scale.tolist(),
        },
    }
    return MissionResult(
        names=names,
        obstacle_names=tuple(dyn.names),
        global_paths=global_paths,
        executed_paths=executed_p,
        executed_times=executed_t,
        segmentation_points=[routes[m].points[routes[m].seg_idx] for m in range(M)],
        deviation_markers=markers,
        trace=trace,
        reached={n: bool(arrived[m]) for m, n in enumerate(names)},
        arrival_times=arrival,
        collisions=collisions,
        metrics=metrics,
        events=events,
    )


def _must_give_way(state: VehicleState, start, hazards: Hazards, safety: Safety, tol: float):
    """Whether an AUV waiting for its departure must leave its station: a predicted
    moving obstacle comes within d_safe + δ_min of it over the horizon, or it is still
    out of place after giving way (more than ``tol`` from its start, or moving)."""
    p = np.asarray(state.position, dtype=np.float64)
    if np.linalg.norm(p - start) > tol or state.speed > 0.0:
        return True
    if hazards.centres.shape[1] == 0:
        return False
    gap = np.linalg.norm(hazards.centres - p, axis=-1) - hazards.inflate  # (T_p, n)
    return bool(np.nanmin(gap) < safety.d_safe + safety.delta_min)


def _route_conflict(
    route: _Route, arc0: float, speed: float, forecast, within: float
) -> str | None:
    """The obstacle the rest of ``route``, flown from arc length ``arc0`` [m] at
    ``speed`` [m/s], is predicted to run into within ``within`` seconds — its centre
    closer than radius + σ, a collision course — or None."""
    tau = forecast.times[forecast.times <= within]
    arc = np.minimum(arc0 + speed * tau, route.length)
    pts = np.stack([np.interp(arc, route.arc, route.points[:, c]) for c in range(3)], -1)
    gap = forecast.gaps_each(pts, tau).min(axis=0)  # per obstacle
    j = int(np.argmin(gap)) if gap.size else -1
    if j < 0 or gap[j] >= 0.0:
        return None
    return forecast.name(j)


def _length(points: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def _least_separation(positions: np.ndarray) -> np.ndarray:
    """(T,) least distance between two AUVs at each step (an arrived AUV holds its goal)."""
    M = positions.shape[1]
    if M < 2:
        return np.full(positions.shape[0], np.inf)
    d = np.linalg.norm(positions[:, :, None] - positions[:, None], axis=-1)
    d[:, np.arange(M), np.arange(M)] = np.inf
    return d.min(axis=(1, 2))


def _clearance_trace(env, positions, obstacle_positions, radii) -> np.ndarray:
    """(T, M) least distance to solids, seabed and moving-obstacle surfaces [m]."""
    c = np.minimum(env.clearance(positions), env.altitude(positions))
    if radii.size:
        d = np.linalg.norm(positions[:, :, None] - obstacle_positions[:, None], axis=-1) - radii
        c = np.minimum(c, d.min(axis=-1))
    return c


#: Spacing of the deviation markers along an excursion from the global path [m].
DEVIATION_MARKER_SPACING = 10.0


def _deviation_markers(
    points, deviation, threshold: float, spacing: float = DEVIATION_MARKER_SPACING
):
    """The paper's red balls: where the executed path is farther than ``threshold`` from
    the global path — the first point of every excursion, then one every ``spacing`` m."""
    off = deviation > threshold
    if not off.any():
        return np.zeros((0, 3))
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    starts = off & ~np.concatenate([[False], off[:-1]])
    key = np.floor(arc / spacing)
    new_key = np.concatenate([[True], key[1:] != key[:-1]])
    return points[off & (starts | new_key)]
