"""How far each DWA candidate's rollout stays inside the hard constraints
(:func:`slack`), and what a recovery ranks the candidates by: the distance from contact —
the lines the validator judges a collision by (:func:`contact_slack`; the known ones alone,
:func:`fixed_contact_slack`) — and the probability of contact with a moving obstacle
(:func:`obstacle_risk`). Used by :mod:`auvfleet.mission.dwa`; docs/decisions.md, "Safety is
a constraint" and "Recovery".
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from auvfleet.mission._kernels import static_at
from auvfleet.mission._vectors import norm as _norm
from auvfleet.mission.prediction.risk import collision_probability

if TYPE_CHECKING:
    from auvfleet.mission.dwa import Hazards, _Rollouts

__all__ = [
    "Slack",
    "contact_slack",
    "fixed_contact_slack",
    "obstacle_contact_slack",
    "obstacle_risk",
    "slack",
    "static_now",
]


@dataclass
class Slack:
    """Per candidate: how far inside each hard constraint its rollout stays (≥ 0 is ok)."""

    static: np.ndarray
    dynamic: np.ndarray
    auv: np.ndarray
    d_min: np.ndarray  # closest approach to anything, for C_obs [m]
    d_dyn: np.ndarray  # dynamic safety distance of each candidate [m]

    @property
    def total(self) -> np.ndarray:
        return np.minimum(np.minimum(self.static, self.dynamic), self.auv)


def static_now(env, state) -> tuple[float, float, float]:
    """The vehicle's clearance to the solids, altitude and distance inside the domain's
    walls (the floor and the four sides; not the surface) now [m]."""
    clear_now, alt_now = static_at(np.asarray(state.position, np.float64), *env.kernel_arrays)
    b = env.bounds
    box_now = min(
        float(np.min(state.position - b[:, 0])), float(np.min(b[:2, 1] - state.position[:2]))
    )
    return clear_now, alt_now, box_now


def slack(env, state, r: _Rollouts, hazards: Hazards, neighbours, cfg, safety, limits):
    """Per candidate of the rollouts ``r``: its :class:`Slack` against the hard constraints
    (docs/decisions.md, "Safety is a constraint")."""
    P = r.positions
    C, T, _ = P.shape
    # Static: solids, seabed, domain box (the surface with a margin), from the rollout.
    clear_now, alt_now, box_now = static_now(env, state)
    need_c = min(cfg.hard_clearance, clear_now)
    # Above the seabed: the vehicle's altitude floor with a margin (its envelope), at
    # least the hard clearance — or not lower than now, for a vehicle already below.
    floor = max(cfg.hard_clearance, limits.altitude_floor + cfg.floor_margin)
    need_a = min(floor, alt_now)
    least = r.least
    static = np.minimum(
        np.minimum(least[:, 0] - need_c, least[:, 1] - need_a), least[:, 2] - min(0.0, box_now)
    )
    d_min = np.minimum(least[:, 0], least[:, 1])
    # Moving obstacles: predicted centres, inflated by one σ of the prediction.
    d_dyn = r.controls[..., 0].max(axis=1) * safety.t_resp + safety.delta_min
    dynamic = np.full(C, np.inf)
    seen = hazards.seen
    if seen.any():
        # Gap to the predicted surfaces less one σ, from the rollout kernel.
        gap = least[:, 3]
        gap_now = _norm(hazards.now[seen] - state.position) - hazards.radii[seen]
        d_now = state.speed * safety.t_resp + safety.delta_min
        # A candidate may not close in on an obstacle that is already too near.
        need = min(0.0, float(gap_now.min()) - d_now)
        dynamic = (gap - d_dyn) - need
        d_min = np.minimum(d_min, gap)
    # Neighbours' announced rollouts.
    auv = np.full(C, np.inf)
    # The candidate's reaction distance v·t_resp on top of d_safe, as for obstacles: a
    # vehicle that reaches d_safe at speed still closes in while it brakes.
    reaction = r.controls[..., 0].max(axis=1) * safety.t_resp
    for nb in neighbours:
        d = _norm(P - nb.intent[None, :T]).min(axis=1)
        d_now = float(_norm(nb.position - state.position))
        want = safety.d_safe + (cfg.auv_margin if nb.holds else 0.0) + reaction
        auv = np.minimum(auv, d - np.minimum(want, d_now))
    return Slack(static, dynamic, auv, d_min, d_dyn)


def contact_slack(env, state, r: _Rollouts, hazards: Hazards, neighbours, safety, limits):
    """Per candidate: how far its rollout stays from contact [m] — the lines the validator
    judges a collision by, without the DWA's margins: a solid's surface, the vehicle's
    altitude floor (the band's lower edge less its tolerance), the domain's walls (the
    surface with its margin, as the rollout is bounded), a moving obstacle's predicted
    surface inflated by σ, and d_safe from a neighbour's announced rollout. ≥ 0 is
    contact-free; a vehicle already past a line is held to not going farther."""
    fixed = fixed_contact_slack(env, state, r, neighbours, safety, limits)
    return np.minimum(fixed, obstacle_contact_slack(state, r, hazards))


def obstacle_contact_slack(state, r: _Rollouts, hazards: Hazards):
    """:func:`contact_slack` over the moving obstacles alone: the least gap to a predicted
    surface inflated by σ, held to not closer than now for a vehicle already inside [m];
    ``inf`` without obstacles in sight."""
    seen = hazards.seen
    if not seen.any():
        return np.full(r.positions.shape[0], np.inf)
    gap_now = _norm(hazards.now[seen] - state.position) - hazards.radii[seen]
    return r.least[:, 3] - min(0.0, float(gap_now.min()))


def fixed_contact_slack(env, state, r: _Rollouts, neighbours, safety, limits):
    """:func:`contact_slack` over the lines that are known, not predicted: solids, the
    altitude floor, the walls and the neighbours' announced rollouts [m]."""
    P = r.positions
    T = P.shape[1]
    clear_now, alt_now, box_now = static_now(env, state)
    least = r.least
    contact = np.minimum(
        np.minimum(
            least[:, 0] - min(0.0, clear_now), least[:, 1] - min(limits.altitude_floor, alt_now)
        ),
        least[:, 2] - min(0.0, box_now),
    )
    for nb in neighbours:
        d = _norm(P - nb.intent[None, :T]).min(axis=1)
        d_now = float(_norm(nb.position - state.position))
        contact = np.minimum(contact, d - min(safety.d_safe, d_now))
    return contact


def obstacle_risk(r: _Rollouts, hazards: Hazards) -> np.ndarray:
    """Per candidate: the largest probability, over the horizon's steps and the moving
    obstacles in sight, that an obstacle's centre is within its radius of the rollout —
    contact, under the prediction's isotropic Gaussian error (§4.3,
    :func:`~auvfleet.mission.prediction.risk.collision_probability`; a NaN σ counts as
    none, as in the inflation); zeros without obstacles in sight.

    Unlike the distance to the predicted surface less σ, this weighs each step by how well
    it is predicted: where σ grows to tens of metres at the horizon's end (a 4.8 m/s
    obstacle predicted 37 s ahead), that step's inflated surface covers every rollout and
    says nothing about which is safer, while the near steps still do.
    """
    seen = hazards.seen
    C, T, _ = r.positions.shape
    if not seen.any():
        return np.zeros(C)
    mu = hazards.positions[:T, seen]  # (T, n, 3)
    std = np.nan_to_num(hazards.std[:T, seen], nan=0.0)  # no σ: as in the inflation
    p = collision_probability(mu[None], std[None], r.positions[:, :, None, :], hazards.radii[seen])
    return np.nan_to_num(p, nan=0.0).max(axis=(1, 2))
