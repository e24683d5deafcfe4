"""Kinematic AUV (docs/model.md): speed, yaw-rate and vertical-speed limits, drift in the current.

State (x, y, z, ψ, v, ω, w): ẋ = v cos ψ + c_x, ẏ = v sin ψ + c_y, ż = w + c_z, ψ̇ = ω.
The controls (v, ω, w) are the speed through the water [m/s], the yaw rate [rad/s] and
the vertical speed [m/s]. Within a step of Δt they are held; the heading is integrated
exactly and the position with the mid-step heading (second order in ω·Δt); the DWA's
compiled rollouts (:mod:`auvfleet.mission._kernels`) use the same formula.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from auvfleet.scenario.model import AUV

__all__ = ["VehicleLimits", "VehicleState", "advance"]


@dataclass(frozen=True)
class VehicleLimits:
    """Limits of one AUV (docs/model.md). Units in the names' docs.

    Attributes
    ----------
    cruise_speed, max_speed : float
        V and v_max [m/s].
    max_accel : float
        a_max, speed change per second [m/s²].
    max_yaw_rate, max_yaw_accel : float
        ω_max [rad/s] and α_max [rad/s²].
    max_vertical_speed, max_vertical_accel : float
        w_z,max [m/s] and a_z [m/s²].
    sensing_range : float
        Range of the obstacle sensor [m].
    altitude_floor : float
        Least altitude above the seabed inside the vehicle's envelope: its altitude band's
        lower edge less the scenario's tolerance [m] (0: the seabed itself).
    """

    cruise_speed: float
    max_speed: float
    max_accel: float
    max_yaw_rate: float
    max_yaw_accel: float
    max_vertical_speed: float
    max_vertical_accel: float
    sensing_range: float
    altitude_floor: float = 0.0

    @classmethod
    def from_auv(cls, auv: AUV, altitude_tolerance: float | None = None) -> VehicleLimits:
        """The limits of a scenario AUV; with ``altitude_tolerance`` [m] also its
        altitude floor (``altitude[0]`` less the tolerance)."""
        floor = 0.0 if altitude_tolerance is None else auv.altitude_floor(altitude_tolerance)
        return cls(
            altitude_floor=float(floor),
            cruise_speed=auv.speed,
            max_speed=auv.max_speed,
            max_accel=auv.max_accel,
            max_yaw_rate=auv.max_yaw_rate,
            max_yaw_accel=auv.max_yaw_accel,
            max_vertical_speed=auv.max_vertical_speed,
            max_vertical_accel=auv.max_vertical_accel,
            sensing_range=auv.sensing_range,
        )


@dataclass(frozen=True)
class VehicleState:
    """Position (3,) [m], heading ψ [rad], and the controls in force (v, ω, w)."""

    position: np.ndarray
    heading: float
    speed: float = 0.0
    yaw_rate: float = 0.0
    vertical_speed: float = 0.0

    @property
    def controls(self) -> np.ndarray:
        return np.array([self.speed, self.yaw_rate, self.vertical_speed])

    def water_velocity(self) -> np.ndarray:
        """Velocity through the water (3,) [m/s]."""
        return np.array(
            [
                self.speed * np.cos(self.heading),
                self.speed * np.sin(self.heading),
                self.vertical_speed,
            ]
        )


def _wrap(angle):
    """Angles to (−π, π]."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


def advance(state: VehicleState, control, current, dt: float) -> VehicleState:
    """The state after holding ``control`` (v, ω, w) for ``dt`` [s] in ``current`` (3,) [m/s]."""
    v, omega, w = (float(c) for c in control)
    mid = state.heading + 0.5 * omega * dt
    c = np.asarray(current, dtype=np.float64)
    step = np.array([v * np.cos(mid) + c[0], v * np.sin(mid) + c[1], w + c[2]]) * dt
    return replace(
        state,
        position=state.position + step,
        heading=float(_wrap(state.heading + omega * dt)),
        speed=v,
        yaw_rate=omega,
        vertical_speed=w,
    )
