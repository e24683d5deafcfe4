"""§5.4's cooperative window, function by function (mission/cooperation.py): the window's
three conditions and their edges, the trigger band and its hysteresis, and which velocity
and relative position the window is judged on now and where a candidate's target is held.

test_dwa_admissibility.py checks the window through ``dwa_step``; these check each piece
against values worked out by hand, so that a wrong sign, edge or index in one of them
fails here by name.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auvfleet.mission.cooperation import (
    Neighbour,
    trigger_band,
    window,
    window_held,
    window_now,
)

THETA = math.radians(30.0)
MAX_CLOSING = 0.5  # [m/s]


def _nb(position, velocity=(0.0, 0.0, 0.0), *, name="nb", holds=True, parked=False, intent=None):
    position = np.asarray(position, float)
    velocity = np.asarray(velocity, float)
    if intent is None:
        intent = position + np.arange(1, 6)[:, None] * velocity
    return Neighbour(name, position, velocity, np.asarray(intent, float), holds, parked)


# --- window -----------------------------------------------------------------------------


def _closing_at(speed_along: float, speed_across: float, nb_velocity=(0.0, 1.0, 0.0)):
    """A neighbour 10 m ahead along x moving at ``nb_velocity``; the vehicle's velocity
    has ``speed_along`` towards it (+x) and ``speed_across`` along y."""
    vi = np.array([[speed_along, speed_across, 0.0]])
    return window(
        vi, np.array([10.0, 0.0, 0.0]), np.asarray(nb_velocity, float), THETA, MAX_CLOSING
    )


def test_a_velocity_that_does_not_converge_keeps_the_window_at_any_angle():
    # Closing speed = (vi − v_nb)·rel/|rel|: moving away, or holding the distance exactly.
    away = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 3.0, 0.0]])
    nb_v = np.array([0.0, 1.0, 0.0])  # the second row flies alongside it: angle 0
    assert window(away, np.array([10.0, 0.0, 0.0]), nb_v, THETA, MAX_CLOSING).all()


def test_converging_slowly_at_a_wide_angle_keeps_it_and_fast_or_narrow_does_not():
    # nb moves along +y; converging at 0.4 m/s (≤ 0.5) with the vehicle's velocity at
    # atan2(0.4, 0.1) = 76° to nb's: kept; at 0.6 m/s: too fast.
    assert _closing_at(0.4, 0.1)[0]
    assert not _closing_at(0.6, 0.1)[0]
    # Converging at 0.4 m/s but nearly parallel to nb's velocity: angle atan(0.4/3) ≈ 7.6°
    # < 30°, not kept.
    assert not _closing_at(0.4, 3.0)[0]


def test_the_windows_edges_are_inclusive():
    # Exactly max_closing, at an angle well above θ_safe (79°): kept.
    assert _closing_at(MAX_CLOSING, 0.1)[0]
    # Exactly θ_safe: the velocity at 30° to nb's (+y), converging at 0.25 m/s.
    s, c = math.sin(THETA), math.cos(THETA)
    vi = np.array([[0.5 * s, 0.5 * c, 0.0]])
    ok = window(vi, np.array([10.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), THETA - 1e-12, 0.5)
    assert ok[0]
    assert not window(vi, np.array([10.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), THETA + 1e-9, 0.5)[
        0
    ]


def test_the_closing_speed_is_relative_to_the_neighbours_velocity():
    # Both fly +x at 1 m/s, the neighbour 10 m ahead: no closing, whatever the angle (0).
    vi = np.array([[1.0, 0.0, 0.0]])
    assert window(vi, np.array([10.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), THETA, 0.1)[0]
    # The neighbour holding still: closing at 1 m/s > 0.1, not kept.
    assert not window(vi, np.array([10.0, 0.0, 0.0]), np.zeros(3), THETA, 0.1)[0]
    # The neighbour coming at it at 1 m/s: closing at 2 m/s even with max_closing 1.5.
    assert not window(vi, np.array([10.0, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0]), 0.0, 1.5)[0]


def test_the_closing_speed_is_along_the_line_of_sight_in_three_dimensions():
    # rel along z: a vehicle climbing at 0.3 m/s towards a neighbour 10 m above converges
    # at 0.3; one moving sideways at 2 m/s does not converge at all.
    rel = np.array([0.0, 0.0, 10.0])
    nb_v = np.array([1.0, 0.0, 0.0])
    vi = np.array([[0.0, 0.0, 0.3], [0.0, 2.0, 0.0], [0.0, 0.0, 0.6]])
    np.testing.assert_array_equal(window(vi, rel, nb_v, THETA, MAX_CLOSING), [True, True, False])


def test_a_neighbour_without_velocity_is_at_a_right_angle():
    # With either velocity zero, the angle is taken as 90° (cos = 0 over a floored norm):
    # converging slowly is kept for θ_safe < 90°, not for θ_safe > 90°.
    vi = np.array([[0.3, 0.0, 0.0]])
    rel = np.array([10.0, 0.0, 0.0])
    assert window(vi, rel, np.zeros(3), math.radians(89.0), MAX_CLOSING)[0]
    assert not window(vi, rel, np.zeros(3), math.radians(91.0), MAX_CLOSING)[0]


def test_the_window_takes_one_relative_position_per_candidate():
    vi = np.array([[0.4, 1.0, 0.0], [0.4, 1.0, 0.0]])
    rel = np.array([[10.0, 0.0, 0.0], [-10.0, 0.0, 0.0]])  # ahead, behind
    nb_v = np.array([0.0, 1.0, 0.0])
    np.testing.assert_array_equal(window(vi, rel, nb_v, THETA, 0.1), [False, True])


def test_a_neighbour_on_top_of_the_vehicle_gives_a_finite_answer():
    vi = np.array([[1.0, 0.0, 0.0]])
    ok = window(vi, np.zeros(3), np.array([1.0, 0.0, 0.0]), THETA, MAX_CLOSING)
    assert ok.dtype == bool and ok[0]  # rel = 0: no direction to close along


# --- the trigger band -------------------------------------------------------------------


def test_the_band_holds_neighbours_with_priority_under_way_within_two_d_safe():
    here = np.zeros(3)
    near = _nb([9.9, 0.0, 0.0], name="near")
    edge = _nb([10.0, 0.0, 0.0], name="edge")  # exactly 2·d_safe: outside (strict)
    yielding = _nb([5.0, 0.0, 0.0], name="yields", holds=False)
    parked = _nb([5.0, 0.0, 0.0], name="parked", parked=True)
    above = _nb([0.0, 0.0, 9.0], name="above")
    band = trigger_band(here, [near, edge, yielding, parked, above], 5.0, 2.0)
    assert [nb.name for nb in band] == ["near", "above"]


def test_the_band_keeps_a_neighbour_it_held_out_to_the_hysteresis():
    here = np.array([1.0, 2.0, 3.0])
    nb = _nb(here + np.array([11.5, 0.0, 0.0]), name="a")
    assert trigger_band(here, [nb], 5.0, 2.0) == []
    assert trigger_band(here, [nb], 5.0, 2.0, banded=("a",)) == [nb]
    assert trigger_band(here, [nb], 5.0, 2.0, banded=("b",)) == []
    far = _nb(here + np.array([12.0, 0.0, 0.0]), name="a")  # exactly 2·d_safe + hysteresis: out
    assert trigger_band(here, [far], 5.0, 2.0, banded=("a",)) == []


# --- now, and where the target is held -------------------------------------------------


def test_the_window_now_is_judged_on_the_velocity_at_the_steps_middle_heading():
    # Heading 0, a neighbour 10 m ahead (+x) holding still. Candidate controls (v, ω, w):
    # straight on at 0.4 m/s converges at 0.4 at 90° to nothing: kept; at 0.6: not kept;
    # turning at ω = π/2 rad/s for dt = 2 s, the middle heading is π/2: moving along +y, no
    # closing, kept even at 2 m/s; climbing at w = 0.6 m/s does not converge on a
    # neighbour at the same depth.
    first = np.array([[0.4, 0.0, 0.0], [0.6, 0.0, 0.0], [2.0, math.pi / 2, 0.0], [0.0, 0.0, 0.6]])
    band = [_nb([10.0, 0.0, 0.0])]
    ok = window_now(0.0, first, band, np.zeros(3), 2.0, THETA, MAX_CLOSING)
    np.testing.assert_array_equal(ok, [True, False, True, True])
    # Heading π: the same straight candidates fly away from it.
    ok = window_now(math.pi, first[:2], band, np.zeros(3), 2.0, THETA, MAX_CLOSING)
    np.testing.assert_array_equal(ok, [True, True])


def test_the_window_now_is_relative_to_the_vehicles_position_and_every_neighbour():
    first = np.array([[0.6, 0.0, 0.0]])
    # The neighbour at x = 10 is behind a vehicle at x = 20: heading +x is away from it.
    behind = _nb([10.0, 0.0, 0.0])
    assert window_now(0.0, first, [behind], np.array([20.0, 0.0, 0.0]), 1.0, THETA, 0.5)[0]
    ahead = _nb([30.0, 0.0, 0.0])
    assert not window_now(0.0, first, [behind, ahead], np.array([20.0, 0.0, 0.0]), 1.0, THETA, 0.5)[
        0
    ]
    assert window_now(0.0, first, [], np.array([20.0, 0.0, 0.0]), 1.0, THETA, 0.5)[0]


def test_the_held_window_uses_the_neighbours_announced_last_step_and_its_velocity_there():
    dt = 0.5
    # The neighbour announces it will go +x at 2 m/s from x = 10 (steps of 1 m), so after
    # T = 3 steps it is at x = 13 with velocity +2 m/s along x. A candidate ending at
    # x = 8 moving +x at 1.8 m/s is not closing in on it (2 − 1.8 < 0): kept; at 2.6 m/s
    # it closes at 0.6 > 0.5: not kept.
    intent = np.array([[10.0 + k, 0.0, 0.0] for k in range(1, 7)])
    nb = _nb([10.0, 0.0, 0.0], velocity=(0.0, 0.0, 0.0), intent=intent)
    last = np.array([[1.8, 0.0, 0.0], [2.6, 0.0, 0.0]])
    headings = np.zeros(2)
    positions = np.zeros((2, 3, 3))
    positions[:, -1, 0] = 8.0
    ok = window_held(last, headings, positions, [nb], dt, THETA, MAX_CLOSING)
    np.testing.assert_array_equal(ok, [True, False])
    # Its announced position, not its present one: ending at x = 11.5 the candidates are
    # ahead of where it is now (x = 10), which would turn both answers round, but still
    # behind where it will be (x = 13).
    positions[:, -1, 0] = 11.5
    np.testing.assert_array_equal(
        window_held(last, headings, positions, [nb], dt, THETA, MAX_CLOSING), [True, False]
    )


def test_the_held_window_takes_the_rollouts_heading_and_climb():
    # The candidate's held velocity is (v cos ψ, v sin ψ, w) at its final heading ψ: at
    # ψ = π it flies away from a neighbour ahead; with w it climbs towards one above.
    intent = np.array([[10.0, 0.0, 0.0]] * 4)
    nb = _nb([10.0, 0.0, 0.0], intent=intent)
    last = np.array([[2.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    positions = np.zeros((2, 4, 3))
    ok = window_held(last, np.array([0.0, math.pi]), positions, [nb], 1.0, THETA, MAX_CLOSING)
    np.testing.assert_array_equal(ok, [False, True])
    above = _nb([0.0, 0.0, 10.0], intent=np.array([[0.0, 0.0, 10.0]] * 4))
    climb = np.array([[0.0, 0.0, 0.4], [0.0, 0.0, 0.8]])
    ok = window_held(climb, np.zeros(2), positions, [above], 1.0, THETA, MAX_CLOSING)
    np.testing.assert_array_equal(ok, [True, False])


def test_a_one_step_intent_falls_back_on_the_neighbours_velocity():
    nb_moving = _nb([10.0, 0.0, 0.0], velocity=(2.0, 0.0, 0.0), intent=np.array([[10.0, 0.0, 0.0]]))
    last = np.array([[1.8, 0.0, 0.0]])
    positions = np.zeros((1, 1, 3))
    assert window_held(last, np.zeros(1), positions, [nb_moving], 1.0, THETA, MAX_CLOSING)[0]
    nb_still = _nb([10.0, 0.0, 0.0], intent=np.array([[10.0, 0.0, 0.0]]))
    assert not window_held(last, np.zeros(1), positions, [nb_still], 1.0, THETA, MAX_CLOSING)[0]


def test_the_held_window_reads_the_intent_only_as_far_as_the_rollout():
    # An intent longer than the rollout: its step T − 1, not its last, is where the
    # neighbour is at the rollout's end. Steps 1 m apart up to k = 3, then it stops.
    intent = np.array([[11.0, 0, 0], [12.0, 0, 0], [13.0, 0, 0], [13.0, 0, 0], [13.0, 0, 0]])
    nb = _nb([10.0, 0.0, 0.0], intent=intent)
    last = np.array([[0.9, 0.0, 0.0]])
    positions = np.zeros((1, 3, 3))  # T = 3: the neighbour at x = 13 moving at 1 m/s
    assert window_held(last, np.zeros(1), positions, [nb], 1.0, THETA, 0.5)[0]
    positions = np.zeros((1, 5, 3))  # T = 5: held still at x = 13
    assert not window_held(last, np.zeros(1), positions, [nb], 1.0, THETA, 0.5)[0]


@pytest.mark.parametrize("n_band", [0, 1, 3])
def test_no_neighbour_in_the_band_binds_nothing(n_band):
    first = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    far = [_nb([-100.0 - k, 0.0, 0.0]) for k in range(n_band)]  # all behind: moving away
    assert window_now(0.0, first, far, np.zeros(3), 1.0, THETA, MAX_CLOSING).all()


def test_the_window_is_exact_for_slow_vehicles_close_together():
    # Half a metre apart, closing at 0.6 m/s > 0.5: not kept (a distance floored anywhere
    # near a metre would halve that closing speed).
    rel = np.array([0.5, 0.0, 0.0])
    assert not window(np.array([[0.6, 0.1, 0.0]]), rel, np.array([0.0, 1.0, 0.0]), THETA, 0.5)[0]
    # Both slow (|vi|·|v_nb| ≈ 0.25): converging at 0.1 m/s at 11° to the neighbour's
    # velocity, not kept (a product floored near 1 would make the angle 75°).
    vi = np.array([[0.1, 0.5, 0.0]])
    assert not window(vi, np.array([10.0, 0.0, 0.0]), np.array([0.0, 0.5, 0.0]), THETA, 0.5)[0]


def test_a_velocity_parallel_to_the_neighbours_has_an_angle_despite_round_off():
    # For these vectors the rounded cosine is 1 + 2⁻⁵² (and −1 − 2⁻⁵² reversed): arccos
    # of it would be NaN, and NaN ≥ θ_safe false, so the window would refuse a velocity
    # it allows. Clipped, the angle is 0 (or π).
    nb_v = np.array([1.25, 1.65, 0.43])
    vi = 2.2 * nb_v[None]
    assert (vi @ nb_v)[0] / (np.linalg.norm(vi) * np.linalg.norm(nb_v)) > 1.0
    assert window(vi, nb_v, nb_v, 0.0, 10.0)[0]  # converging at 2.5 m/s, angle 0 ≥ 0
    assert window(-vi, -nb_v, nb_v, 1.0, 10.0)[0]  # at 6.8 m/s, angle π ≥ 1 rad


def test_a_two_step_intent_gives_the_neighbours_velocity_from_its_steps():
    # Steps 13 → 15 in dt = 1 s: 2 m/s, though it reports holding still now.
    nb = _nb([10.0, 0.0, 0.0], intent=np.array([[13.0, 0.0, 0.0], [15.0, 0.0, 0.0]]))
    last = np.array([[1.8, 0.0, 0.0]])
    positions = np.zeros((1, 2, 3))
    assert window_held(last, np.zeros(1), positions, [nb], 1.0, THETA, MAX_CLOSING)[0]


def test_a_neighbours_record_cannot_be_changed():
    # Every vehicle of the fleet reads the same records within a step.
    nb = _nb([10.0, 0.0, 0.0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        nb.holds = False
