"""The scenario as validated data: the structure of a scenario file.

Every section of a scenario file is a pydantic model here. The models check what can be
checked field by field (types, finiteness, signs, lengths, unknown keys); the checks across
fields live in :mod:`auvfleet.scenario.checks`, and those that need the built scene (a
start inside a solid, below the seabed, ...) in :mod:`auvfleet.environment.scene_checks`.
All lengths are metres, times seconds, speeds m/s, angles radians, in the ENU frame with
z up (docs/model.md).

Scalars are *strict*: ``"1.5"`` or ``true`` is not accepted where a number is expected,
because a silently coerced value is a silently wrong scenario.
"""

from __future__ import annotations

import itertools
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, Strict, model_validator

Float = Annotated[float, Strict()]
Int = Annotated[int, Strict()]
Str = Annotated[str, Strict()]
Bool = Annotated[bool, Strict()]
PositiveFloat = Annotated[float, Strict(), Field(gt=0)]
NonNegativeFloat = Annotated[float, Strict(), Field(ge=0)]
PositiveInt = Annotated[int, Strict(), Field(gt=0)]
Vec2 = Annotated[tuple[Float, Float], Strict(False)]
Vec3 = Annotated[tuple[Float, Float, Float], Strict(False)]
PositiveVec2 = Annotated[tuple[PositiveFloat, PositiveFloat], Strict(False)]
NonNegativeVec3 = Annotated[
    tuple[NonNegativeFloat, NonNegativeFloat, NonNegativeFloat], Strict(False)
]
Name = Annotated[str, Strict(), Field(min_length=1)]
Scalar = Float | Int | Bool | Str


class _Section(BaseModel):
    """Base of every section: unknown keys and NaN/inf are errors, models are frozen."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


def _check_range(value: tuple[float, float], what: str) -> None:
    if not value[0] < value[1]:
        raise ValueError(f"{what} must be [min, max] with min < max (got {list(value)})")


class Domain(_Section):
    """The box [x_min, x_max] × [y_min, y_max] × [z_min, z_max] [m]; z_max is the surface."""

    x: Vec2
    y: Vec2
    z: Vec2

    @model_validator(mode="after")
    def _ranges(self) -> Domain:
        errors = []
        for axis in ("x", "y", "z"):
            if not getattr(self, axis)[0] < getattr(self, axis)[1]:
                errors.append(f"{axis} must be [min, max] with min < max")
        if errors:
            raise ValueError("; ".join(errors))
        return self


class ProceduralTerrain(_Section):
    """Parameters of the procedural base terrain and roughness (Sun & Lv 2025 §2.1)."""

    amplitude: Float = 2.0
    """Vertical scale A of the base wave [m]."""
    scale: PositiveFloat = 10.0
    """Horizontal scale s [m]: x' = x / s."""
    offset: Float = 8.0
    """Offset h0 [m]."""
    noise_std: NonNegativeFloat = 1.0
    """Standard deviation σ_b of the smoothed base noise [m]."""
    noise_length: PositiveFloat = 4.0
    """Correlation length ℓ_b of the base noise (Gaussian kernel sigma) [m]."""
    roughness_std: NonNegativeFloat = 0.5
    """Standard deviation of the small roughness of H_total (§2.1) [m]."""


class Terrain(_Section):
    """The seabed height map: a regular grid filled procedurally or from a file."""

    resolution: PositiveFloat = 1.0
    """Grid spacing [m] in x and y."""
    procedural: ProceduralTerrain | None = None
    file: Str | None = None
    """A height grid: ``.npy`` or ``.csv`` of shape (ny, nx) matching the domain and
    resolution, heights z [m] positive up; or, for a geo scenario, a bathymetry file —
    NetCDF (``.nc``: GEBCO's ``elevation(lat, lon)`` or any 2-D variable) or GeoTIFF
    (``.tif``) — resampled onto the terrain grid, elevation e [m] mapping to
    z = domain.z[1] + e. Relative paths are relative to the scenario."""
    variable: Name | None = None
    """The NetCDF variable holding the elevation or depth; auto-detected when omitted."""
    positive: Literal["up", "down"] | None = None
    """Sign convention of the file's values: ``"up"`` elevation, ``"down"`` depth; by
    default the variable's CF ``positive`` attribute, else up."""

    @model_validator(mode="after")
    def _one_source(self) -> Terrain:
        if (self.procedural is None) == (self.file is None):
            raise ValueError("give exactly one of [terrain.procedural] or terrain.file")
        return self


