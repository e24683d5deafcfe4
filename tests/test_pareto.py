"""The Pareto front (issue 16): constraint-domination, hypervolume, picks, the planners,
``auvfleet pareto`` and ``auvfleet run --plan``."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from auvfleet.planning.multiobjective import (
    MultiObjectiveFleetProblem,
    constraint_violation,
    parse_objectives,
)
from auvfleet.planning.optimizers import get_mo_optimizer, mo_available
from auvfleet.planning.pareto import (
    crowding_distance,
    dominance_matrix,
    dominates,
    hypervolume,
    knee_index,
    non_dominated,
    pick_index,
    reference_point,
    truncate_by_crowding,
)

# --- front utilities -------------------------------------------------------------------


def test_feasible_beats_infeasible_whatever_the_objectives():
    F = np.array([[10.0, 10.0], [1.0, 1.0], [2.0, 0.5]])
    cv = np.array([0.0, 0.5, 0.2])
    D = dominance_matrix(F, cv)
    # The feasible plan, worse on every objective, dominates both infeasible ones; of the
    # infeasible ones the smaller violation wins.
    assert D[0, 1] and D[0, 2] and D[2, 1]
    assert not D[1, 0] and not D[2, 0] and not D[1, 2]
    assert list(non_dominated(F, cv)) == [0]
    assert dominates(F[[0, 2]], cv[[0, 2]], F[[1, 1]], cv[[1, 1]]).tolist() == [True, True]


def test_equal_violation_falls_back_to_pareto_dominance():
    F = np.array([[1.0, 1.0], [2.0, 2.0], [0.5, 3.0]])
    cv = np.full(3, 3.07)
    assert sorted(non_dominated(F, cv)) == [0, 2]


def test_non_dominated_set_of_random_points():
    rng = np.random.default_rng(4)
    F = rng.random((200, 3))
    keep = non_dominated(F)
    D = dominance_matrix(F)
    assert not D[:, keep].any()  # nothing dominates a kept point
    dropped = np.setdiff1d(np.arange(200), keep)
    assert D[np.ix_(keep, dropped)].any(axis=0).all()  # every dropped one is dominated


def test_hypervolume_of_a_hand_computed_2d_front():
    F = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [3.5, 3.5]])  # the last is dominated
    # Staircase below (4, 4): 1·1 + 1·2 + 1·3 = 6.
    assert hypervolume(F, np.array([4.0, 4.0])) == pytest.approx(6.0)
    # Scaled by the box from the ideal (1, 1) to the reference: 6 / 9.
    assert hypervolume(F, np.array([4.0, 4.0]), ideal=np.array([1.0, 1.0])) == pytest.approx(
        6.0 / 9.0
    )
    # A point beyond the reference adds nothing.
    assert hypervolume(np.array([[5.0, 0.0]]), np.array([4.0, 4.0])) == 0.0
    assert reference_point(F[:3]).tolist() == pytest.approx([3.2, 3.2])


def test_crowding_distance_and_truncation_keep_the_extremes_and_the_spread():
    F = np.array([[0.0, 4.0], [1.0, 3.0], [1.1, 2.9], [2.0, 2.0], [4.0, 0.0]])
    cd = crowding_distance(F)
    assert np.isinf(cd[0]) and np.isinf(cd[4])
    # (1, 3) and (1.1, 2.9) crowd each other: one of them goes first.
    keep = truncate_by_crowding(F, 4)
    assert {0, 3, 4} <= set(keep) and len({1, 2} & set(keep)) == 1


def test_pick_rules():
    F = np.array([[0.0, 1.0], [0.2, 0.2], [1.0, 0.0]])
    J = np.array([5.0, 3.0, 1.0])
    names = ("length", "risk")
    assert knee_index(F) == 1
    assert pick_index("knee", F, names, J) == 1
    assert pick_index("min-length", F, names, J) == 0
    assert pick_index("min-risk", F, names, J) == 2
    assert pick_index("weighted", F, names, J) == 2
    with pytest.raises(ValueError, match="min-energy"):
        pick_index("min-energy", F, names, J)
    with pytest.raises(ValueError, match="unknown rule"):
        pick_index("best", F, names, J)


def test_objectives_are_parsed_and_checked():
    assert parse_objectives("length, energy,risk") == ("length", "energy", "risk")
    for bad, message in (("length,speed", "unknown objective 'speed'"), ("length", "two")):
        with pytest.raises(ValueError, match=message):
            parse_objectives(bad)


# --- the planners on the fleet problem ----------------------------------------------------


@pytest.fixture(scope="module")
def small_problem(small_scenario_text):
    from auvfleet.environment.build import build_environment
    from auvfleet.planning.problem import problem_from_scenario
    from auvfleet.scenario.load import parse_scenario

    scenario = parse_scenario(small_scenario_text).scenario
    return problem_from_scenario(scenario, build_environment(scenario))


def test_objectives_and_violation_decompose_j(small_problem):
    mo = MultiObjectiveFleetProblem(small_problem, "length,energy,smoothness,risk")
    X = np.random.default_rng(0).uniform(small_problem.lower, small_problem.upper, (6, mo.n_var))
    ev = mo.evaluate(X)
    terms, _ = small_problem.terms(X)
    s = small_problem.settings
    assert ev.F[:, 0] == pytest.approx(terms.length.sum(1))
    assert np.all(ev.cv >= 0) and ev.cv == pytest.approx(constraint_violation(terms))
    # J = L + E + S + risk + μ_V(1)·V with the scenario's unit weights.
    rebuilt = ev.F.sum(1) + s.penalty_factor(1.0) * s.mu_violation * ev.cv
    assert ev.J == pytest.approx(rebuilt)
    assert ev.J == pytest.approx(small_problem.evaluate(X, 1.0))
    assert mo.nfev == 6


@pytest.mark.parametrize("name", ["mo-imopso", "nsga2", "mopso-cd"])
def test_planners_spend_the_same_budget_and_return_a_non_dominated_front(small_problem, name):
    mo = MultiObjectiveFleetProblem(small_problem)
    planner = get_mo_optimizer(name, particles=12, iterations=6, seeding="channels")
    r = planner.solve(mo, np.random.default_rng(3))
    assert r.nfev == 12 * 7
    assert r.X.shape[0] == r.F.shape[0] >= 1 and r.F.shape[1] == 3
    assert not dominance_matrix(r.F, r.cv).any()
    # Its reported objectives are those of its decision vectors.
    again = mo.evaluate(r.X)
    assert again.F == pytest.approx(r.F) and again.cv == pytest.approx(r.cv)
    if name == "mo-imopso":  # one history entry per iteration, 0 … T
        assert r.history["best"].shape == (7,)
    # Same seed, same front.
    r2 = get_mo_optimizer(name, particles=12, iterations=6, seeding="channels").solve(
        mo, np.random.default_rng(3)
    )
    assert np.array_equal(r.F, r2.F)


def test_channel_seeded_start_is_the_same_for_every_planner(small_problem):
    firsts = {}
    for name in mo_available():
        mo = MultiObjectiveFleetProblem(small_problem)
        seen = []
        evaluate = mo.evaluate
        mo.evaluate = lambda X, _e=evaluate, _s=seen: (_s.append(np.array(X)), _e(X))[1]
        get_mo_optimizer(name, particles=10, iterations=1, seeding="channels").solve(
            mo, np.random.default_rng(11)
        )
        firsts[name] = seen[0]
    assert set(firsts) == {"mo-imopso", "nsga2", "mopso-cd"}
    for X in firsts.values():
        assert np.array_equal(X, firsts["mo-imopso"])


def test_mo_imopso_archive_stays_non_dominated_and_bounded(small_problem):
    mo = MultiObjectiveFleetProblem(small_problem, "length,energy")
    planner = get_mo_optimizer("mo-imopso", particles=20, iterations=15, archive_size=6)
    r = planner.solve(mo, np.random.default_rng(0))
    assert 1 <= r.X.shape[0] <= 6
    assert not dominance_matrix(r.F, r.cv).any()
    assert r.history["front_size"].max() <= 6


def test_untruncated_archive_is_the_non_dominated_set_of_everything_evaluated(small_problem):
    mo = MultiObjectiveFleetProblem(small_problem)
    seen = []
    evaluate = mo.evaluate

    def recording(X):
        ev = evaluate(X)
        seen.append((ev.F, ev.cv))
        return ev

    mo.evaluate = recording
    r = get_mo_optimizer("mo-imopso", particles=10, iterations=8, archive_size=1000).solve(
        mo, np.random.default_rng(5)
    )
    F = np.concatenate([f for f, _ in seen])
    cv = np.concatenate([c for _, c in seen])
    best = non_dominated(F, cv)
    assert sorted(map(tuple, F[best])) == sorted(map(tuple, r.F))


# --- the command line ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def pareto_out(tmp_path_factory, small_scenario_text):
    from auvfleet.cli import main

    tmp = tmp_path_factory.mktemp("pareto")
    scen = tmp / "small.toml"
    scen.write_text(small_scenario_text, encoding="utf-8")
    out = tmp / "out"
    code = main(
        [
            *("pareto", str(scen), "--out", str(out), "--particles", "30"),
            *("--iterations", "30", "--seed", "0", "--pick", "knee"),
        ]
    )
    return scen, out, code


@pytest.mark.slow
def test_pareto_cli_writes_the_front_and_its_plans(pareto_out):
    from auvfleet.planning.pareto import knee_index

    _, out, code = pareto_out
    doc = json.loads((out / "pareto.json").read_text())
    for key in (
        "scenario",
        "algorithm",
        "seed",
        "objectives",
        "reference_point",
        "hypervolume",
        "front",
    ):
        assert key in doc
    assert doc["algorithm"] == "mo-imopso" and doc["seed"] == 0
    assert doc["objectives"] == ["length", "energy", "risk"]
    front = doc["front"]
    feasible = [p["feasible"] for p in front]
    assert code == (0 if any(feasible) else 3)
    assert any(feasible)  # the small scene is easy at 30 × 30
    for k, point in enumerate(front):
        assert set(point) >= {"objectives", "feasible", "metrics", "paths"}
        plan = json.loads((out / "plans" / str(k) / "plan.json").read_text())
        assert plan["feasible"] == point["feasible"]
        assert plan["paths"] == point["paths"] and plan["metrics"] == point["metrics"]
        assert point["objectives"]["length"] == pytest.approx(plan["metrics"]["path_length"])
        assert point["objectives"]["energy"] == pytest.approx(plan["metrics"]["energy"])
    # The hypervolume is that of the feasible points against the stated reference point.
    F = np.array([[p["objectives"][o] for o in doc["objectives"]] for p in front])
    ok = np.array(feasible)
    assert doc["hypervolume"] == pytest.approx(hypervolume(F[ok], np.array(doc["reference_point"])))
    assert not dominance_matrix(F[ok]).any()
    # The knee among the feasible points, written as plan.json.
    knee = int(np.flatnonzero(ok)[knee_index(F[ok])])
    assert doc["picks"]["knee"] == knee
    top = json.loads((out / "plan.json").read_text())
    assert top["paths"] == front[knee]["paths"]
    with open(out / "pareto.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(front)
    assert [float(r["length"]) for r in rows] == pytest.approx(F[:, 0].tolist())
    assert "knee" in rows[knee]["picks"].split(";")
    assert (out / "pareto.png").stat().st_size > 10_000


@pytest.mark.slow
def test_run_flies_a_picked_plan(pareto_out, tmp_path, cli):
    scen, out, _ = pareto_out
    given = json.loads((out / "plan.json").read_text())
    res = cli("run", scen, "--plan", out / "plan.json", "--out", tmp_path / "run", "--no-figures")
    assert res.returncode in (0, 3), res.stderr
    result = json.loads((tmp_path / "run" / "result.json").read_text())
    # The plan flown is the one given, re-judged: same knots, same samples.
    for a, b in zip(result["plan"]["paths"], given["paths"], strict=True):
        assert a["auv"] == b["auv"]
        assert np.allclose(a["knots"], b["knots"]) and np.allclose(a["points"], b["points"])
    assert result["plan"]["feasible"] == given["feasible"]
    assert "mission" in result


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d["paths"].pop(), "are not the scenario"),
        (lambda d: d["paths"][0].update(auv="zz"), "are not the scenario"),
        (lambda d: d["paths"][0].update(knots=d["paths"][0]["knots"][:-1]), "knots of shape"),
        (lambda d: d["paths"][0]["points"][0].__setitem__(0, 50.0), "starts at"),
    ],
)
def test_run_with_a_plan_of_another_scenario_exits_2(tmp_path, cli, small_text, edit, message):
    from auvfleet.environment.build import build_environment
    from auvfleet.io.plan_export import write_plan_json
    from auvfleet.planning.plan import plan_fleet
    from auvfleet.scenario.load import parse_scenario

    scen = tmp_path / "small.toml"
    scen.write_text(small_text, encoding="utf-8")
    scenario = parse_scenario(small_text).scenario
    plan = plan_fleet(
        scenario,
        build_environment(scenario),
        algorithm="pso",
        params={"particles": 4, "iterations": 1},
    )
    doc = write_plan_json(tmp_path / "plan.json", plan, scenario)
    edit(doc)
    (tmp_path / "plan.json").write_text(json.dumps(doc))
    res = cli("run", scen, "--plan", tmp_path / "plan.json", "--out", tmp_path / "out")
    assert res.returncode == 2
    assert message in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out" / "result.json").exists()


def test_pareto_bad_arguments_exit_2(tmp_path, cli, small_text):
    scen = tmp_path / "small.toml"
    scen.write_text(small_text, encoding="utf-8")
    for args, message in (
        (["--algorithm", "ga"], "unknown multi-objective planner"),
        (["--objectives", "length,speed"], "unknown objective"),
        (["--pick", "min-risk", "--objectives", "length,energy"], "--pick"),
        (["--param", "archive_size=x"], "archive_size"),
    ):
        res = cli("pareto", scen, "--out", tmp_path / "out", *args)
        assert res.returncode == 2, args
        assert message in res.stderr
    assert not (tmp_path / "out").exists()
