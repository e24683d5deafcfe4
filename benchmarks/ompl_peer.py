"""OMPL's BIT* and RRT* as the reference of `planning_campaign.py`: one AUV planned alone.

Install:  pip install -e ".[bench]"   (the `ompl` wheel from PyPI, 2.0 or later)

:func:`ompl_reference` plans one AUV of a scenario from its start to its goal with
OMPL's BIT* and RRT* (geometric planners, `PathLengthOptimizationObjective`, a fixed time
each) and keeps the shorter exact solution that our validator also accepts; it also
reports that solution after OMPL's own shortcutting (`PathSimplifier.simplifyMax`), a
tighter reference where 5 s leave the anytime planners short of converging. What the
OMPL problem is, and why:

- **State space.** `RealVectorStateSpace(3)` bounded by the scenario's domain box, so the
  OMPL path length is the Euclidean length of a polyline in (x, y, z) [m], the same
  measure as the validator's per-AUV ``length``.
- **What a safe point is** — exactly the validator's static checks
  (:mod:`auvfleet.validation`): inside the domain box (faces included; the box's top is
  the sea surface, and the validator has no separate surface margin); altitude
  z − H(x, y) at least the AUV's envelope floor max(altitude[0] − altitude_tolerance, 0)
  (which also rules out the seabed and land); signed clearance to every static solid at
  least ``clearance`` (0 by default — the validator's ``inside_solid`` is clearance < 0;
  the planner's δ_min threat band is a soft cost, not a constraint). Inter-AUV separation,
  moving obstacles, the current and the altitude band's upper edge are left out: each AUV
  is planned alone in a static scene.
- **Climb.** When the scenario enforces flyability (``planner.enforce_flyability``, on by
  default), the validator rejects |dz/ds| above ``max_vertical_speed / speed``; on a
  straight motion that is |Δz| / ‖Δp‖, so it is checked per motion too (``climb=False``
  drops it). The turning radius is not: a polyline has corners, and rounding a corner
  with the vehicle's few-metre turning radius changes the length by centimetres.
- **Motions, exactly and vectorised.** A Python `MotionValidator` subclass checks a whole
  straight motion per call (:func:`motion_ok`) in a few numpy queries to the
  :class:`Environment` instead of one Python callback per interpolated state, and checks
  it everywhere, not only at samples: the seabed is bilinear per grid cell, so along a
  motion the altitude is a quadratic between grid-line crossings and its least value is
  found in closed form (:func:`min_altitude_on_segment`); the clearance is an exact
  distance, so samples whose clearance balls overlap prove the segment between them
  clear (:func:`segment_clear`, refined where they do not). The box is convex and the
  climb of a straight motion is one number. BIT* also checks sampled states with the
  state validity checker (one point per call).
- **The verdict is the validator's.** The solution polyline is timed at cruise speed and
  checked by :func:`auvfleet.validation.validate_trajectories` (0.5 m samples, the
  AUV's envelope) plus the climb of each segment; a path it rejects is reported and not
  used as the reference. The motion check is exact and the validator samples, so OMPL
  is the stricter of the two by whatever dips between the validator's samples (a few
  centimetres below the floor on a 1 m seabed grid).
- **Seeding.** OMPL seeds every random generator from one process-wide seed generator;
  ``ompl.util.RNG.setSeed`` before each planner's setup restarts it, so a run depends
  on its seed and not on what the process planned before. The planners are anytime and
  stop on a wall-clock budget, so how far they converge still depends on the machine
  and its load; ``max_checks`` stops them after a number of motion checks instead,
  which is reproducible.
"""

from __future__ import annotations

import math
import time
import zlib
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from auvfleet.environment.environment import Environment
from auvfleet.scenario.model import Scenario
from auvfleet.validation import Envelope, validate_trajectories

PLANNERS = ("bitstar", "rrtstar")
#: The validator's sample spacing [m] (``validate_trajectories``' default).
_VALIDATOR_SPACING = 0.5
#: Relative slack on the climb limit, for round-off in |Δz| / ‖Δp‖.
_CLIMB_RTOL = 1e-9