class Seamount(_Section):
    """A Gaussian seamount (§2.1)."""

    center: Vec2
    height: PositiveFloat
    sigma: PositiveVec2


class Cylinder(_Section):
    """A vertical solid cylinder from the seabed up to ``height`` (sonar threat zone)."""

    name: Name
    center: Vec2
    radius: PositiveFloat
    height: PositiveFloat
    """Height of the top, z [m]."""


class Cuboid(_Section):
    """An axis-aligned solid box from the seabed up to ``height`` (reef / structure)."""

    name: Name
    corner: Vec2
    """Lower-left corner (x, y) [m]."""
    size: PositiveVec2
    """Lengths (L_x, L_y) [m]."""
    height: PositiveFloat


class DynamicObstacleSpec(_Section):
    """One moving sphere: where it starts and the waypoints it cycles through."""

    name: Name
    start: Vec3
    velocity: Vec3 = (0.0, 0.0, 0.0)
    waypoints: Annotated[list[Vec3], Field(min_length=1)]
    radius: PositiveFloat | None = None
    """Overrides ``dynamic.radius`` for this obstacle [m]."""


class DynamicObstacles(_Section):
    """The Newtonian model of §2.2.2, shared by all moving obstacles."""

    radius: PositiveFloat = 4.0
    """R_obs [m]."""
    tendency_gain: NonNegativeFloat = 0.3
    """κ [m/s²]: acceleration towards the current waypoint."""
    damping: NonNegativeFloat = 0.2
    """γ: linear [1/s] or quadratic [1/m] damping coefficient."""
    damping_model: Literal["linear", "quadratic"] = "linear"
    accel_noise_var: NonNegativeVec3 = (0.2, 0.2, 0.1)
    """Diagonal covariance of the acceleration noise ξ_a [m²/s⁴]."""
    velocity_noise: NonNegativeFloat = 0.02
    """σ_v: standard deviation of the per-step velocity noise [m/s]."""
    position_noise: NonNegativeFloat = 0.01
    """σ_p: standard deviation of the per-step position noise [m]."""
    terrain_margin: NonNegativeFloat = 2.0
    """Δh_safe: the least height above the base terrain [m]."""
    obstacles: list[DynamicObstacleSpec] = []


class Geo(_Section):
    """Geo-referencing: the WGS84 position of the domain's corner (x = 0, y = 0)."""

    origin: Vec2
    """[latitude, longitude] [degrees]; longitude in −180–180 or 0–360."""

    @model_validator(mode="after")
    def _in_range(self) -> Geo:
        lat, lon = self.origin
        if not -90.0 < lat < 90.0:
            raise ValueError(f"origin latitude must be in (-90, 90) degrees (got {lat:g})")
        if not -180.0 <= lon <= 360.0:
            raise ValueError(f"origin longitude must be in [-180, 360] degrees (got {lon:g})")
        return self


class CurrentLayer(_Section):
    z: Float
    """Height of the layer [m]."""
    background: Vec2
    """Uniform background current (u, v) [m/s]."""


class VortexSpec(_Section):
    center: Vec2
    circulation: Float
    """Γ [m²/s]; positive is counter-clockwise."""
    core_radius: PositiveFloat
    layers: list[Annotated[int, Strict(), Field(ge=0)]] | None = None
    """Indices of the layers the vortex lives in; all layers when omitted."""


