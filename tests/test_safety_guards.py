"""Guards of the safety checks that a hand mutation test found unguarded (issue 15 point 5):
the validator's closest approach between grid times, a track a few centimetres below the
seabed, the validator's sampling refinement, the planning kernel's margins against the
reference, and an optimizer that spends less than its budget."""

from __future__ import annotations

import numpy as np
import pytest

import auvfleet.validation as validation
import auvfleet.validation.sampling as sampling
from auvfleet.environment.build import build_environment
from auvfleet.environment.currents import Vortex, as_gridded
from auvfleet.environment.obstacles import CylinderSolid
from auvfleet.planning import benchmark_functions as bf
from auvfleet.planning.objectives import FleetSettings, evaluate_reference
from auvfleet.planning.optimizers import PSO
from auvfleet.planning.problem import FleetPathProblem
from auvfleet.scenario.load import parse_scenario
from test_dwa_margins import SCENE
from test_planning_objectives import make_env, settings

# The flat open-water box of the DWA margin tests, with the AUV starting farther west.
FLAT = SCENE.replace("start = [40.0, 40.0, 25.0]", "start = [10.0, 40.0, 25.0]")
assert FLAT != SCENE

WALL = """
[[cuboids]]
name = "thin-wall"
corner = [61.3, 0.0]
size = [0.6, 80.0]
height = 45.0
"""


@pytest.fixture(scope="module")
def flat_env():
    return build_environment(parse_scenario(FLAT).scenario)


# --- the validator ---------------------------------------------------------------------------


def test_separation_is_the_closest_approach_between_grid_times(flat_env):
    # Two AUVs pass 0.5 m apart half way between two grid times, 20 m apart at both.
    t = np.array([0.0, 2.0])
    a = np.array([[40.0, 30.0, 25.0], [60.0, 30.0, 25.0]])
    b = np.array([[60.0, 30.5, 25.0], [40.0, 30.5, 25.0]])
    report = validation.validate_trajectories(
        flat_env, [(t, a), (t, b)], ["a", "b"], 5.0, time_step=2.0
    )
    assert report.time_step == 2.0
    assert report.min_separation == pytest.approx(0.5, abs=1e-9)
    (v,) = [v for v in report.violations if v.kind == "separation"]
    assert v.t == pytest.approx(1.0) and v.other == "b"
    assert not report.feasible


def test_a_track_a_few_centimetres_below_the_seabed_is_flagged(flat_env):
    assert float(flat_env.terrain.height(np.array([50.0, 40.0, 0.0]))) == pytest.approx(2.0)
    t = np.array([0.0, 10.0, 20.0])
    dip = np.array([[40.0, 40.0, 10.0], [50.0, 40.0, 1.97], [60.0, 40.0, 10.0]])
    report = validation.validate_trajectories(flat_env, [(t, dip)], ["a"], 5.0)
    assert report.min_altitude == pytest.approx(-0.03, abs=1e-6)
    assert "below_seabed" in report.counts()
    # 3 cm above is clear of the seabed (the check is on the sign, not a tolerance).
    clear = dip + np.array([0.0, 0.0, 0.06])
    report = validation.validate_trajectories(flat_env, [(t, clear)], ["a"], 5.0)
    assert "below_seabed" not in report.counts()


def test_sampling_refines_a_coarse_first_pass_to_the_spacing(monkeypatch):
    # A first pass three times too coarse: only the refinement brings the samples to
    # max_spacing.
    monkeypatch.setattr(sampling, "_FIRST_PASS_FRACTION", 3.0)
    spline = validation.path_spline([[0, 0, 20], [30, 10, 25], [31, 40, 22], [100, 50, 20]])
    for spacing in (0.5, 0.2, 1.3):
        _, points = validation.dense_samples(spline, spacing)
        gaps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        assert gaps.max() <= spacing
        assert gaps.max() > 0.5 * spacing  # not oversampled either