@dataclass(frozen=True)
class Constraints:
    """What makes a point and a straight motion safe for one AUV [m, -]."""

    bounds: tuple[tuple[float, float], ...]  # (3, 2) domain box
    altitude_floor: float  # least altitude above the seabed
    clearance: float  # least signed clearance to a static solid
    climb: float  # steepest |dz/ds| (inf: unchecked)
    solid_spacing: float  # first spacing of a motion's clearance samples

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["bounds"] = [list(b) for b in self.bounds]
        d["climb"] = None if math.isinf(self.climb) else self.climb
        return d


def solid_spacing(env: Environment) -> float:
    """First spacing of the clearance samples of a motion [m]: a quarter of the smallest
    solid dimension (radius, half-width, top height); :func:`segment_clear` refines it
    where needed, so this only sets the cost."""
    cyl, cub = env.obstacles._cyl, env.obstacles._cub
    sizes = []
    if len(cyl):
        sizes += [cyl[:, 2], np.abs(cyl[:, 3])]
    if len(cub):
        sizes += [0.5 * (cub[:, 2] - cub[:, 0]), 0.5 * (cub[:, 3] - cub[:, 1]), np.abs(cub[:, 4])]
    if not sizes:
        return 4.0 * _VALIDATOR_SPACING  # no solids: never used
    return max(float(np.min(np.concatenate(sizes))) / 4.0, 1e-3)


def auv_constraints(
    scenario: Scenario,
    env: Environment,
    auv_index: int,
    *,
    clearance: float = 0.0,
    climb: bool = True,
    spacing: float | None = None,
) -> Constraints:
    """The validator's static constraints on AUV ``auv_index`` of ``scenario``."""
    auv = scenario.auvs[auv_index]
    envelope = Envelope.of_auv(auv, scenario.safety.altitude_tolerance)
    limit = envelope.climb if (climb and scenario.planner.enforce_flyability) else math.inf
    return Constraints(
        bounds=tuple((float(lo), float(hi)) for lo, hi in env.bounds),
        altitude_floor=float(envelope.altitude_floor),
        clearance=float(clearance),
        climb=float(limit),
        solid_spacing=float(spacing if spacing is not None else solid_spacing(env)),
    )


def points_ok(env: Environment, c: Constraints, points: np.ndarray) -> np.ndarray:
    """Per point (..., 3): inside the box, at or above the floor, clear of the solids."""
    ok = env.in_domain(points) & (env.altitude(points) >= c.altitude_floor)
    if len(env.obstacles):
        ok &= env.clearance(points) >= c.clearance
    return ok


def _crossings(a: float, b: float, origin: float, step: float, n: int) -> np.ndarray:
    """Parameters t in (0, 1) where a + t (b − a) crosses the grid lines origin + i·step."""
    if a == b:
        return np.empty(0)
    lo, hi = min(a, b), max(a, b)
    first = max(math.ceil((lo - origin) / step), 0)
    last = min(math.floor((hi - origin) / step), n - 1)
    lines = origin + step * np.arange(first, last + 1)
    return (lines - a) / (b - a)