class Current(_Section):
    """The layered current model of the paper's §2.3, or a current read from a file.

    ``mode = "file"`` reads ``file`` (NetCDF: the CMEMS ``uo``/``vo``, HYCOM
    ``water_u``/``water_v`` or surface ``ugos``/``vgos`` layouts; needs ``[geo]``): its
    depth levels become the layers, its times the snapshots; ``layers``, ``vortices`` and
    the solver's settings are not used then."""

    mode: Literal["navier-stokes", "frozen", "file"] = "navier-stokes"
    file: Str | None = None
    """The current file of ``mode = "file"``; relative to the scenario."""
    u: Name | None = None
    """Name of the eastward velocity variable; auto-detected when omitted."""
    v: Name | None = None
    """Name of the northward velocity variable; auto-detected when omitted."""
    start_time: Str | None = None
    """ISO 8601 time of the file at which the mission's t = 0 falls; the file's first
    time by default."""
    viscosity: PositiveFloat = 0.5
    """Eddy viscosity ν [m²/s]."""
    duration: PositiveFloat = 400.0
    """Simulated time covered by the solve [s]; the field is held after it."""
    snapshot_dt: PositiveFloat = 5.0
    """Spacing of the stored snapshots [s]."""
    grid: Annotated[int, Strict(), Field(ge=16)] = 128
    """Solver grid points per side of the periodic square."""
    margin: NonNegativeFloat = 60.0
    """Margin of the periodic square around the domain [m]."""
    cfl: Annotated[float, Strict(), Field(gt=0, le=1)] = 0.5
    layers: list[CurrentLayer] = []
    vortices: list[VortexSpec] = []

    @model_validator(mode="after")
    def _layers_sorted(self) -> Current:
        if self.mode == "file":
            if self.file is None:
                raise ValueError('mode = "file" needs file = "..."')
            return self
        if self.file is not None:
            raise ValueError(f'file is read only with mode = "file" (mode is {self.mode!r})')
        if not self.layers:
            raise ValueError(f"mode {self.mode!r} needs at least one [[current.layers]]")
        zs = [layer.z for layer in self.layers]
        if any(b <= a for a, b in itertools.pairwise(zs)):
            raise ValueError("layers must be listed with strictly increasing z")
        return self


class Safety(_Section):
    d_safe: PositiveFloat = 5.0
    """Least separation between two AUVs [m]."""
    delta_min: PositiveFloat = 3.0
    """Width of the threat band around solids [m]."""
    d_com: PositiveFloat = 50.0
    """Communication range [m]."""
    t_resp: PositiveFloat = 0.5
    """Reserved response time [s]."""
    altitude_tolerance: NonNegativeFloat = 0.5
    """How far below its altitude band's lower edge (``auvs[].altitude[0]``) an AUV may
    come before a plan or a mission is infeasible [m]."""


class AUV(_Section):
    name: Name
    start: Vec3 | None = None
    """Start (x, y, z) [m]; or give ``start_geo``."""
    goal: Vec3 | None = None
    """Goal (x, y, z) [m]; or give ``goal_geo``."""
    start_geo: Vec3 | None = None
    """Start as [latitude, longitude, depth] (degrees, degrees, metres below the surface,
    positive down) in a geo scenario; resolved into ``start``."""
    goal_geo: Vec3 | None = None
    """Goal as [latitude, longitude, depth], like ``start_geo``."""
    speed: PositiveFloat = 1.5
    """Cruise speed V through the water [m/s]."""
    max_speed: PositiveFloat = 2.0
    max_accel: PositiveFloat = 0.5
    """[m/s²]."""
    max_yaw_rate: PositiveFloat = 0.5
    """[rad/s]."""
    max_yaw_accel: PositiveFloat = 0.5
    """[rad/s²]."""
    max_vertical_speed: PositiveFloat = 0.5
    max_vertical_accel: PositiveFloat = 0.25
    sensing_range: PositiveFloat = 30.0
    altitude: Annotated[tuple[NonNegativeFloat, PositiveFloat], Strict(False)] = (3.0, 40.0)
    """Altitude band [Δh_min, Δh_max] above the seabed [m]."""
    arrival_time: PositiveFloat | None = None
    """Required arrival time t̂ [s] (timeliness objective), if any."""

    @model_validator(mode="after")
    def _limits(self) -> AUV:
        problems = []
        for what in ("start", "goal"):
            local, geo = getattr(self, what), getattr(self, f"{what}_geo")
            if local is None and geo is None:
                problems.append(
                    f"{what}: missing required field (give {what} = [x, y, z] "
                    f"or {what}_geo = [lat, lon, depth])"
                )
        if self.speed > self.max_speed:
            problems.append(f"speed {self.speed} exceeds max_speed {self.max_speed}")
        if not self.altitude[0] < self.altitude[1]:
            problems.append("altitude must be [min, max] with min < max")
        if problems:
            raise ValueError("\n".join(problems))
        return self

    # --- the vehicle's envelope at cruise speed (issue 12): one definition for the
    # planner, the DWA and the validator.

    @property
    def turn_radius(self) -> float:
        """Tightest turn at cruise speed, ``speed / max_yaw_rate`` [m]."""
        return self.speed / self.max_yaw_rate

    @property
    def climb_limit(self) -> float:
        """Steepest climb |dz/ds| at cruise speed, ``max_vertical_speed / speed``."""
        return self.max_vertical_speed / self.speed

    def altitude_floor(self, tolerance: float) -> float:
        """Least altitude inside the envelope: the band's lower edge less ``tolerance``,
        never below the seabed [m]."""
        return max(self.altitude[0] - tolerance, 0.0)


