"""The scale law: every size-dependent setting of a scene, log-linear in its side between
the default scenario's 200 m and salish-sea's 30 km."""

from __future__ import annotations

import math
from dataclasses import dataclass

# The two reference scenes the scale law passes through: default.toml and salish-sea.toml.
_REF_SMALL = 200.0  # [m]
_REF_LARGE = 30_000.0  # [m]
# Terrain nodes per side (≤ 250 × 250 asked for): resolution = size / this.
_TERRAIN_CELLS = 200


def _sig(x: float, digits: int = 3) -> float:
    """``x`` rounded to ``digits`` significant digits."""
    return float(f"{x:.{digits}g}")


def _law(small: float, large: float, size: float) -> float:
    """The scale law: ``small`` at 200 m, ``large`` at 30 km, log-linear in between [any unit]."""
    k = math.log(large / small) / math.log(_REF_LARGE / _REF_SMALL)
    return _sig(small * (size / _REF_SMALL) ** k)


@dataclass(frozen=True)
class _Scales:
    """Every size-dependent setting of a scene of side ``size`` [m] (metres, seconds)."""

    size: float
    depth: float
    resolution: float
    decimals: int
    d_safe: float
    delta_min: float
    d_com: float
    t_resp: float
    speed: float
    max_speed: float
    max_accel: float
    max_yaw_rate: float
    max_yaw_accel: float
    max_vertical_speed: float
    max_vertical_accel: float
    sensing_range: float
    altitude: tuple[float, float]
    density_radius: float
    obstacle_radius: float
    tendency_gain: float
    damping: float
    accel_noise_var: tuple[float, float, float]
    terrain_margin: float
    viscosity: float
    duration: float
    snapshot_dt: float
    current_margin: float
    altitude_margin: float
    clearance_margin: float
    separation_margin: float
    yaw_resolution: float
    dt: float
    jerk_limit: float
    goal_tolerance: float
    segment_spacing: float
    replan_deviation: float
    stuck_time: float
    max_departure_delay: float
    deviation_marker: float

    # Placement distances derived from the above [m].
    @property
    def alt_need(self) -> float:
        """Least height of an endpoint above the highest seabed within d_safe of it."""
        return 2.0 * self.altitude[0] + self.altitude_margin

    @property
    def surface_pad(self) -> float:
        """Least depth of an endpoint below the surface."""
        return max(self.altitude[0], 0.05 * self.depth)

    @property
    def xy_margin(self) -> float:
        """Least distance of an endpoint from the domain's side faces."""
        return max(0.04 * self.size, 2.0 * self.d_safe)

    @property
    def block_margin(self) -> float:
        """How deep a straight line must run into the seabed or a solid to count as
        blocked: the altitude band's lower edge."""
        return self.altitude[0]


def _scales(size: float) -> _Scales:
    """The settings of a scene of side ``size`` [m], by the scale law."""
    speed = _law(1.5, 1.8, size)
    yaw = _law(0.5, 0.1, size)
    duration = _sig(1.5 * math.sqrt(2.0) * size / speed)
    return _Scales(
        size=size,
        depth=_law(80.0, 250.0, size),
        resolution=_sig(size / _TERRAIN_CELLS),
        decimals=max(0, 5 - math.ceil(math.log10(size))),
        d_safe=_law(5.0, 30.0, size),
        delta_min=_law(3.0, 20.0, size),
        d_com=_law(50.0, 3000.0, size),
        t_resp=_law(0.5, 4.0, size),
        speed=speed,
        max_speed=_law(2.0, 2.2, size),
        max_accel=_law(0.5, 0.1, size),
        max_yaw_rate=yaw,
        max_yaw_accel=_law(0.5, 0.05, size),
        max_vertical_speed=_law(0.5, 0.3, size),
        max_vertical_accel=_law(0.25, 0.05, size),
        sensing_range=_law(30.0, 300.0, size),
        altitude=(_law(3.0, 5.0, size), _law(40.0, 200.0, size)),
        density_radius=_law(10.0, 500.0, size),
        obstacle_radius=_law(4.0, 40.0, size),
        tendency_gain=_law(0.3, 1.0, size),
        damping=0.2,
        accel_noise_var=(_law(0.2, 0.05, size), _law(0.2, 0.05, size), _law(0.1, 0.025, size)),
        terrain_margin=_law(2.0, 5.0, size),
        viscosity=_law(0.5, 5.0, size),
        duration=duration,
        snapshot_dt=_sig(duration / 40.0),
        current_margin=_sig(0.3 * size),
        altitude_margin=_law(1.0, 5.0, size),
        clearance_margin=_law(0.5, 5.0, size),
        separation_margin=_law(0.5, 5.0, size),
        yaw_resolution=_sig(0.2 * yaw),
        dt=_law(0.5, 4.0, size),
        jerk_limit=_law(2.0, 0.05, size),
        goal_tolerance=_law(2.0, 20.0, size),
        segment_spacing=_law(15.0, 400.0, size),
        replan_deviation=_law(12.0, 200.0, size),
        stuck_time=_law(20.0, 400.0, size),
        max_departure_delay=_law(60.0, 600.0, size),
        deviation_marker=_law(3.0, 50.0, size),
    )