def min_altitude_on_segment(env: Environment, p0, p1) -> float:
    """The exact least altitude z − H(x, y) on the straight segment p0 → p1 [m].

    The seabed is bilinear in each cell of its grid (clamped outside it), so along the
    segment it is a quadratic in each piece between two grid-line crossings; z is linear.
    Each piece's least altitude is at an end or at its vertex, found in closed form from
    the seabed at the piece's ends and middle.
    """
    p0 = np.asarray(p0, dtype=np.float64)
    d = np.asarray(p1, dtype=np.float64) - p0
    t = env.terrain
    nx, ny = t.x.size, t.y.size
    dx = (t.x[-1] - t.x[0]) / (nx - 1)
    dy = (t.y[-1] - t.y[0]) / (ny - 1)
    cuts = np.concatenate(
        [
            [0.0, 1.0],
            _crossings(p0[0], p0[0] + d[0], float(t.x[0]), dx, nx),
            _crossings(p0[1], p0[1] + d[1], float(t.y[0]), dy, ny),
        ]
    )
    cuts = np.sort(np.clip(cuts, 0.0, 1.0))  # repeated cuts: empty pieces, harmless
    t0, t1 = cuts[:-1], cuts[1:]
    if t0.size == 0:  # a zero-length segment
        return float(env.altitude(p0[None])[0])
    ts = np.concatenate([t0, 0.5 * (t0 + t1), t1])
    h0, hm, h1 = np.split(env.seabed(p0 + ts[:, None] * d), 3)
    z0 = p0[2] + t0 * d[2]
    dz = (t1 - t0) * d[2]
    # Per piece, s in [0, 1]: H = h0 + b s + q s², altitude g = (z0 − h0) + (dz − b) s − q s².
    q = 2.0 * (h0 - 2.0 * hm + h1)
    b = h1 - h0 - q
    g0 = z0 - h0
    g1 = z0 + dz - h1
    least = np.minimum(g0, g1)
    convex = q < 0.0  # −q s² opens upwards: the vertex may lie inside the piece
    with np.errstate(divide="ignore", invalid="ignore"):
        s_star = np.where(convex, (dz - b) / (2.0 * q), -1.0)
    inside = convex & (s_star > 0.0) & (s_star < 1.0)
    if inside.any():
        s_in = s_star[inside]
        g_in = g0[inside] + (dz - b)[inside] * s_in - q[inside] * s_in**2
        least[inside] = np.minimum(least[inside], g_in)
    return float(least.min())


def segment_clear(env: Environment, p0, p1, clearance: float, spacing: float) -> bool:
    """Whether every point of the segment p0 → p1 keeps ``clearance`` from the solids.

    The clearance is the exact distance to the nearest solid, so around a sample with
    clearance c nothing is closer than c − ``clearance`` to the inflated solids: the
    segment is safe once the samples are safe and consecutive balls overlap. Samples
    ``spacing`` apart are refined eightfold where two balls leave a gap (three rounds);
    a gap left after that is taken as a collision (a conservative verdict within
    spacing / 1024 of grazing).
    """
    p0 = np.asarray(p0, dtype=np.float64)
    d = np.asarray(p1, dtype=np.float64) - p0
    length = float(np.linalg.norm(d))
    n = max(math.ceil(length / spacing), 1)
    t = np.arange(n + 1) / n
    margin = env.clearance(p0 + t[:, None] * d) - clearance
    if np.any(margin < 0.0):
        return False
    a, b = t[:-1], t[1:]
    ma, mb = margin[:-1], margin[1:]
    for _ in range(3):
        gap = (ma + mb) < (b - a) * length
        if not gap.any():
            return True
        a, b, ma, mb = a[gap], b[gap], ma[gap], mb[gap]
        k = np.arange(9) / 8.0
        grid = a[:, None] + (b - a)[:, None] * k  # (G, 9)
        inner = grid[:, 1:-1]
        m_in = env.clearance(p0 + inner.reshape(-1, 1) * d).reshape(inner.shape) - clearance
        if np.any(m_in < 0.0):
            return False
        m_all = np.concatenate([ma[:, None], m_in, mb[:, None]], axis=1)
        a, b = grid[:, :-1].ravel(), grid[:, 1:].ravel()
        ma, mb = m_all[:, :-1].ravel(), m_all[:, 1:].ravel()
    return not np.any((ma + mb) < (b - a) * length)


def motion_ok(env: Environment, c: Constraints, p0, p1) -> bool:
    """Whether the straight motion p0 → p1 is safe everywhere, not only at samples: in the
    box, within the climb limit, at or above the floor and clear of the solids."""
    d = [float(p1[k]) - float(p0[k]) for k in range(3)]
    if abs(d[2]) > c.climb * (1.0 + _CLIMB_RTOL) * math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2):
        return False
    # The box is convex: both ends inside keeps the motion inside.
    for k, (lo, hi) in enumerate(c.bounds):
        if not (lo <= p0[k] <= hi and lo <= p1[k] <= hi):
            return False
    if min_altitude_on_segment(env, p0, p1) < c.altitude_floor:
        return False
    return not len(env.obstacles) or segment_clear(env, p0, p1, c.clearance, c.solid_spacing)


