"""Independent validation of fleet paths against the environment (docs/model.md).

A planner must never report a colliding path as a success. This package is the judge of
every path reported feasible: it rebuilds each AUV's path from its control points, samples
it densely (consecutive samples at most ``max_spacing`` apart, whatever the planner's own
sample count was), times it in the current, and checks every sample with the exact
geometry of the environment:

- ``outside_domain``: the sample lies outside the domain box;
- ``below_seabed``: its altitude z − H(x, y) is negative;
- ``inside_solid``: its signed clearance to a static solid is negative;
- ``current_infeasible``: on a segment, the current leaves no positive ground speed
  along the path at the AUV's cruise speed;
- ``separation``: two AUVs are closer than ``d_safe`` at the same time;
- ``dynamic_obstacle`` (time-stamped tracks only, when the moving obstacles' track is
  given as :class:`ObstacleTracks`): an AUV is inside a moving sphere at the same time;
- with each AUV's :class:`~auvfleet.validation.envelope.Envelope` given, the vehicle's
  envelope: ``below_altitude_band`` (more than the tolerance below the altitude band's
  lower edge), and on planned paths, when asked for, ``turn_too_tight`` (a horizontal
  turning radius below V / ω_max) and ``climb_too_steep`` (|dz/ds| above w_max / V);
  the report's ``flyable`` holds both measures per AUV either way.

It deliberately shares no code with the planner's objective terms
(:mod:`auvfleet.planning`): it uses only the environment's queries, numpy and scipy, so a
bug in the planner's vectorised objectives cannot hide itself here.

Each maximal run of consecutive violating samples of one kind and one subject (the same
solid, the same pair of AUVs, the same AUV and moving obstacle) becomes ONE
:class:`Violation`, located at its worst sample and carrying the run's length in ``count``.
"""

from auvfleet.validation.envelope import Envelope
from auvfleet.validation.moving_obstacles import ObstacleTracks
from auvfleet.validation.report import KINDS, ValidationReport, Violation
from auvfleet.validation.sampling import dense_samples, path_parameters, path_spline
from auvfleet.validation.timing import PathTiming, ground_speed, path_timing
from auvfleet.validation.validators import validate_fleet, validate_trajectories

__all__ = [
    "KINDS",
    "Envelope",
    "ObstacleTracks",
    "PathTiming",
    "ValidationReport",
    "Violation",
    "dense_samples",
    "ground_speed",
    "path_parameters",
    "path_spline",
    "path_timing",
    "validate_fleet",
    "validate_trajectories",
]