#: The schedules of J's weights over the optimiser's progress (see :class:`Weights`).
WeightSchedule = Literal["fixed", "safety-first"]


class Weights(_Section):
    """Weights of the total fitness J (§5.2; docs/model.md); the paper's weighting by default."""

    length: NonNegativeFloat = 1.0
    energy: NonNegativeFloat = 1.0
    smoothness: NonNegativeFloat = 1.0
    threat: NonNegativeFloat = 100.0
    separation: NonNegativeFloat = 1.0
    schedule: WeightSchedule = "fixed"
    """The time-varying weights w_i(t) of §5.2 over the optimiser's progress t/T:
    ``"safety-first"`` multiplies the threat and separation weights by
    s = 1 + amplitude·(1 − t/T) and the energy weight by 1/s, so that the search starts
    on safety and ends — and every reported J is scored — at the weights above;
    ``"fixed"`` keeps them throughout (see docs/decisions.md)."""
    amplitude: Annotated[float, Strict(), Field(ge=0, le=100)] = 1.0
    """A of the ``"safety-first"`` schedule: the safety weights start (1 + A)-fold, the
    energy weight at 1/(1 + A)."""


class EnergyModel(_Section):
    """Coefficients of the energy objective E = Σ (α‖v‖² + β‖a‖² + γ‖v − c‖)·Δt (f3 of §5.2)."""

    alpha: NonNegativeFloat = 0.02
    """α, on the squared ground speed [J·s/m² per unit mass-like scale]."""
    beta: NonNegativeFloat = 1.0
    """β, on the squared acceleration."""
    gamma: NonNegativeFloat = 0.1
    """γ, on the speed through the water."""


class Penalty(_Section):
    """The dynamic penalty (§5.2; docs/model.md): μ(t) = μ0·(1 + 9·t/T) on the soft constraints
    (communication, timeliness) and μ_V(t) = μ_V0·(1 + 9·t/T) on hard violations."""

    soft: NonNegativeFloat = 1.0
    """μ0."""
    violation: NonNegativeFloat = 100.0
    """μ_V0, per violating sample and per metre of penetration."""


class Planner(_Section):
    """The global planner's problem size and budget (Table 1; docs/model.md)."""

    algorithm: Name = "imopso"
    particles: PositiveInt = 100
    iterations: PositiveInt = 100
    knots: PositiveInt = 10
    samples: Annotated[int, Strict(), Field(ge=4)] | Literal["auto"] = 200
    """S, points per path (and of the pair terms' time grid); ``"auto"``: from the route's
    length and the terrain's cell (:mod:`auvfleet.planning.resolution`)."""
    topology: Literal["all", "chain"] = "all"
    knot_order: Literal["progress", "index"] = "progress"
    """How a particle's knots are strung into a path: ``"progress"`` visits them in order
    of their progress along the start → goal line (no loops; see docs/decisions.md),
    ``"index"`` in the order they are stored (the paper's literal reading)."""
    altitude_margin: NonNegativeFloat | Literal["auto"] = 1.0
    """Samples closer than this to the seabed count as violations [m] (see below);
    ``"auto"``: from the terrain's slope and the samples' spacing."""
    clearance_margin: NonNegativeFloat = 0.5
    """Samples closer than this to a solid or to a face of the domain count as violations [m]."""
    separation_margin: NonNegativeFloat = 0.5
    """AUVs closer than d_safe + this on the time grid count as violations [m].

    The three margins are the planner's: its S samples per path and its time grid are
    coarser than the validator's ≤ 0.5 m check, and a constraint met at every sample can
    still be broken between two of them (seabed roughness, a brief close approach)."""
    enforce_flyability: Bool = True
    """Keep every path within what its AUV can fly at cruise speed — turning radius
    ``speed / max_yaw_rate``, climb ``max_vertical_speed / speed`` — as hard constraints of
    the planner, and count the validator's unflyable stretches (``turn_too_tight``,
    ``climb_too_steep``) as violations. ``plan.json``'s ``flyable`` reports both measures
    either way; ``false`` plans as the paper does, without them (see docs/decisions.md)."""
    weights: Weights = Weights()
    energy: EnergyModel = EnergyModel()
    penalty: Penalty = Penalty()