def path_climb(points: np.ndarray) -> float:
    """Steepest |Δz| / ‖Δp‖ over a polyline's segments (0 for a single point)."""
    d = np.diff(np.asarray(points, dtype=np.float64), axis=0)
    length = np.linalg.norm(d, axis=1)
    moving = length > 0.0
    if not moving.any():
        return 0.0
    return float(np.max(np.abs(d[moving, 2]) / length[moving]))


def path_length(points: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(np.asarray(points), axis=0), axis=1).sum())


def verify_path(
    env: Environment, scenario: Scenario, auv_index: int, c: Constraints, points: np.ndarray
) -> dict[str, Any]:
    """Our validator's verdict on a polyline of AUV ``auv_index`` flown alone at cruise
    speed (position and envelope checks at 0.5 m), the segments' climb, and the clearance
    asked of OMPL."""
    auv = scenario.auvs[auv_index]
    pts = np.asarray(points, dtype=np.float64)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    t = np.concatenate([[0.0], np.cumsum(seg)]) / auv.speed
    envelope = Envelope.of_auv(auv, scenario.safety.altitude_tolerance)
    report = validate_trajectories(
        env, [(t, pts)], [auv.name], scenario.safety.d_safe, envelopes=[envelope]
    )
    kinds = report.counts()
    climb = path_climb(pts)
    if climb > c.climb * (1.0 + _CLIMB_RTOL):
        kinds["climb_too_steep"] = kinds.get("climb_too_steep", 0) + 1
    if c.clearance > 0.0 and report.min_clearance < c.clearance:
        kinds["clearance_below_asked"] = 1
    return {
        "feasible": not kinds,
        "violations": kinds,
        "min_altitude": float(report.min_altitude),
        "min_clearance": None if math.isinf(report.min_clearance) else report.min_clearance,
        "max_climb": climb,
    }


def seed_for(*parts: object) -> int:
    """A positive 31-bit seed from ``parts`` (OMPL treats 0 as 'no seed')."""
    return zlib.crc32("/".join(str(p) for p in parts).encode()) % (2**31 - 1) + 1


def _ompl():
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    return ob, og, ou


