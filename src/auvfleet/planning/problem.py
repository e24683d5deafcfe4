"""The fleet path-planning problem: decode a swarm of knot vectors, score every plan.

A candidate plan is the flat vector of all AUVs' knots, length M·D·3, ordered
(AUV, knot, coordinate) and bounded by the domain box. ``evaluate`` takes a whole
population X of shape (P, M·D·3) — the layout pymoo uses, (n_pop, n_var) — and returns the
total fitness (P,), so every optimizer sees the same problem and the same numbers.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from auvfleet.environment.environment import Environment
from auvfleet.planning import _fused
from auvfleet.planning.channel_injection import DEFAULT_WEIGHTS, route_through_channels
from auvfleet.planning.channels import CriticalChannels, problem_channels
from auvfleet.planning.moving import PredictedObstacles
from auvfleet.planning.objectives import (
    FleetSettings,
    FleetTerms,
    fitness_parts,
    planning_box,
    topology_pairs,
    total_fitness,
)
from auvfleet.planning.resolution import AUTO, PathResolution, path_resolution
from auvfleet.planning.spline import control_points, spline_pieces
from auvfleet.planning.terrain_routes import TerrainRoutes, route_knots, terrain_routes
from auvfleet.scenario.model import AUV, Scenario

#: Share of the initial swarm seeded along terrain routes when an AUV's line is blocked.
ROUTED_SHARE = 0.25
#: Consecutive knots of one AUV that a smoothing trial moves (:meth:`smoothed_candidates`).
SMOOTHING_WINDOW = 3


@dataclass(frozen=True)
class PathModel:
    """Knots per AUV (D), samples per path (S), and the spline's fixed cubic pieces."""

    n_knots: int
    n_samples: int

    @property
    def pieces(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(coef, piece, local)`` of :func:`~auvfleet.planning.spline.spline_pieces`:
        what the kernels evaluate the paths and their derivatives at the samples from."""
        return spline_pieces(self.n_knots, self.n_samples)


class FleetPathProblem:
    """Global planning for all AUVs at once (Sun & Lv 2025 §5.2; docs/model.md).

    Parameters
    ----------
    env : Environment
    settings : FleetSettings
    n_knots : int
        D, intermediate knots per AUV.
    n_samples : int
        S, samples per path.
    names : sequence of str, optional
        AUV names, for reports.
    channel_weights : sequence of 3 float
        (w1, w2, w3) of the boundary injection's channel score (§3.1.3).
    moving : PredictedObstacles, optional
        Moving obstacles predicted over the plan's horizon (a re-plan during a mission):
        hard constraints at the samples' times, and discs of the channel search.
    """

    def __init__(
        self,
        env: Environment,
        settings: FleetSettings,
        n_knots: int = 10,
        n_samples: int = 200,
        names=None,
        knot_order: str = "progress",
        density_ratio: float = 0.0,
        seamounts=(),
        density_max: float | None = None,
        channel_weights=DEFAULT_WEIGHTS,
        moving: PredictedObstacles | None = None,
    ):
        self.env = env
        self.settings = settings
        self.model = PathModel(int(n_knots), int(n_samples))
        if knot_order not in ("progress", "index"):
            raise ValueError(f"knot_order: unknown order {knot_order!r}")
        self.knot_order = knot_order
        #: ρ_obs / ρ_max of the scene in [0, 1], read by density-aware optimizers (IMOPSO).
        self.density_ratio = float(np.clip(density_ratio, 0.0, 1.0))
        # What the channel search of boundary injection needs (the Environment does not
        # keep the seamounts it was built from).
        self.seamounts = tuple(seamounts)
        self.density_max = None if density_max is None else float(density_max)
        self.channel_weights = tuple(float(w) for w in channel_weights)
        #: Predicted moving obstacles (a re-plan's forecast), scored at the samples' times.
        self.moving = moving
        direction = settings.goals - settings.starts
        self._direction = direction / np.maximum(
            np.linalg.norm(direction, axis=1, keepdims=True), 1e-12
        )
        self.n_auvs = settings.n_auvs
        self.names = (
            tuple(names) if names is not None else tuple(f"auv-{i + 1}" for i in range(self.n_auvs))
        )
        self.n_var = self.n_auvs * self.model.n_knots * 3
        lo = np.tile(env.bounds[:, 0], self.n_auvs * self.model.n_knots)
        hi = np.tile(env.bounds[:, 1], self.n_auvs * self.model.n_knots)
        self.lower, self.upper = lo.astype(np.float64), hi.astype(np.float64)
        # What the fused kernels read, prepared once per environment.
        self._scene = env.kernel_arrays
        # The domain box less the clearance margin: a spline sampled at S points can bulge
        # past a face between two samples that are just inside it.
        self._box = planning_box(env.bounds, settings.clearance_margin)
        comm = np.zeros((self.n_auvs, self.n_auvs), dtype=np.uint8)
        for i, j in settings.pairs:
            comm[i, j] = comm[j, i] = 1
        self._comm = comm

    @cached_property
    def channels(self) -> CriticalChannels:
        """Critical channels of the scene (§3.1.3), computed once."""
        return problem_channels(self)

    @cached_property
    def terrain_routes(self) -> TerrainRoutes:
        """Terrain routes: round land and shoals for the AUVs whose straight line is
        blocked, over rising ground with a climbable depth profile (computed once)."""
        return terrain_routes(self.env, self.settings)

    @property
    def routed_share(self) -> float:
        """Least share of the swarm the boundary injection seeds when an AUV has a terrain
        route (0 when none has): the density ratio that sets N_boundary (§3.1.3) counts
        listed obstacles only, and left such AUVs two bound-vertex particles."""
        routed = any(r is not None for r in self.terrain_routes.routes)
        return ROUTED_SHARE if routed or self._moving_conflicts else 0.0

    @cached_property
    def _moving_conflicts(self) -> bool:
        """Whether a predicted moving obstacle meets an AUV's straight line."""
        if self.moving is None:
            return False
        s = self.settings
        return bool(self.moving.conflicts(s.starts, s.goals, s.speeds).shape[0])

    def boundary_candidates(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """(count, n_var) decision vectors routed through the critical channels (§3.1.3).

        An AUV with a terrain route (:mod:`~auvfleet.planning.terrain_routes`: its
        straight line crosses land or water too shallow for it, or rising ground) is
        seeded along it instead — in every particle, or in every other one where the
        channels route it too — its knots jittered by up to a quarter of a grid cell
        across and 2 m up or down, so that no two coincide.
        """
        injection = route_through_channels(
            self, count, rng, self.channel_weights, channels=self.channels
        )
        X = injection.X
        if count and self._moving_conflicts:
            # Half the particles pass the predicted conflicts on one side or the other.
            s = self.settings
            detour = self.moving.detour_knots(
                s.starts, s.goals, s.speeds, self.model.n_knots, count, rng
            )
            take = np.arange(count) % 2 == 1
            X = X.copy()
            X[take] = np.clip(detour[take].reshape(int(take.sum()), -1), self.lower, self.upper)
        routes = self.terrain_routes
        if count == 0 or all(r is None for r in routes.routes):
            return X
        D = self.model.n_knots
        knots = X.reshape(count, self.n_auvs, D, 3).copy()
        cell = min(float(routes.x[1] - routes.x[0]), float(routes.y[1] - routes.y[0]))
        z_top = float(self.env.bounds[2, 1])
        for m in range(self.n_auvs):
            base = route_knots(routes, self.settings, int(m), D, z_top)
            if base is None:
                continue
            # Half the particles keep the paper's channels where they route the AUV.
            take = ~injection.routed[:, m] | (np.arange(count) % 2 == 0)
            jitter = rng.uniform(-1.0, 1.0, (count, D, 3)) * np.array([0.25 * cell] * 2 + [2.0])
            knots[take, m] = base[None] + jitter[take]
        return np.clip(knots.reshape(count, -1), self.lower, self.upper)

    def smoothed_candidates(self, x: np.ndarray, count: int, rng: np.random.Generator):
        """(count, n_var) copies of the plan ``x`` (n_var,), each with a few knots of one
        AUV moved towards the midpoints of their neighbours along its path.

        IMOPSO's local search around gbest tries them (its Notes): a Gaussian step of all
        M·D·3 coordinates seldom shortens a path, this straightens it where it wiggles.
        Per candidate, drawn in this order: the AUV (uniform), the first of
        ``SMOOTHING_WINDOW`` consecutive knots (uniform; start and goal are their end
        neighbours) and the share of the way they move (uniform in [0, 1)). The knots are
        written in the order the path visits them, which decodes to the same path.
        """
        knots = self.knots(np.asarray(x, dtype=np.float64)[None])[0]  # (M, D, 3)
        s = self.settings
        D = self.model.n_knots
        width = min(SMOOTHING_WINDOW, D)
        out = np.empty((count, self.n_var))
        for c in range(count):
            m = int(rng.integers(self.n_auvs))
            first = int(rng.integers(D - width + 1))
            share = float(rng.random())
            line = np.vstack([s.starts[m], knots[m], s.goals[m]])
            moved = knots.copy()
            window = slice(first, first + width)
            middle = 0.5 * (line[first : first + width] + line[first + 2 : first + width + 2])
            moved[m, window] += share * (middle - knots[m, window])
            out[c] = moved.ravel()
        return np.clip(out, self.lower, self.upper)

    # --- decoding ----------------------------------------------------------------------
    def knots(self, X: np.ndarray) -> np.ndarray:
        """Decision vectors (P, n_var) → knots (P, M, D, 3), in the order the path visits them.

        With ``knot_order="progress"`` (default) each AUV's knots are taken in order of their
        projection on its start → goal direction, so any decision vector decodes to a path
        that makes progress knot by knot instead of looping back; with ``"index"`` they are
        taken as stored.
        """
        X = np.asarray(X, dtype=np.float64)
        knots = X.reshape(X.shape[0], self.n_auvs, self.model.n_knots, 3)
        if self.knot_order == "index":
            return knots
        progress = np.einsum("pmdk,mk->pmd", knots, self._direction)
        order = np.argsort(progress, axis=-1, kind="stable")
        return np.take_along_axis(knots, order[..., None], axis=2)

    def control_points(self, X: np.ndarray) -> np.ndarray:
        """Decision vectors (P, n_var) → control points (P, M, D + 2, 3)."""
        return control_points(self.knots(X), self.settings.starts, self.settings.goals)

    def paths(self, X: np.ndarray) -> np.ndarray:
        """Decision vectors (P, n_var) → sampled paths (P, M, S, 3): the spline of each.

        Computed by a compiled kernel; :func:`~auvfleet.planning.spline.sample_paths` is the
        same product in numpy (equal to round-off).
        """
        return self._sampled(np.ascontiguousarray(self.control_points(X)))

    def _sampled(self, ctrl: np.ndarray, scratch: bool = False) -> np.ndarray:
        """Control points (P, M, D + 2, 3) → the splines at the S samples (P, M, S, 3).

        With ``scratch`` the samples are written into this thread's scratch array of the
        problem, reused from one call to the next (so valid until the next such call).
        The samples of a population are tens of MB (400 × 20 × 200 × 3 doubles = 38 MB):
        a fresh array is fresh pages from the system at every evaluation, and the page
        faults of its first writes made the sampling slower on two threads than on one.
        """
        shape = (ctrl.shape[0], self.n_auvs, self.model.n_samples, 3)
        out = self._scratch_paths(shape) if scratch else np.empty(shape)
        _fused.sample_paths_kernel(ctrl, *self.model.pieces, out)
        return out

    def _scratch_paths(self, shape: tuple[int, ...]) -> np.ndarray:
        local = self.__dict__.get("_local")
        if local is None:  # first call, or the problem was unpickled
            local = self._local = threading.local()
        buf = getattr(local, "paths", None)
        if buf is None or buf.shape != shape:
            buf = local.paths = np.empty(shape)
        return buf

    def __getstate__(self) -> dict:
        # The per-thread scratch is not state (and a threading.local does not pickle).
        return {k: v for k, v in self.__dict__.items() if k != "_local"}

    # --- scoring -----------------------------------------------------------------------
    @property
    def checks_flyability(self) -> bool:
        """Whether the turning radius and climb limits are constraints of this problem."""
        s = self.settings
        return s.turn_radius is not None or s.climb_limit is not None

    def terms(
        self, X: np.ndarray, *, exact_clearance: bool = True
    ) -> tuple[FleetTerms, np.ndarray]:
        """Every objective term of the population, and the sample times (P, M, S) [s].

        With flyability checked, the turning radius and climb are measured on the
        spline's derivatives at the samples (as the validator measures them), not on the
        samples' polygon, which misses a tight turn between two of them.

        Without ``exact_clearance`` (the optimizers' evaluations) ``min_clearance`` is
        exact only up to the larger of δ_min and the clearance margin, and that bound
        beyond: no term of J needs a clearance farther than both, and the kernel then
        skips the exact distance to a solid it can bound from below instead. Every other
        term is the same either way, to the bit.
        """
        # The samples are scratch: neither the terms nor the times refer to them.
        ctrl = np.ascontiguousarray(self.control_points(X))
        paths = self._sampled(ctrl, scratch=True)
        return self.terms_of_paths(
            paths, ctrl if self.checks_flyability else None, exact_clearance=exact_clearance
        )

    def terms_of_paths(
        self, paths: np.ndarray, ctrl=None, *, exact_clearance: bool = True
    ) -> tuple[FleetTerms, np.ndarray]:
        """As :meth:`terms`, for already sampled paths (P, M, S, 3); ``ctrl`` are their
        control points (P, M, D + 2, 3), when known: the envelope is then measured on the
        spline's derivatives, else on the samples' polygon."""
        s = self.settings
        paths = np.ascontiguousarray(paths, dtype=np.float64)
        n_p, n_m, n_s, _ = paths.shape
        if ctrl is None:
            derivatives = (
                np.zeros((0, 0, 0, 3)),
                np.zeros((4, 0, 0)),
                np.zeros(0, np.int64),
                np.zeros(0),
            )
        else:
            derivatives = (
                np.ascontiguousarray(ctrl, dtype=np.float64),
                *self.model.pieces,
            )
        out = np.empty((n_p, n_m, 9))
        t_node = np.empty((n_p, n_m, n_s))
        _fused.fleet_path_terms(
            paths,
            s.speeds,
            s.altitude_min,
            s.altitude_max,
            s.delta_min,
            np.array([s.altitude_margin, s.clearance_margin, s.separation_margin]),
            s.altitude_floor,
            s.turn_floor,
            s.climb_ceiling,
            s.energy_alpha,
            s.energy_beta,
            s.energy_gamma,
            self._box,
            *self._scene,
            out,
            t_node,
            *derivatives,
            np.inf if exact_clearance else 0.0,
        )
        pair = np.empty((n_p, 5))
        if n_m > 1:
            _fused.fleet_pair_terms(
                paths,
                t_node,
                s.time_samples,
                s.d_safe,
                s.separation_margin,
                s.d_com,
                self._comm,
                s.starts,
                s.goals,
                s.straight_times,
                pair,
            )
        else:
            pair[:] = (0.0, 0.0, np.inf, 0.0, 0.0)
        if self.moving is not None:
            # Hard where a sample comes within radius + σ + margin of a predicted obstacle
            # at the time the AUV is there, a threat in the band beyond, as for solids.
            close, short, threat, least = self.moving.scores(paths, t_node)
            out[..., 5] += close
            out[..., 6] += short
            out[..., 3] += threat
            out[..., 7] = np.minimum(out[..., 7], least)
        arrival = out[..., 4]
        targets = s.arrival_targets[None, :]
        timeliness = np.where(np.isnan(targets), 0.0, np.abs(arrival - targets))
        terms = FleetTerms(
            length=out[..., 0],
            energy=out[..., 1],
            smoothness=out[..., 2],
            threat=out[..., 3],
            arrival_time=arrival,
            timeliness=timeliness,
            violations=out[..., 5],
            violation_depth=out[..., 6],
            min_clearance=out[..., 7],
            min_altitude=out[..., 8],
            separation=pair[:, 0],
            communication=pair[:, 1],
            min_separation=pair[:, 2],
            separation_violations=pair[:, 3],
            separation_shortfall=pair[:, 4],
        )
        return terms, t_node

    def evaluate_parts(self, X: np.ndarray) -> tuple[np.ndarray, ...]:
        """Fitness in parts (P,) each: ``evaluate(X, t) == Σ_k part_factors(t)[k] · part_k``.

        The weighted objectives, the terms whose weights the schedule varies, and last the
        penalised constraints at their initial weights (:func:`fitness_parts`); optimizers
        use the split to re-score remembered candidates as the weights and the dynamic
        penalty change.
        """
        terms, _ = self.terms(X, exact_clearance=False)
        return fitness_parts(terms, self.settings)

    def part_factors(self, progress: float) -> tuple[float, ...]:
        """The factors of :meth:`evaluate_parts` at optimiser progress ``progress`` in [0, 1]."""
        return self.settings.part_factors(progress)

    def penalty_factor(self, progress: float) -> float:
        """Growth of the dynamic penalty at optimiser progress ``progress`` in [0, 1]."""
        return self.settings.penalty_factor(progress)

    def evaluate(self, X: np.ndarray, progress: float = 1.0) -> np.ndarray:
        """Total fitness J (P,) of decision vectors X (P, n_var), minimised.

        ``progress`` in [0, 1] is the optimiser's fraction of its budget; it sets the
        dynamic penalty. Non-finite inputs give non-finite fitness (optimizers treat it as
        worst).
        """
        terms, _ = self.terms(X, exact_clearance=False)
        return total_fitness(terms, self.settings, progress)


def fleet_settings(
    scenario: Scenario,
    resolution: PathResolution | None = None,
    *,
    auvs: Sequence[AUV] | None = None,
    starts=None,
) -> FleetSettings:
    """The :class:`FleetSettings` of a scenario, at ``resolution`` (its ``samples`` and
    margins; needed where the scenario says ``"auto"``, see :func:`path_resolution`).

    ``auvs`` are the AUVs planned (default the scenario's fleet), from ``starts``
    (len(auvs), 3) [m] when given instead of their own starts.
    """
    auvs = scenario.auvs if auvs is None else list(auvs)
    p = scenario.planner
    if resolution is None:
        if AUTO in (p.samples, p.altitude_margin):
            raise ValueError("planner: 'auto' fields need the environment (path_resolution)")
        resolution = PathResolution(p.knots, p.samples, p.altitude_margin, p.clearance_margin)
    if starts is None:
        starts = [a.start for a in auvs]
    return FleetSettings(
        starts=np.array(starts, dtype=np.float64).reshape(len(auvs), 3),
        goals=np.array([a.goal for a in auvs], dtype=np.float64),
        speeds=np.array([a.speed for a in auvs], dtype=np.float64),
        altitude_min=np.array([a.altitude[0] for a in auvs], dtype=np.float64),
        altitude_max=np.array([a.altitude[1] for a in auvs], dtype=np.float64),
        arrival_targets=np.array(
            [np.nan if a.arrival_time is None else a.arrival_time for a in auvs]
        ),
        d_safe=scenario.safety.d_safe,
        delta_min=scenario.safety.delta_min,
        d_com=scenario.safety.d_com,
        pairs=topology_pairs(len(auvs), p.topology),
        w_length=p.weights.length,
        w_energy=p.weights.energy,
        w_smoothness=p.weights.smoothness,
        w_threat=p.weights.threat,
        w_separation=p.weights.separation,
        energy_alpha=p.energy.alpha,
        energy_beta=p.energy.beta,
        energy_gamma=p.energy.gamma,
        mu_soft=p.penalty.soft,
        mu_violation=p.penalty.violation,
        weight_schedule=p.weights.schedule,
        weight_amplitude=p.weights.amplitude,
        time_samples=resolution.samples,
        altitude_margin=resolution.altitude_margin,
        clearance_margin=resolution.clearance_margin,
        separation_margin=p.separation_margin,
        altitude_tolerance=scenario.safety.altitude_tolerance,
        **(_flyability(auvs) if p.enforce_flyability else {}),
    )


def _flyability(auvs) -> dict[str, np.ndarray]:
    """The turning radius and climb limits at cruise speed, per AUV."""
    return {
        "turn_radius": np.array([a.turn_radius for a in auvs], dtype=np.float64),
        "climb_limit": np.array([a.climb_limit for a in auvs], dtype=np.float64),
    }


def problem_from_scenario(
    scenario: Scenario,
    env: Environment,
    *,
    moving: PredictedObstacles | None = None,
    channel_weights=DEFAULT_WEIGHTS,
) -> FleetPathProblem:
    """The planning problem of ``scenario`` in its environment ``env`` (with predicted
    moving obstacles and channel-score weights, see :class:`FleetPathProblem`)."""
    return problem_for_auvs(
        scenario, env, range(len(scenario.auvs)), moving=moving, channel_weights=channel_weights
    )


def problem_for_auvs(
    scenario: Scenario,
    env: Environment,
    auvs: Sequence[int],
    *,
    starts=None,
    moving: PredictedObstacles | None = None,
    channel_weights=DEFAULT_WEIGHTS,
) -> FleetPathProblem:
    """The planning problem of some of ``scenario``'s AUVs in ``env``, under its settings.

    Parameters
    ----------
    scenario : Scenario
        Supplies the planner, safety and scene settings and the AUVs.
    env : Environment
    auvs : sequence of int
        Indices into ``scenario.auvs`` of the AUVs planned, in the problem's order.
    starts : array_like, shape (len(auvs), 3), optional
        Where each is planned from [m] (a re-plan from where an AUV is); by default its
        start. The resolution follows these routes (:func:`path_resolution`).
    moving, channel_weights
        Predicted moving obstacles and channel-score weights, see
        :class:`FleetPathProblem`.
    """
    chosen = [scenario.auvs[int(i)] for i in auvs]
    if starts is None:
        starts = [a.start for a in chosen]
    starts = np.asarray(starts, dtype=np.float64).reshape(len(chosen), 3)
    goals = np.array([a.goal for a in chosen], dtype=np.float64)
    resolution = path_resolution(scenario, env, starts=starts, goals=goals)
    return FleetPathProblem(
        env,
        fleet_settings(scenario, resolution, auvs=chosen, starts=starts),
        n_knots=resolution.knots,
        n_samples=resolution.samples,
        names=[a.name for a in chosen],
        knot_order=scenario.planner.knot_order,
        density_ratio=env.global_density / scenario.density_max,
        seamounts=scenario.seamounts,
        density_max=scenario.density_max,
        channel_weights=channel_weights,
        moving=moving,
    )
