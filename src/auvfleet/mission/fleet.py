"""The fleet simulation a caller can step: sense, decide, act, re-plan, one period at a time.

:class:`FleetSimulation` flies a global plan in simulated time (Sun & Lv 2025 §5,
Algorithm 1). Constructing it smooths the plan's paths together
(:mod:`auvfleet.mission.smoothing`) into the reference routes, with departure delays
where the timing needs adjusting, and puts segmentation points on them, the local goals
(:mod:`auvfleet.mission.route`). Each :meth:`~FleetSimulation.step` is one control period
Δt for the whole fleet:

1. **sense** — the active AUVs observe the moving obstacles in range, pooled by the fleet,
   and the obstacles are predicted over the DWA's horizon (:mod:`auvfleet.mission.tracking`);
2. **decide** — the AUVs choose their controls in priority order, more remaining route
   first (it keeps course), ties by fleet order, two swapping only when the one behind has
   ``PRIORITY_HYSTERESIS`` metres more route left, each with the improved DWA, seeing the
   fresh intents of those before it (to which it yields) and the previous intents of
   those after it; an AUV waiting for its departure keeps station unless it must give way;
3. **act** — all move in the true current, and the obstacles step on;
4. **follow and re-plan** — arrivals are noted, local goals advance, and an AUV that
   strays more than ``replan_deviation`` from its route, makes no progress along it for
   ``stuck_time``, or whose route is predicted to meet a moving obstacle, has the rest of
   its route re-planned (rolling, validated; :mod:`auvfleet.mission.replan_trigger`
   decides, :mod:`auvfleet.mission.replan` plans);
5. **record** — a row of the trace (:mod:`auvfleet.mission.trace`).

Between steps the per-AUV state (:class:`AUVState`) can be read: where each AUV is, what
it pursues, whether it has departed or arrived, how often it re-planned. At the end
:meth:`~FleetSimulation.result` hands the executed trajectories to the independent
validator, extended to the moving obstacles: its findings, not the planner's belief, are
the collisions.

Every random draw (obstacle motion, sensor noise, re-planning) comes from generators
spawned from the mission seed, so the same seed flies the same mission.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from auvfleet.mission.cooperation import Neighbour
from auvfleet.mission.dwa import DWAConfig, Hazards, Safety, dwa_step
from auvfleet.mission.metrics import MissionMetrics, collisions_found, deviation_markers
from auvfleet.mission.replan_trigger import ReplanTrigger
from auvfleet.mission.result import MissionResult
from auvfleet.mission.route import Route, initial_heading, polyline_distance, reference_route
from auvfleet.mission.smoothing import smooth_fleet
from auvfleet.mission.trace import TraceRecorder
from auvfleet.mission.tracking import ObstacleTracker
from auvfleet.mission.vehicle import VehicleLimits, VehicleState, advance
from auvfleet.planning.channel_injection import DEFAULT_WEIGHTS
from auvfleet.planning.plan import PlanResult, scenario_envelopes
from auvfleet.scenario.model import Scenario
from auvfleet.validation import ObstacleTracks, validate_trajectories

__all__ = ["AUVState", "FleetSimulation", "dwa_config"]

# Streams of the mission generator: obstacle motion, sensor noise, re-planning seeds.
_MOTION, _SENSING, _REPLAN = range(3)
# Steps between updates of the local obstacle density at each AUV (it changes slowly and
# costs a disc integral).
_DENSITY_EVERY = 8
# Two AUVs swap priority only when the one behind in the order has this much more route
# left [m]: with none, two AUVs with nearly equal routes left swapped every step, each
# yielding to the other in turn, and their speeds alternated 1.25 / 1.5 m/s.
PRIORITY_HYSTERESIS = 2.0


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


@dataclass
class AUVState:
    """One AUV of a stepped mission: where it is, what it pursues, what it has done.

    Attributes
    ----------
    name : str
    limits : VehicleLimits
    start, goal : ndarray, shape (3,)
        Where the mission starts and ends [m].
    vehicle : VehicleState
        Pose and motion: position [m], heading [rad], speed through the water [m/s], ….
    route : Route
        The reference being followed (the smoothed global path, or its last re-plan) and
        the local goal pursued on it.
    departure : float
        Departure time set by the smoothing [s]; before it the AUV keeps station.
    departed : bool
        Whether the mission time has reached ``departure``.
    reached : bool
        Whether it is within the goal tolerance of its goal (it then holds it).
    arrival_time : float or None
        When it reached its goal [s].
    intent : ndarray, shape (T_p, 3)
        The rollout it announced to its neighbours last [m].
    ground_velocity : ndarray, shape (3,)
        Velocity over ground during the last step [m/s].
    progress_arc : float
        Furthest arc length reached along ``route`` [m].
    last_progress_time, last_replan_time : float
        When ``progress_arc`` last grew by more than 0.5 m, when it last re-planned [s].
    replans : int
        Re-plans adopted.
    channel_weights : tuple of float
        The channel-score weights its next re-plan uses (adapted after each re-plan).
    handled_conflicts : set of str
        Obstacles whose predicted conflict with the route was already re-planned for.
    band : tuple of str
        The neighbours in its cooperative trigger band at the last decision.
    density_ratio : float
        Local obstacle density over ρ_max, refreshed every few steps (NaN before).
    d_safe_dynamic : float
        The dynamic safety distance v·t_resp + δ_min of its last decision [m].
    lookahead : float
        Within this distance of its local goal it pursues the next one [m].
    """

    name: str
    limits: VehicleLimits
    start: np.ndarray
    goal: np.ndarray
    vehicle: VehicleState
    route: Route
    departure: float
    intent: np.ndarray
    d_safe_dynamic: float
    lookahead: float
    departed: bool = False
    reached: bool = False
    arrival_time: float | None = None
    ground_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    progress_arc: float = 0.0
    last_progress_time: float = 0.0
    last_replan_time: float = -np.inf
    replans: int = 0
    channel_weights: tuple[float, ...] = DEFAULT_WEIGHTS
    handled_conflicts: set[str] = field(default_factory=set)
    band: tuple[str, ...] = ()
    density_ratio: float = np.nan

    @property
    def cooperating(self) -> bool:
        """A neighbour was in the cooperative trigger band at the last decision."""
        return bool(self.band)

    @property
    def position(self) -> np.ndarray:
        """(3,) position [m]."""
        return self.vehicle.position

    @property
    def heading(self) -> float:
        """Yaw ψ [rad]."""
        return self.vehicle.heading

    @property
    def speed(self) -> float:
        """Commanded speed through the water [m/s]."""
        return self.vehicle.speed

    @property
    def segment(self) -> int:
        """Index of the local goal pursued on ``route``."""
        return self.route.segment

    @property
    def remaining(self) -> float:
        """Route length still ahead of ``progress_arc`` [m]."""
        return self.route.length - self.progress_arc


class FleetSimulation:
    """A fleet mission flown one control period at a time.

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
    initial_headings : array_like, shape (M,), optional
        Yaw of each AUV at the start [rad]; by default along its reference path.

    Attributes
    ----------
    auvs : list of AUVState
        The fleet, in scenario order.
    t : float
        Mission time [s] (``steps`` · Δt).
    steps : int
        Control periods flown since :meth:`reset`.
    t_max : float
        When the mission stops if not every AUV has arrived [s].
    obstacles : ObstacleState
        The true state of the moving obstacles.
    metrics : MissionMetrics
    recorder : TraceRecorder
    on_decision : callable or None
        ``on_decision(simulation, m, state, hazards, decision)`` after each DWA decision
        of AUV ``m`` from ``state`` (its :class:`VehicleState` before the step), with the
        step's :class:`Hazards` and the :class:`Decision`: to watch the local planner
        (``benchmarks/recovery_replay.py``). It must not change them. None by default.

    Notes
    -----
    The constructor smooths the plan and calls :meth:`reset`; :meth:`step` until
    :attr:`done`, then :meth:`result`. :func:`auvfleet.mission.simulate.run_mission` is
    that loop.
    """

    def __init__(
        self,
        scenario: Scenario,
        env,
        plan: PlanResult,
        *,
        seed: int = 0,
        algorithm: str = "imopso",
        initial_headings=None,
    ):
        self.scenario = scenario
        self.env = env
        self.seed = seed
        self.algorithm = algorithm
        ms = scenario.mission
        self.dt = ms.dt
        self.config = dwa_config(scenario)
        s = scenario.safety
        self.safety = Safety(s.d_safe, s.delta_min, s.t_resp)
        self.names = tuple(a.name for a in scenario.auvs)
        self._limits = [VehicleLimits.from_auv(a, s.altitude_tolerance) for a in scenario.auvs]
        # Reference trajectories and their local goals.
        self.smoothing = smooth_fleet(
            env,
            [p.t for p in plan.paths],
            [p.points for p in plan.paths],
            jerk_limit=ms.jerk_limit,
            d_safe=self.safety.d_safe,
            eta=ms.separation_eta,
            max_delay=ms.max_departure_delay,
        )
        self._routes = [
            reference_route(env, self.smoothing.points[m], self.smoothing.t[m], scenario)
            for m in range(self.fleet_size)
        ]
        self.global_paths = [np.asarray(p.points, dtype=np.float64) for p in plan.paths]
        planned_end = max(float(r.t[-1]) for r in self._routes)
        self.t_max = ms.max_duration if ms.max_duration is not None else 3.0 * planned_end + 60.0
        if initial_headings is None:
            self._headings = [initial_heading(r.points) for r in self._routes]
        else:
            headings = np.asarray(initial_headings, dtype=np.float64).reshape(self.fleet_size)
            self._headings = [float(h) for h in headings]
        self.on_decision = None
        self.reset()

    @property
    def fleet_size(self) -> int:
        """M, the number of AUVs."""
        return len(self.names)

    @property
    def arrived(self) -> int:
        """How many AUVs have reached their goals."""
        return sum(a.reached for a in self.auvs)

    @property
    def done(self) -> bool:
        """Every AUV has arrived, or the mission time has reached :attr:`t_max`."""
        return all(a.reached for a in self.auvs) or self.t >= self.t_max - 1e-9

    def reset(self) -> None:
        """Start the mission over at t = 0: every AUV at its start, fresh generators from
        the seed, an empty trace; the first row (t = 0) is recorded."""
        self._wall0 = time.perf_counter()
        ms = self.scenario.mission
        streams = np.random.SeedSequence([self.seed, 5]).spawn(3)
        self._rng_motion = np.random.default_rng(streams[_MOTION])
        self._rng_sense = np.random.default_rng(streams[_SENSING])
        horizon = self.config.horizon
        self.auvs = []
        for m, a in enumerate(self.scenario.auvs):
            start = np.array(a.start, dtype=np.float64)
            limits = self._limits[m]
            self.auvs.append(
                AUVState(
                    name=a.name,
                    limits=limits,
                    start=start,
                    goal=np.array(a.goal, dtype=np.float64),
                    vehicle=VehicleState(position=start.copy(), heading=self._headings[m]),
                    route=replace(self._routes[m]),
                    departure=float(self.smoothing.delays[m]),
                    intent=np.repeat(start[None], horizon, axis=0),
                    d_safe_dynamic=self.safety.delta_min,
                    lookahead=max(2.0 * ms.goal_tolerance, limits.max_speed * horizon * self.dt),
                )
            )
        dyn = self.env.dynamic
        self.obstacles = dyn.initial_state()
        self._tracker = ObstacleTracker(
            dyn,
            self.dt,
            horizon,
            alpha=ms.prediction_blend,
            position_noise=ms.sensor_noise[0],
            velocity_noise=ms.sensor_noise[1],
            refit_every=ms.arima_refit,
        )
        self._ranges = np.array([lim.sensing_range for lim in self._limits])
        self.metrics = MissionMetrics(self.names, [len(r.seg_idx) for r in self._routes])
        self._replanning = ReplanTrigger(
            self.scenario,
            self.env,
            self._tracker,
            self.metrics,
            np.random.default_rng(streams[_REPLAN]),
            algorithm=self.algorithm,
            dt=self.dt,
        )
        self.recorder = TraceRecorder()
        self.t = 0.0
        self.steps = 0
        self._priority: list[int] = []
        self._depart()
        self._record()

    # --- one control period --------------------------------------------------------------
    def step(self) -> None:
        """Fly one control period Δt for the whole fleet (sense, decide, act, re-plan,
        record).

        Raises
        ------
        RuntimeError
            When the mission is :attr:`done`.
        """
        if self.done:
            raise RuntimeError("the mission is over: every AUV has arrived or t_max is reached")
        # Sense: the fleet pools what the AUVs under way see, and predicts it.
        positions = np.array([a.position for a in self.auvs])
        active = np.array([not a.reached for a in self.auvs])
        self._tracker.observe(
            self.obstacles, positions[active], self._ranges[active], self._rng_sense
        )
        dyn = self.env.dynamic
        hazards = (
            self._tracker.predict(self.obstacles) if len(dyn) else Hazards.none(self.config.horizon)
        )
        # Decide in priority order (more route ahead first), then act: all move at once.
        order = self._priority_order(active)
        controls, intents, holding = self._decide(order, positions, hazards)
        self._move(order, controls, holding)
        for auv, intent in zip(self.auvs, intents, strict=True):
            if intent is not None:
                auv.intent = intent
        if len(dyn):
            self.obstacles = dyn.step(self.obstacles, self.dt, self._rng_motion)
        self.steps += 1
        self.t = self.steps * self.dt
        # Follow the routes from where the AUVs got to, re-plan where needed, record.
        self._depart()
        self._follow_and_replan(order)
        self._record()

    def _priority_order(self, active: np.ndarray) -> list[int]:
        """The AUVs under way in priority order: more route left first, ties by fleet
        order — but two keep last step's order unless the one behind has more than
        :data:`PRIORITY_HYSTERESIS` metres more route left."""
        remaining = [a.remaining for a in self.auvs]
        if not self._priority:  # the first step: the plain order
            self._priority = sorted(range(self.fleet_size), key=lambda m: (-remaining[m], m))
        order = [m for m in self._priority if active[m]]
        swapped = True
        while swapped:  # bubble passes: M ≤ a few tens, and the order changes rarely
            swapped = False
            for i in range(len(order) - 1):
                a, b = order[i], order[i + 1]
                if remaining[b] > remaining[a] + PRIORITY_HYSTERESIS:
                    order[i], order[i + 1] = b, a
                    swapped = True
        self._priority = order + [m for m in self._priority if not active[m]]
        return order

    def _decide(self, order, positions: np.ndarray, hazards: Hazards):
        """Each AUV's control (v, ω, w) and announced rollout, in priority ``order``;
        which AUVs keep station waiting for their departure."""
        M = self.fleet_size
        cfg, safety = self.config, self.safety
        ms = self.scenario.mission
        intents: list[np.ndarray | None] = [None] * M
        controls = [np.zeros(3) for _ in range(M)]
        decided: set[int] = set()
        holding = np.zeros(M, dtype=bool)
        for m in order:
            auv = self.auvs[m]
            st = auv.vehicle
            waiting = not auv.departed
            if waiting and not _must_give_way(st, auv.start, hazards, safety, ms.goal_tolerance):
                # Waiting for its departure: station keeping at the start.
                intents[m] = np.repeat(st.position[None], cfg.horizon, axis=0)
                holding[m] = True
                decided.add(m)
                continue
            route = auv.route
            if self.steps % _DENSITY_EVERY == 0 or np.isnan(auv.density_ratio):
                density = float(self.env.density(st.position[None])[0])
                auv.density_ratio = density / self.scenario.density_max
            decision = dwa_step(
                self.env,
                self.t,
                st,
                auv.limits,
                auv.start if waiting else route.local_goal,  # a waiting AUV gives way
                hazards,
                self._neighbours(m, positions, decided, intents),
                cfg,
                safety,
                dt=self.dt,
                progress=auv.progress_arc / max(route.length, 1e-9),
                density_ratio=min(max(auv.density_ratio, 0.0), 1.0),
                beyond=None if waiting else route.next_goal,
                banded=auv.band,
            )
            if self.on_decision is not None:
                self.on_decision(self, m, st, hazards, decision)
            if decision.recovery:
                self.metrics.recoveries[m] += 1
                self.metrics.log(self.t, m, "recovery")
            if decision.speed_corrected:
                self.metrics.speed_corrections[m] += 1
                detail = f"p={decision.collision_probability:.2f}"
                self.metrics.log(self.t, m, "speed_correction", detail)
            if decision.cooperative and not auv.band:
                self.metrics.log(self.t, m, "cooperation")
            auv.band = decision.band
            controls[m] = decision.control
            intents[m] = decision.rollout
            auv.d_safe_dynamic = decision.d_safe_dynamic
            decided.add(m)
        return controls, intents, holding

    def _neighbours(self, m: int, positions, decided: set[int], intents) -> list[Neighbour]:
        """What AUV ``m``'s neighbours within d_com share: those that decided this step
        (or arrived) their fresh intent, to which ``m`` yields; the others their last one,
        shifted by a step."""
        dt = self.dt
        neighbours = []
        for j, other in enumerate(self.auvs):
            if j == m or np.linalg.norm(positions[j] - positions[m]) > self.scenario.safety.d_com:
                continue
            if j in decided or other.reached:
                intent = intents[j] if intents[j] is not None else other.intent
                holds = True
            else:
                prev = other.intent
                intent = np.vstack([prev[1:], prev[-1] + other.ground_velocity * dt])
                holds = False
            neighbours.append(
                Neighbour(
                    other.name,
                    positions[j],
                    other.ground_velocity,
                    intent,
                    holds,
                    parked=other.reached,
                )
            )
        return neighbours

    def _move(self, order, controls, holding: np.ndarray) -> None:
        """Every AUV under way holds its control for Δt in the true current; its energy is
        counted against the local goal it pursues."""
        dt = self.dt
        e = self.scenario.planner.energy
        for m in order:
            if holding[m]:
                continue
            auv = self.auvs[m]
            st = auv.vehicle
            c = self.env.current(st.position[None], self.t)[0]
            new = advance(st, controls[m], c, dt)
            v_new = (new.position - st.position) / dt
            acc = np.linalg.norm(v_new - auv.ground_velocity) / dt
            through = math.hypot(new.speed, new.vertical_speed)
            energy = (e.alpha * float(v_new @ v_new) + e.beta * acc**2 + e.gamma * through) * dt
            self.metrics.add_energy(m, auv.route.segment, energy)
            auv.ground_velocity = v_new
            auv.vehicle = new

    def _depart(self) -> None:
        for auv in self.auvs:
            auv.departed = self.t >= auv.departure

    def _follow_and_replan(self, order) -> None:
        """Arrivals, progress and local goals; then, for each AUV under way, the re-plan
        trigger (:class:`~auvfleet.mission.replan_trigger.ReplanTrigger`)."""
        ms = self.scenario.mission
        self._replanning.new_step(self.t, self.steps, self.obstacles)
        for m in order:
            auv = self.auvs[m]
            if np.linalg.norm(auv.position - auv.goal) <= ms.goal_tolerance:
                self._arrive(m)
                continue
            if not auv.departed:
                continue
            self._replanning.check(m, auv, self._follow(m))

    def _arrive(self, m: int) -> None:
        auv = self.auvs[m]
        st = auv.vehicle
        auv.reached = True
        auv.arrival_time = self.t
        auv.vehicle = VehicleState(st.position, st.heading)  # stops
        # It holds its goal from now on: that, not its last rollout, is what its
        # neighbours must keep clear of.
        auv.intent = np.repeat(st.position[None], self.config.horizon, axis=0)
        auv.ground_velocity = np.zeros(3)
        self.metrics.log(self.t, m, "arrived")

    def _follow(self, m: int) -> float:
        """Update AUV ``m``'s progress along its route and its local goal; its distance
        from the route [m]."""
        auv = self.auvs[m]
        route = auv.route
        dev, arc = polyline_distance(auv.position, route.points)
        dev, arc = float(dev[0]), float(arc[0])
        if arc > auv.progress_arc + 0.5:
            auv.progress_arc = arc
            auv.last_progress_time = self.t
        # Pursue the next local goal once the current one is within the horizon's reach
        # (so no rollout overshoots its goal and the vehicle does not slow down at every
        # segmentation point) or already passed along the path.
        while route.segment < len(route.seg_idx) - 1 and (
            np.linalg.norm(auv.position - route.local_goal) < auv.lookahead
            or auv.progress_arc >= route.arc[route.seg_idx[route.segment]]
        ):
            route.segment += 1
            self.metrics.log(self.t, m, "segment", str(route.segment))
        return dev

    def _record(self) -> None:
        self.recorder.record(
            self.t,
            np.array([a.position for a in self.auvs]),
            [a.heading for a in self.auvs],
            [a.speed for a in self.auvs],
            np.array([not a.reached for a in self.auvs]),
            self.obstacles.positions,
            np.array([a.d_safe_dynamic for a in self.auvs]),
            [a.segment for a in self.auvs],
        )

    # --- the outcome ---------------------------------------------------------------------
    def result(self) -> MissionResult:
        """The mission so far (the whole mission once :attr:`done`), judged: the executed
        trajectories checked by the independent validator against the terrain, the
        solids, each other and the moving obstacles' true tracks."""
        dyn = self.env.dynamic
        scenario = self.scenario
        trace = self.recorder.trace(self.env, dyn.radii)
        executed_t, executed_p = self.recorder.executed()
        report = validate_trajectories(
            self.env,
            list(zip(executed_t, executed_p, strict=True)),
            self.names,
            self.safety.d_safe,
            obstacles=(
                ObstacleTracks(trace.t, trace.obstacle_positions, dyn.radii, dyn.names)
                if len(dyn)
                else None
            ),
            envelopes=scenario_envelopes(scenario),
        )
        M = self.fleet_size
        deviation = [polyline_distance(executed_p[m], self.global_paths[m])[0] for m in range(M)]
        threshold = scenario.mission.deviation_marker
        markers = [deviation_markers(executed_p[m], deviation[m], threshold) for m in range(M)]
        metrics = self.metrics.summary(
            report,
            deviation,
            replans=[a.replans for a in self.auvs],
            channel_weights=[a.channel_weights for a in self.auvs],
            steps=self.steps,
            sim_time=float(trace.t[-1]),
            wall_time=time.perf_counter() - self._wall0,
            delays=self.smoothing.delays,
            smoothing=self.smoothing,
        )
        return MissionResult(
            names=self.names,
            obstacle_names=tuple(dyn.names),
            global_paths=self.global_paths,
            executed_paths=executed_p,
            executed_times=executed_t,
            segmentation_points=[a.route.points[a.route.seg_idx] for a in self.auvs],
            deviation_markers=markers,
            trace=trace,
            reached={a.name: bool(a.reached) for a in self.auvs},
            arrival_times={a.name: a.arrival_time for a in self.auvs},
            collisions=collisions_found(report),
            metrics=metrics,
            events=self.metrics.events,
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