def plan_one(
    env: Environment,
    c: Constraints,
    start,
    goal,
    planner: str,
    *,
    time_s: float,
    seed: int,
    max_checks: int | None = None,
    shortcut: bool = False,
) -> dict[str, Any]:
    """One OMPL run from ``start`` to ``goal``: status, exact or not, the polyline and
    its length, the motions and states checked, and the time taken; with ``shortcut``,
    also the solution after OMPL's `PathSimplifier.simplifyMax` (``shortcut_*``)."""
    ob, og, ou = _ompl()
    ou.RNG.setSeed(int(seed))
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for k, (lo, hi) in enumerate(c.bounds):
        bounds.setLow(k, lo)
        bounds.setHigh(k, hi)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    counts = {"states": 0, "motions": 0}

    def state_ok(s) -> bool:
        counts["states"] += 1
        return bool(points_ok(env, c, np.array([[s[0], s[1], s[2]]]))[0])

    class Motions(ob.MotionValidator):
        """A whole motion per call, in a few vectorised queries (:func:`motion_ok`)."""

        def checkMotion(self, a, b) -> bool:  # OMPL's name
            counts["motions"] += 1
            return motion_ok(env, c, (a[0], a[1], a[2]), (b[0], b[1], b[2]))

    si.setStateValidityChecker(state_ok)
    motions = Motions(si)
    si.setMotionValidator(motions)
    si.setup()
    s, g = space.allocState(), space.allocState()
    for k in range(3):
        s[k] = float(start[k])
        g[k] = float(goal[k])
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(s, g)
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    algorithm = {"bitstar": og.BITstar, "rrtstar": og.RRTstar}[planner](si)
    algorithm.setProblemDefinition(pdef)
    algorithm.setup()
    if max_checks is None:
        ptc = ob.timedPlannerTerminationCondition(float(time_s))
    else:
        ptc = ob.PlannerTerminationCondition(lambda: counts["motions"] >= max_checks)
    t0 = time.perf_counter()
    status = algorithm.solve(ptc)
    elapsed = time.perf_counter() - t0
    out: dict[str, Any] = {
        "planner": planner,
        "status": status.asString(),
        "exact": bool(pdef.hasExactSolution()),
        "length": None,
        "points": None,
        "elapsed_s": elapsed,
        "motions_checked": counts["motions"],
        "states_checked": counts["states"],
        "seed": int(seed),
    }
    if pdef.hasSolution():
        path = pdef.getSolutionPath()
        pts = np.array(
            [[path.getState(i)[k] for k in range(3)] for i in range(path.getStateCount())]
        )
        out["points"] = pts.tolist()
        out["length"] = path_length(pts)
        if shortcut and out["exact"]:
            t1 = time.perf_counter()
            short = og.PathGeometric(path)
            og.PathSimplifier(si).simplifyMax(short)
            spts = np.array(
                [[short.getState(i)[k] for k in range(3)] for i in range(short.getStateCount())]
            )
            out["shortcut_points"] = spts.tolist()
            out["shortcut_length"] = path_length(spts)
            out["shortcut_s"] = time.perf_counter() - t1
    # Drop OMPL's objects (and the validator's cycle through ``si``) before returning.
    del algorithm, pdef, motions, si, space, ptc
    return out


def ompl_reference(
    scenario: Scenario,
    env: Environment,
    auv_index: int,
    *,
    time_s: float = 5.0,
    seed: int = 1,
    clearance: float = 0.0,
    climb: bool = True,
    spacing: float | None = None,
    max_checks: int | None = None,
    planners=PLANNERS,
) -> dict[str, Any]:
    """Plan AUV ``auv_index`` alone with each of ``planners`` and keep the shortest exact
    solution the validator accepts (``best`` is None when there is none).

    ``best_length`` is that solution's length; ``shortcut_length`` the least length of
    the accepted solutions after OMPL's shortcutting (`PathSimplifier.simplifyMax`, a
    tighter reference; a shortcut path the validator rejects counts at its unshortened
    length).
    """
    auv = scenario.auvs[auv_index]
    c = auv_constraints(scenario, env, auv_index, clearance=clearance, climb=climb, spacing=spacing)
    ends = np.array([auv.start, auv.goal], dtype=np.float64)
    runs = {}
    for k, name in enumerate(planners):
        run = plan_one(
            env,
            c,
            auv.start,
            auv.goal,
            name,
            time_s=time_s,
            seed=seed + k,
            max_checks=max_checks,
            shortcut=True,
        )
        if run["points"] is not None:
            run["check"] = verify_path(env, scenario, auv_index, c, np.array(run["points"]))
        if run.get("shortcut_points") is not None:
            pts = np.array(run["shortcut_points"])
            run["shortcut_check"] = verify_path(env, scenario, auv_index, c, pts)
        runs[name] = run
    usable = {
        name: r
        for name, r in runs.items()
        if r["exact"] and r["points"] is not None and r["check"]["feasible"]
    }
    best = min(usable, key=lambda name: usable[name]["length"]) if usable else None
    shortcut = [
        r["shortcut_length"] if r.get("shortcut_check", {}).get("feasible") else r["length"]
        for r in usable.values()
    ]
    return {
        "auv": auv.name,
        "constraints": c.to_dict(),
        "ends_ok": [bool(v) for v in points_ok(env, c, ends)],
        "straight": float(np.linalg.norm(ends[1] - ends[0])),
        "runs": runs,
        "best": best,
        "best_length": runs[best]["length"] if best else None,
        "shortcut_length": min(shortcut) if shortcut else None,
    }
