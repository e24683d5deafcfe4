"""When an AUV of a stepped mission re-plans the rest of its route, and whether it adopts it.

After each control period the fleet simulation (:mod:`auvfleet.mission.fleet`) hands
:class:`ReplanTrigger` every AUV under way, once its progress and local goal are
updated. An AUV re-plans (:func:`auvfleet.mission.replan.replan_remaining`) when it has
strayed more than ``replan_deviation`` from its route, has made no progress along it for
``stuck_time``, or — checked every few steps against the moving obstacles' forecast —
its remaining route is predicted to meet an obstacle it has not re-planned for yet; at
most ``max_replans`` times, and not within half a ``stuck_time`` of its last re-plan. The
new route is adopted when the validator accepts it and, unless the AUV is stuck, when
its detour is short; after each adopted re-plan the channel-score weights adapt
(§3.1.3, :func:`auvfleet.mission.replan.adapt_replan_weights`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from auvfleet.mission.metrics import MissionMetrics
from auvfleet.mission.replan import adapt_replan_weights, replan_remaining
from auvfleet.mission.route import path_length, reference_route, route_conflict
from auvfleet.mission.tracking import ObstacleTracker
from auvfleet.planning.moving import PredictedObstacles
from auvfleet.planning.plan import full_params
from auvfleet.scenario.model import Scenario

if TYPE_CHECKING:
    from auvfleet.mission.fleet import AUVState

__all__ = ["ReplanTrigger"]

# Steps between checks of each AUV's remaining route against the obstacles' forecast.
_CONFLICT_EVERY = 10
# Longest detour a re-plan for a predicted conflict or a deviation may add to the rest of
# the route (and the way back to it), in units of d_safe.
_DETOUR_LIMIT = 4.0


class ReplanTrigger:
    """The re-plan decisions of one mission, AUV by AUV, step by step.

    Parameters
    ----------
    scenario : Scenario
    env : Environment
    tracker : ObstacleTracker
        The fleet's tracker, whose forecast a predictive re-plan sees.
    metrics : MissionMetrics
        Where re-plans, their failures and the weight adaptations are counted and logged.
    rng : numpy.random.Generator
        The mission's re-planning stream: one seed is drawn per re-plan.
    algorithm : str
        Global planner used for re-planning.
    dt : float
        Control period [s].
    """

    def __init__(
        self,
        scenario: Scenario,
        env,
        tracker: ObstacleTracker,
        metrics: MissionMetrics,
        rng: np.random.Generator,
        *,
        algorithm: str,
        dt: float,
    ):
        self.scenario = scenario
        self.env = env
        self.algorithm = algorithm
        self._tracker = tracker
        self._metrics = metrics
        self._seeds = rng
        ms = scenario.mission
        # Re-planning with prediction (§3.1.3): the forecast over the re-plan's horizon, and
        # the channel-score weights each AUV's re-plans adapt.
        self._predictive = ms.replan_prediction and len(env.dynamic) > 0
        self._forecast_steps = max(1, round(ms.replan_horizon / dt))
        self._params = full_params(scenario, algorithm, {})
        self._adapts = self._params.get("seeding") == "channels" and "eta" in self._params
        self.new_step(0.0, 0, None)

    def new_step(self, t: float, steps: int, obstacles) -> None:
        """Start the decisions of the step that ends at ``t`` [s], the ``steps``-th, with
        the moving obstacles' true state ``obstacles`` (their forecast is made from it
        once, for the first AUV that needs it)."""
        self._t = t
        self._steps = steps
        self._obstacles = obstacles
        self._forecast: PredictedObstacles | None = None
        self._forecast_made = False

    def check(self, m: int, auv: AUVState, deviation: float) -> None:
        """Re-plan AUV ``m`` (``auv``, under way) if it strayed by ``deviation`` [m] from
        its route, got stuck or its route meets a predicted obstacle, and may re-plan."""
        ms = self.scenario.mission
        t = self._t
        stuck = t - auv.last_progress_time > ms.stuck_time
        strayed = deviation > ms.replan_deviation
        may_replan = (
            auv.replans < ms.max_replans and t - auv.last_replan_time >= 0.5 * ms.stuck_time
        )
        if not may_replan:
            return
        checks_route = self._steps % _CONFLICT_EVERY == 0
        if self._predictive and not self._forecast_made and (stuck or strayed or checks_route):
            self._forecast = self._tracker.forecast(
                self._obstacles,
                self._forecast_steps,
                margin=self.scenario.safety.delta_min,
                alpha=ms.prediction_blend,
            )
            self._forecast_made = True
        forecast = self._forecast
        conflict = None
        if forecast is not None and not (stuck or strayed) and checks_route:
            conflict = self._new_conflict(auv, forecast)
        if stuck or strayed or conflict:
            self._replan(m, auv, deviation, stuck, strayed, conflict, forecast)

    def _new_conflict(self, auv: AUVState, forecast: PredictedObstacles) -> str | None:
        """The obstacle the rest of the route is predicted to meet, once per obstacle
        until that conflict clears: the local planner handles what a re-plan could not."""
        ms = self.scenario.mission
        met = route_conflict(
            auv.route,
            auv.progress_arc,
            auv.limits.cruise_speed,
            forecast,
            0.5 * ms.replan_horizon,
        )
        if met is None:
            auv.handled_conflicts.clear()
            return None
        if met in auv.handled_conflicts:
            return None
        auv.handled_conflicts.add(met)
        return met

    def _replan(
        self,
        m: int,
        auv: AUVState,
        deviation: float,
        stuck: bool,
        strayed: bool,
        conflict,
        forecast,
    ) -> None:
        """Re-plan the rest of AUV ``m``'s route from where it is; adopt the new route
        when the validator accepts it (and, unless it is stuck, the detour is short)."""
        ms = self.scenario.mission
        metrics = self._metrics
        t = self._t
        auv.last_replan_time = t
        new_route = replan_remaining(
            self.scenario,
            self.env,
            m,
            auv.position,
            algorithm=self.algorithm,
            seed=int(self._seeds.integers(2**31)),
            particles=ms.replan_particles,
            iterations=ms.replan_iterations,
            forecast=forecast,
            weights=auv.channel_weights,
            route=auv.route.points[auv.route.arc >= auv.progress_arc],
        )
        why = (
            "stuck"
            if stuck
            else f"deviation {deviation:.1f} m"
            if strayed
            else f"predicted conflict with {conflict}"
        )
        if forecast is not None:
            why += f"; forecast of {int(np.isfinite(forecast.observed[:, 0]).sum())} obstacles"
        if not new_route.feasible:
            if new_route.predicted_conflicts:
                why += f"; {new_route.predicted_conflicts} predicted conflicts"
            metrics.log(t, m, "replan_failed", why)
            return
        longer = path_length(new_route.points) - (auv.remaining + deviation)
        if not stuck and longer > _DETOUR_LIMIT * self.scenario.safety.d_safe:
            # A way round an obstacle that is still ahead, or back from a deviation, is
            # worth a detour of a few d_safe, not a new route: the local planner yields to
            # the obstacle, or steers back onto the route, instead.
            why += f"; {longer:.0f} m longer, kept the route"
            metrics.log(t, m, "replan_failed", why)
            return
        auv.replans += 1
        metrics.predicted_replans[m] += forecast is not None
        auv.route = reference_route(self.env, new_route.points, t + new_route.t, self.scenario)
        metrics.add_route(m, len(auv.route.seg_idx))
        auv.progress_arc = 0.0
        auv.last_progress_time = t
        metrics.log(t, m, "replan", why)
        if self._adapts:
            # The weights for this AUV's next re-plan (§3.1.3).
            w = adapt_replan_weights(
                new_route.problem, auv.channel_weights, float(self._params["eta"])
            )
            auv.channel_weights = tuple(float(v) for v in w)
            metrics.weight_adaptations[m] += 1
            metrics.log(t, m, "weights", ", ".join(f"{v:.3f}" for v in auv.channel_weights))