class DWA(_Section):
    """The local planner's settings (§4, Table 1)."""

    samples: PositiveInt = 50
    horizon: PositiveInt = 10
    """T_p: rollout steps."""
    vertical_levels: PositiveInt = 3
    yaw_resolution: PositiveFloat = 0.1
    """Δω_base [rad/s]."""
    weight_rates: Annotated[list[Float], Field(min_length=4, max_length=4)] = [
        0.5,
        1.0,
        0.3,
        0.7,
    ]
    """λ of the softmax weights for goal, obstacle, smoothness and energy."""
    progress_scale: PositiveFloat = 1.0
    """t̃ = mission progress × this scale in w_j(t̃) = softmax(−λ t̃) (§4.2)."""


class Mission(_Section):
    dt: PositiveFloat = 0.5
    """Execution step Δt [s]."""
    jerk_limit: PositiveFloat = 2.0
    """J_max [m/s³]."""
    prediction_blend: Annotated[float, Strict(), Field(ge=0, le=1)] = 0.7
    """α of the prediction–correction blend."""
    max_duration: PositiveFloat | None = None
    """Simulated time after which the mission stops [s]; None: 3 × the latest planned
    arrival + 60 s."""
    goal_tolerance: PositiveFloat = 2.0
    """An AUV within this distance of its goal has arrived [m]."""
    segment_spacing: PositiveFloat = 15.0
    """Base spacing of the segmentation points along a global path [m]."""
    segment_alpha: NonNegativeFloat = 0.5
    """α of λ_k = 1 − ‖c‖/c_max + α·ρ_obs/ρ_max."""
    replan_deviation: PositiveFloat = 12.0
    """Distance from the path in force beyond which the remainder is re-planned [m]."""
    stuck_time: PositiveFloat = 20.0
    """Re-plan when an AUV has made no progress along its path for this long [s]."""
    replan_particles: PositiveInt = 40
    replan_iterations: PositiveInt = 40
    max_replans: Annotated[int, Strict(), Field(ge=0)] = 10
    """Re-plans allowed per AUV and mission."""
    replan_horizon: PositiveFloat = 30.0
    """Horizon of the moving obstacles' forecast a re-plan is given [s]."""
    replan_prediction: Annotated[bool, Strict()] = True
    """Re-plans see the moving obstacles' forecast, and an AUV whose remaining route is
    predicted to meet one within the horizon re-plans; off: re-plans see the static scene
    and only deviation or lack of progress trigger them."""
    sensor_noise: Annotated[tuple[NonNegativeFloat, NonNegativeFloat], Strict(False)] = (
        0.1,
        0.05,
    )
    """Standard deviations of observed obstacle position [m] and velocity [m/s]."""
    arima_refit: PositiveInt = 60
    """Steps between ARIMA refits of an obstacle's velocity series."""
    separation_eta: NonNegativeFloat = 0.5
    """η of the smoothing check ‖Q_i − Q_j‖ ≥ d_safe + η·‖v_rel‖ [s]."""
    max_departure_delay: NonNegativeFloat = 60.0
    """Latest departure the smoothing may give an AUV to keep its separation [s]."""
    deviation_marker: PositiveFloat = 3.0
    """Executed points farther than this from the global path are marked [m]."""


