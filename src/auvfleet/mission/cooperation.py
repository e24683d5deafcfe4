"""The cooperative window of §5.4: how a yielding AUV keeps from closing in on a neighbour
with priority that is in its trigger band.

The DWA (:mod:`auvfleet.mission.dwa`) calls these on its candidates' rollouts: the window
binds the control each candidate applies now (:func:`window_now`) and, preferred, also the
velocity where its target is held at the end of the rollout (:func:`window_held`). The
band itself has a hysteresis (:func:`trigger_band`; docs/decisions.md, "Giving way to a
faster vehicle behind").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from auvfleet.mission._vectors import norm

__all__ = ["Neighbour", "trigger_band", "window", "window_held", "window_now"]


@dataclass(frozen=True)
class Neighbour:
    """What a neighbour within d_com shares: its position, velocity and intended rollout.

    ``holds`` is True when the neighbour has priority: this vehicle yields to it.
    ``parked`` is True for a neighbour that has arrived and holds its goal: it is kept
    clear of like a static obstacle (hard distance, obstacle cost), not negotiated with
    through the cooperative window of §5.4, which is for two vehicles under way.
    """

    name: str
    position: np.ndarray  # (3,)
    velocity: np.ndarray  # (3,) over ground
    intent: np.ndarray  # (T_p, 3)
    holds: bool
    parked: bool = False


def trigger_band(
    position: np.ndarray,
    neighbours: Sequence[Neighbour],
    d_safe: float,
    hysteresis: float,
    banded: Sequence[str] = (),
) -> list[Neighbour]:
    """The neighbours of the cooperative trigger band (§5.4) of a vehicle at ``position``
    [m]: those under way that have priority, within 2·d_safe — or, already in it at the
    last decision (``banded``: their names), within 2·d_safe + ``hysteresis`` [m]. With
    one edge, a vehicle ahead of a faster one it yielded to sped up inside the band and
    slowed down outside it, every other step."""
    return [
        nb
        for nb in neighbours
        if nb.holds
        and not nb.parked
        and np.linalg.norm(nb.position - position)
        < 2.0 * d_safe + (hysteresis if nb.name in banded else 0.0)
    ]


def window(vi, rel, nb_velocity, theta_safe: float, max_closing: float) -> np.ndarray:
    """§5.4's window for velocities ``vi`` (C, 3) [m/s] against a neighbour at ``rel``
    (3,) or (C, 3) [m] from the vehicle, moving at ``nb_velocity`` (3,) [m/s]: not
    converging, or converging at most at ``max_closing`` [m/s] at an angle of at least
    ``theta_safe`` [rad]."""
    dist = np.maximum(norm(rel), 1e-9)
    closing = np.einsum("...i,...i->...", vi - nb_velocity, rel) / dist  # > 0: converging
    nv = np.linalg.norm(nb_velocity)
    cosang = (vi @ nb_velocity) / np.maximum(norm(vi) * nv, 1e-9)
    angle = np.arccos(np.clip(cosang, -1.0, 1.0))
    return (closing <= 0.0) | ((closing <= max_closing) & (angle >= theta_safe))


def window_now(
    heading: float,
    first: np.ndarray,
    band: Sequence[Neighbour],
    position: np.ndarray,
    dt: float,
    theta_safe: float,
    max_closing: float,
) -> np.ndarray:
    """Per candidate (C,): whether the control it applies now, ``first`` (C, 3) of
    (v, ω, w), keeps the window against every neighbour of ``band``, for a vehicle at
    ``position`` heading ``heading`` [rad]; the velocity is taken at the step's middle
    heading."""
    ok = np.ones(first.shape[0], dtype=bool)
    heading_mid = heading + 0.5 * first[:, 1] * dt
    vi = np.stack(
        [first[:, 0] * np.cos(heading_mid), first[:, 0] * np.sin(heading_mid), first[:, 2]],
        axis=1,
    )
    for nb in band:
        ok &= window(vi, nb.position - position, nb.velocity, theta_safe, max_closing)
    return ok


def window_held(
    last: np.ndarray,
    headings: np.ndarray,
    positions: np.ndarray,
    band: Sequence[Neighbour],
    dt: float,
    theta_safe: float,
    max_closing: float,
) -> np.ndarray:
    """Per candidate (C,): the window at the end of each rollout, where the candidate's
    target is held — its velocity there (``last`` (C, 3) controls, ``headings`` (C,)
    [rad]) at the rollout's end (``positions`` (C, T, 3) [m]) against each band
    neighbour's announced position and velocity at that step.

    A candidate that keeps the window now but not once at its target (slowing towards
    cruise ahead of a faster neighbour) promises a course the vehicle cannot keep: it
    took it, and sped up again at the next step.
    """
    vi = np.stack(
        [last[:, 0] * np.cos(headings), last[:, 0] * np.sin(headings), last[:, 2]], axis=1
    )
    ok = np.ones(last.shape[0], dtype=bool)
    T = positions.shape[1]
    for nb in band:
        intent = nb.intent[:T]
        v_nb = (intent[-1] - intent[-2]) / dt if len(intent) > 1 else nb.velocity
        ok &= window(vi, intent[-1] - positions[:, -1], v_nb, theta_safe, max_closing)
    return ok
