"""The vehicle's envelope: what an AUV can fly, checked independently of the planner.

A path that collides with nothing can still be one no vehicle flies: it grazes the seabed
below the AUV's altitude band, or turns and climbs harder than the vehicle can at its
cruise speed. :class:`Envelope` holds one AUV's limits; the functions here measure a
path's turning radius and climb on its spline, analytically (the planner measures them on
its own samples, so a bug there cannot hide itself here).

- **Altitude band.** An AUV may dip at most ``altitude_tolerance`` below its band's lower
  edge ``altitude[0]`` (the scenario's ``safety.altitude_tolerance``); the threat band above
  it stays soft.
- **Turning.** The horizontal turning radius of the path, 1/κ with
  κ = |x'y'' − y'x''| / (x'² + y'²)^{3/2}, must be at least V / ω_max, the radius of the
  tightest turn at cruise speed V and the yaw-rate limit ω_max.
- **Climb.** The climb |dz/ds| (the sine of the climb angle) must be at most w_max / V: at
  cruise speed along the path the vertical speed is V·|dz/ds|, and the vehicle's vertical
  speed limit is w_max.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Envelope", "climb_ratio", "flyable_summary", "path_spline_turns", "turn_radius"]


@dataclass(frozen=True)
class Envelope:
    """One AUV's flight envelope [m, m, m, -]; the defaults check nothing."""

    altitude_min: float = 0.0
    altitude_tolerance: float = math.inf
    turn_radius: float = 0.0
    climb: float = math.inf

    @property
    def altitude_floor(self) -> float:
        """Least altitude above the seabed that is still inside the envelope [m]."""
        return max(self.altitude_min - self.altitude_tolerance, 0.0)

    @classmethod
    def of_auv(cls, auv, altitude_tolerance: float) -> Envelope:
        """The envelope of a scenario AUV (``speed``, ``max_yaw_rate``,
        ``max_vertical_speed``, ``altitude``) with the scenario's altitude tolerance."""
        return cls(
            altitude_min=float(auv.altitude[0]),
            altitude_tolerance=float(altitude_tolerance),
            turn_radius=float(auv.turn_radius),
            climb=float(auv.climb_limit),
        )


def turn_radius(spline, u: NDArray) -> NDArray[np.float64]:
    """Horizontal turning radius [m] of a path spline at parameters ``u`` (inf: straight)."""
    d1 = spline(u, 1)
    d2 = spline(u, 2)
    cross = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    speed2 = d1[:, 0] ** 2 + d1[:, 1] ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = speed2**1.5 / cross
    # A vertical stretch (no horizontal motion) has no horizontal turn.
    return np.where((cross > 0.0) & (speed2 > 0.0), radius, np.inf)


def climb_ratio(spline, u: NDArray) -> NDArray[np.float64]:
    """|dz/ds| of a path spline at parameters ``u``: the sine of its climb angle."""
    d1 = spline(u, 1)
    norm = np.linalg.norm(d1, axis=1)
    return np.divide(np.abs(d1[:, 2]), norm, out=np.zeros_like(norm), where=norm > 0.0)


def flyable_summary(radius: NDArray, climb: NDArray, envelope: Envelope) -> dict[str, float]:
    """What ``plan.json`` reports per AUV: the path's least turning radius and steepest
    climb beside what the vehicle can do, and whether both are within it."""
    least = float(np.min(radius)) if radius.size else math.inf
    steepest = float(np.max(climb)) if climb.size else 0.0
    return {
        "min_turn_radius": least,
        "turn_radius_limit": envelope.turn_radius,
        "max_climb": steepest,
        "climb_limit": envelope.climb,
        "ok": bool(least >= envelope.turn_radius and steepest <= envelope.climb),
    }


def path_spline_turns(control_points, n: int = 2001) -> NDArray[np.float64]:
    """Turning radius [m] of the path spline through ``control_points`` at ``n`` uniform
    parameters (a convenience for plotting and tests)."""
    from scipy.interpolate import CubicSpline

    cp = np.asarray(control_points, dtype=np.float64)
    spline = CubicSpline(np.linspace(0.0, 1.0, cp.shape[0]), cp, axis=0)
    return turn_radius(spline, np.linspace(0.0, 1.0, n))