class Scenario(_Section):
    """A whole scenario: environment, fleet and algorithm settings."""

    name: Name
    description: Str = ""
    seed: Annotated[int, Strict(), Field(ge=0)] = 0
    """Seeds every random draw of the environment (terrain noise, obstacle noise)."""
    density_radius: PositiveFloat = 10.0
    """r_ρ of the local obstacle density (docs/model.md) [m]."""
    density_max: Annotated[float, Strict(), Field(gt=0, le=1)] = 0.5
    """ρ_max of the density ratio ρ_obs/ρ_max (docs/model.md)."""
    domain: Domain
    geo: Geo | None = None
    terrain: Terrain
    seamounts: list[Seamount] = []
    cylinders: list[Cylinder] = []
    cuboids: list[Cuboid] = []
    dynamic: DynamicObstacles = DynamicObstacles()
    current: Current
    safety: Safety = Safety()
    auvs: Annotated[list[AUV], Field(min_length=1)]
    planner: Planner = Planner()
    algorithms: dict[str, dict[str, Scalar]] = {}
    """Per-algorithm parameters, e.g. ``[algorithms.imopso]``; their types and ranges:
    :data:`auvfleet.scenario.optimizer_params.OPTIMIZER_PARAMS`."""
    dwa: DWA = DWA()
    mission: Mission = Mission()

    @model_validator(mode="after")
    def _resolve_geo(self) -> Scenario:
        """Geo-referenced points into local metres; geo-only inputs need ``[geo]``."""
        problems = []
        geo_inputs = [
            f"auvs[{i}].{what}_geo"
            for i, a in enumerate(self.auvs)
            for what in ("start", "goal")
            if getattr(a, f"{what}_geo") is not None
        ]
        if self.geo is None:
            problems += [
                f"{path}: needs a [geo] section with origin = [lat, lon]" for path in geo_inputs
            ]
            if self.current.mode == "file":
                problems.append(
                    'current.mode: "file" needs a [geo] section with origin = [lat, lon]'
                )
            if self.terrain.file is not None and _is_geo_file(self.terrain.file):
                problems.append(
                    "terrain.file: a NetCDF or GeoTIFF bathymetry needs a [geo] section "
                    "with origin = [lat, lon]"
                )
        problems += _size_problems(self)
        for i, a in enumerate(self.auvs):
            for what in ("start", "goal"):
                if getattr(a, what) is not None and getattr(a, f"{what}_geo") is not None:
                    problems.append(f"auvs[{i}].{what}_geo: give {what} or {what}_geo, not both")
        if problems:
            # One "field.path: problem" per line; the loader reports each on its own line.
            raise ValueError("\n".join(problems))
        if not geo_inputs:
            return self
        # Imported here: pymap3d is needed only by geo scenarios.
        from auvfleet.scenario.geo import scenario_frame

        frame = scenario_frame(self)
        auvs = []
        for a in self.auvs:
            update = {}
            for what in ("start", "goal"):
                g = getattr(a, f"{what}_geo")
                if g is not None:
                    update[what] = tuple(float(c) for c in frame.points_local([g])[0])
            auvs.append(a.model_copy(update=update))
        return self.model_copy(update={"auvs": auvs})


#: The most nodes of the terrain grid (the built-ins have 40,401 to 90,601): beyond it
#: the grids of heights, slopes and distances would not fit in memory.
MAX_TERRAIN_NODES = 25_000_000
#: The most current values stored (snapshots × layers × grid² × 2 components; the default
#: scene has about 8 million).
MAX_CURRENT_VALUES = 200_000_000


def _size_problems(s: Scenario) -> list[str]:
    """Grids too large to build: a fuzzed or mistyped resolution, domain or current grid
    would otherwise end in an out-of-memory crash long after the file was accepted."""
    problems = []
    res = s.terrain.resolution
    with np.errstate(over="ignore"):
        nodes = [
            max(2.0, float(np.float64(hi) - np.float64(lo)) / res + 1.0)
            for lo, hi in (s.domain.x, s.domain.y)
        ]
    total = nodes[0] * nodes[1]
    if not total <= MAX_TERRAIN_NODES:
        problems.append(
            f"terrain.resolution: {res:g} m over the domain makes a terrain grid of "
            f"{nodes[0]:.3g} × {nodes[1]:.3g} nodes, more than the {MAX_TERRAIN_NODES:,} "
            "allowed (coarsen the resolution or shrink the domain)"
        )
    c = s.current
    if c.mode != "file":
        snapshots = c.duration / c.snapshot_dt + 1.0
        values = 2.0 * snapshots * max(len(c.layers), 1) * float(c.grid) ** 2
        if not values <= MAX_CURRENT_VALUES:
            problems.append(
                f"current: {snapshots:.3g} snapshots (duration / snapshot_dt) of "
                f"{len(c.layers)} layers on a {c.grid}² grid are {values:.3g} values, more "
                f"than the {MAX_CURRENT_VALUES:,} allowed (fewer snapshots or a coarser grid)"
            )
    return problems


def _is_geo_file(name: str) -> bool:
    return name.lower().rsplit(".", 1)[-1] in ("nc", "nc4", "netcdf", "cdf", "tif", "tiff")