def test_a_thin_wall_between_coarse_samples_is_found(monkeypatch):
    monkeypatch.setattr(sampling, "_FIRST_PASS_FRACTION", 3.0)
    env = build_environment(parse_scenario(FLAT + WALL).scenario)
    line = np.array([[10.0, 40.0, 25.0], [43.3, 40.0, 25.0], [76.6, 40.0, 25.0], [110, 40, 25]])
    # The first pass alone (1.5 m apart from x = 10) has no sample in the wall.
    first = 10.0 + 1.5 * np.arange(68)
    assert not np.any((first >= 61.3) & (first <= 61.9))
    report = validation.validate_fleet(env, [line], [1.5], ["a"], 5.0)
    assert report.counts().get("inside_solid") == 1
    assert report.sample_spacing <= 0.5


# --- the planning kernel's margins ----------------------------------------------------------


def test_fused_matches_reference_with_nonzero_margins():
    env = make_env(
        background=(0.2, 0.1),
        cylinders=[CylinderSolid("c", (100.0, 50.0), 10.0, 50.0)],
        vortices=[Vortex((60.0, 40.0), 40.0, 15.0)],
        seabed=5.0,
    )
    env.current_field = as_gridded(env.current_field)
    base = {
        **settings(n_auvs=3).__dict__,
        "starts": np.array([[5, 5, 30], [5, 20, 30], [5, 35, 30.0]]),
        "goals": np.array([[195, 95, 30], [195, 80, 30], [195, 65, 30.0]]),
    }
    margins = {"altitude_margin": 1.5, "clearance_margin": 2.5, "separation_margin": 3.0}
    s = FleetSettings(**{**base, **margins})
    zero = FleetSettings(**base)
    problem = FleetPathProblem(env, s, n_knots=5, n_samples=80)
    X = np.random.default_rng(3).uniform(problem.lower, problem.upper, (20, problem.n_var))
    paths = problem.paths(X)
    fused, _ = problem.terms_of_paths(paths)
    ref = evaluate_reference(paths, env, s)
    for name, value in fused.as_dict().items():
        np.testing.assert_allclose(value, getattr(ref, name), rtol=1e-9, atol=1e-9, err_msg=name)
    # Each margin alone adds violations on this swarm, so the comparison tests each one.
    ref0 = evaluate_reference(paths, env, zero)
    for name in margins:
        one = FleetSettings(**{**base, name: margins[name]})
        p1 = FleetPathProblem(env, one, n_knots=5, n_samples=80)
        f1, _ = p1.terms_of_paths(paths)
        r1 = evaluate_reference(paths, env, one)
        field = "separation_violations" if name == "separation_margin" else "violations"
        more, fewer = getattr(r1, field), getattr(ref0, field)
        assert np.all(more >= fewer) and more.sum() > fewer.sum(), name
        for key, value in f1.as_dict().items():
            np.testing.assert_allclose(value, getattr(r1, key), rtol=1e-9, atol=1e-9, err_msg=key)


# --- the evaluation budget ------------------------------------------------------------------


def test_an_optimizer_that_under_spends_an_iteration_is_caught():
    class Idle(PSO):
        # Iteration 2 hands back iteration 1's swarm without evaluating anything.
        def _step(self, problem, rng, iteration):
            if iteration == 2:
                return self.kept
            self.kept = super()._step(problem, rng, iteration)
            return self.kept

    with pytest.raises(RuntimeError, match="evaluated 0 candidates in iteration 2"):
        Idle(particles=6, iterations=3).minimize(bf.Sphere(n_var=2), np.random.default_rng(0))


def test_an_optimizer_that_under_spends_its_initial_population_is_caught():
    class LazyStart(PSO):
        def _evaluate(self, X, progress):
            if progress == 0 and X.shape[0] == self.particles:
                return np.repeat(super()._evaluate(X[:1], progress), X.shape[0])
            return super()._evaluate(X, progress)

    with pytest.raises(RuntimeError, match="iteration 0"):
        LazyStart(particles=6, iterations=2).minimize(bf.Sphere(n_var=2), np.random.default_rng(0))
