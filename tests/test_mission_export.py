"""The mission's files: strict JSON with every key, exact CSVs, atomic writes.

:func:`synthetic_result` builds a small mission by hand (no simulator): two AUVs of the
conftest's small scenario ("a" and "b"), two moving obstacles, six steps; "b" arrives
early, "a" never does, and "a" hits "fish-1" once. The figure tests reuse it.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from auvfleet.io import mission_export
from auvfleet.io.mission_export import (
    METRIC_KEYS,
    active_rows,
    mission_document,
    write_obstacles_csv,
    write_result_json,
    write_trajectories_csv,
)
from auvfleet.io.plan_export import add_geo_positions
from auvfleet.mission.result import Collision, MissionResult, MissionTrace
from auvfleet.scenario.geo import GeoFrame, compass_heading_deg

#: Steps of the synthetic mission (T = STEPS + 1 samples), its time step [s].
STEPS = 6
DT = 10.0
#: Step at which "b" is first inactive (it arrived there).
B_ARRIVES = 4


def synthetic_result() -> MissionResult:
    """A hand-made mission in the small scenario's box (100 × 80 × 50 m)."""
    n_t = STEPS + 1
    t = DT * np.arange(n_t)
    starts = np.array([[5.0, 10.0, 30.0], [5.0, 30.0, 30.0]])
    goals = np.array([[95.0, 70.0, 30.0], [95.0, 50.0, 30.0]])
    # "a" makes 60 % of its way by the end; "b" reaches its goal at step B_ARRIVES.
    frac_a = np.linspace(0.0, 0.6, n_t)
    frac_b = np.minimum(np.arange(n_t) / B_ARRIVES, 1.0)
    positions = np.empty((n_t, 2, 3))
    positions[:, 0] = starts[0] + frac_a[:, None] * (goals[0] - starts[0])
    positions[:, 1] = starts[1] + frac_b[:, None] * (goals[1] - starts[1])
    positions[:, 0, 1] += 3.0 * np.sin(np.arange(n_t))  # a wiggle off the global path
    active = np.ones((n_t, 2), dtype=bool)
    active[B_ARRIVES:, 1] = False
    headings = np.column_stack(
        [np.full(n_t, np.arctan2(60.0, 90.0)), np.full(n_t, np.arctan2(20.0, 90.0))]
    )
    speeds = np.column_stack([np.full(n_t, 1.5), np.where(active[:, 1], 1.4, 0.0)])
    obstacle_positions = np.empty((n_t, 2, 3))
    obstacle_positions[:, 0] = np.column_stack(
        [np.full(n_t, 50.0), 20.0 + 5.0 * np.arange(n_t), np.full(n_t, 30.0)]
    )
    obstacle_positions[:, 1] = np.column_stack(
        [70.0 - 4.0 * np.arange(n_t), np.full(n_t, 60.0), np.full(n_t, 25.0)]
    )
    separation = np.linalg.norm(positions[:, 0] - positions[:, 1], axis=1)
    separation[~active.all(axis=1)] = np.inf  # one AUV under way: no pair
    clearance = np.column_stack([np.linspace(9.0, 2.0, n_t), np.linspace(12.0, 6.0, n_t)])
    d_safe_dynamic = speeds * 0.5 + 3.0
    segment = np.column_stack([np.arange(n_t) // 3, np.minimum(np.arange(n_t) // 2, 1)])
    trace = MissionTrace(
        t=t,
        positions=positions,
        headings=headings,
        speeds=speeds,
        active=active,
        obstacle_positions=obstacle_positions,
        separation=separation,
        clearance=clearance,
        d_safe_dynamic=d_safe_dynamic,
        segment=segment,
    )
    global_paths = [np.linspace(s, g, 20) for s, g in zip(starts, goals, strict=True)]
    return MissionResult(
        names=("a", "b"),
        obstacle_names=("fish-1", "fish-2"),
        global_paths=global_paths,
        executed_paths=[positions[:, 0].copy(), positions[: B_ARRIVES + 1, 1].copy()],
        executed_times=[t.copy(), t[: B_ARRIVES + 1].copy()],
        segmentation_points=[global_paths[0][[6, 12, 19]], global_paths[1][[9, 19]]],
        deviation_markers=[positions[[1, 2], 0].copy(), positions[[2], 1].copy()],
        trace=trace,
        reached={"a": False, "b": True},
        arrival_times={"a": None, "b": float(t[B_ARRIVES])},
        collisions=[
            Collision("a", "fish-1", "dynamic_obstacle", 30.0, tuple(positions[3, 0].tolist()))
        ],
        metrics={
            "min_clearance": -0.4,
            "min_altitude": np.float64(4.2),
            "min_separation": math.inf,  # written as null
            "max_deviation": 3.0,
            "mean_deviation": np.float32(1.25),
            "energy": 25.5,
            "energy_per_auv": np.array([15.0, 10.5]),
            "energy_matrix": [np.array([5.0, 5.0, 5.0]), [6.0, 4.5]],  # ragged rows
            "replans": np.int64(1),
            "recoveries": 1,
            "steps": STEPS,
            "sim_time": float(t[-1]),
            "wall_time": 0.25,
        },
        events=[
            {"t": 10.0, "auv": "b", "event": "segment", "detail": {"segment": 1}},
            {"t": 20.0, "auv": "b", "event": "replan", "detail": "blocked by fish-2"},
            {"t": 30.0, "auv": "a", "event": "recovery", "detail": {"clearance": -0.4}},
            {"t": 40.0, "auv": "b", "event": "arrived", "detail": None},
        ],
    )


def _plan_doc() -> dict:
    """A stand-in for plan.json's document, with a non-finite value to clean."""
    return {
        "format_version": 1,
        "scenario": "small",
        "algorithm": "imopso",
        "feasible": True,
        "validation": {"min_separation": math.inf, "min_clearance": 1.5},
    }


def _strict_loads(text: str):
    """json.loads that refuses NaN and Infinity."""

    def refuse(name):
        raise ValueError(f"non-strict JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def _read_csv(path: Path) -> list[list[str]]:
    with path.open(newline="", encoding="utf-8") as fh:
        return list(csv.reader(fh))


MISSION_KEYS = {
    "reached",
    "arrival_times",
    "collisions",
    *METRIC_KEYS,
    "success",
    "energy_per_auv",
    "events",
    "format_version",
}


# --- result.json -------------------------------------------------------------------------


def test_document_has_every_key_and_strict_types():
    result = synthetic_result()
    doc = mission_document(_plan_doc(), result)
    assert set(doc) == {"plan", "mission"}
    m = doc["mission"]
    assert MISSION_KEYS <= set(m)
    assert {
        "min_clearance",
        "min_altitude",
        "min_separation",
        "max_deviation",
        "mean_deviation",
        "energy",
        "energy_matrix",
        "replans",
        "recoveries",
        "steps",
        "sim_time",
        "wall_time",
    } <= set(m)
    assert m["format_version"] == mission_export.FORMAT_VERSION
    assert m["success"] is False  # "a" never arrived and hit an obstacle
    assert m["reached"] == {"a": False, "b": True}
    assert m["arrival_times"] == {"a": None, "b": 40.0}
    assert m["collisions"] == [
        {
            "auv": "a",
            "with": "fish-1",
            "kind": "dynamic_obstacle",
            "t": 30.0,
            "position": list(result.collisions[0].position),
        }
    ]
    assert m["min_separation"] is None  # inf in the metrics
    assert m["min_clearance"] == -0.4 and m["min_altitude"] == 4.2
    assert m["mean_deviation"] == 1.25 and isinstance(m["mean_deviation"], float)
    assert m["replans"] == 1 and type(m["replans"]) is int
    assert m["energy_matrix"] == [[5.0, 5.0, 5.0], [6.0, 4.5]]
    assert m["energy_per_auv"] == {"a": 15.0, "b": 10.5}
    assert m["steps"] == STEPS and m["sim_time"] == 60.0 and m["wall_time"] == 0.25
    assert [e["event"] for e in m["events"]] == ["segment", "replan", "recovery", "arrived"]
    assert doc["plan"]["validation"] == {"min_separation": None, "min_clearance": 1.5}
    # Plain types only: it serialises without NaN or Infinity.
    json.dumps(doc, allow_nan=False)


def test_document_nulls_missing_metrics_and_keeps_other_shapes():
    result = synthetic_result()
    result.metrics = {"energy_per_auv": {"a": 1.0, "b": math.nan}, "energy": math.nan}
    m = mission_document({}, result)["mission"]
    assert MISSION_KEYS <= set(m)
    assert all(m[k] is None for k in METRIC_KEYS)
    assert m["energy_per_auv"] == {"a": 1.0, "b": None}


def test_write_result_json_is_strict_and_atomic(tmp_path):
    result = synthetic_result()
    target = tmp_path / "result.json"
    doc = write_result_json(target, _plan_doc(), result)
    text = target.read_text(encoding="utf-8")
    assert "NaN" not in text and "Infinity" not in text
    assert _strict_loads(text) == doc
    assert MISSION_KEYS <= set(doc["mission"])
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]  # no temporary left


def test_success_when_all_arrive_without_collisions():
    result = synthetic_result()
    result.reached = {"a": True, "b": True}
    result.collisions = []
    m = mission_document({}, result)["mission"]
    assert m["success"] is True and m["collisions"] == []


# --- the CSV files -------------------------------------------------------------------------


def test_active_rows_adds_the_arrival_step():
    result = synthetic_result()
    rows = active_rows(result.trace.active)
    assert rows[:, 0].all()  # "a" is under way throughout
    assert rows[:, 1].tolist() == [True] * (B_ARRIVES + 1) + [False] * (STEPS - B_ARRIVES)
    # Inactive from the start: nothing; a gap in activity: the first step after it only.
    odd = np.array([[False], [True], [False], [False], [True], [False]])
    assert active_rows(odd)[:, 0].tolist() == [False, True, True, False, True, True]


def test_trajectories_csv_rows(tmp_path):
    result = synthetic_result()
    target = tmp_path / "trajectories.csv"
    write_trajectories_csv(target, result)
    rows = _read_csv(target)
    assert rows[0] == ["auv", "t", "x", "y", "z", "heading", "speed", "heading_deg"]
    body = rows[1:]
    n_a, n_b = STEPS + 1, B_ARRIVES + 1  # "b": its active steps and its arrival step
    assert len(body) == n_a + n_b
    assert [r[0] for r in body] == ["a"] * n_a + ["b"] * n_b
    assert all(len(r) == 8 for r in body)
    trace = result.trace
    for k, row in enumerate(body[:n_a]):
        assert float(row[1]) == pytest.approx(trace.t[k])
        np.testing.assert_allclose([float(v) for v in row[2:5]], trace.positions[k, 0], atol=1e-4)
        assert float(row[5]) == pytest.approx(trace.headings[k, 0], abs=1e-6)
        assert float(row[6]) == pytest.approx(trace.speeds[k, 0], abs=1e-4)
        # Compass: from north, clockwise, in [0, 360).
        compass = (90.0 - np.degrees(trace.headings[k, 0])) % 360.0
        assert 0.0 <= float(row[7]) < 360.0
        assert float(row[7]) == pytest.approx(compass, abs=1e-3)
    last_b = body[-1]
    assert float(last_b[1]) == B_ARRIVES * DT  # the arrival row
    np.testing.assert_allclose(
        [float(v) for v in last_b[2:5]], trace.positions[B_ARRIVES, 1], atol=1e-4
    )
    assert body[1][1] == "10.0000" and body[0][2] == "5.0000"  # the documented formats
    assert [p.name for p in tmp_path.iterdir()] == ["trajectories.csv"]


def test_trajectories_csv_non_finite_is_empty(tmp_path):
    result = synthetic_result()
    result.trace.headings[2, 0] = np.nan
    write_trajectories_csv(tmp_path / "t.csv", result)
    row = _read_csv(tmp_path / "t.csv")[3]  # header, then "a" at steps 0, 1, 2
    assert row[0] == "a" and row[5] == "" and row[7] == ""


def test_compass_heading_of_the_four_directions():
    # East (ψ = 0) is 90°, north 0°, west 270°, south 180°; the result is in [0, 360).
    psi = np.array([0.0, np.pi / 2, np.pi, -np.pi / 2, 2 * np.pi - 1e-15, -1e-12])
    got = compass_heading_deg(psi)
    np.testing.assert_allclose(got[:4], [90.0, 0.0, 270.0, 180.0], atol=1e-12)
    assert np.all((got >= 0.0) & (got < 360.0))


def test_trajectories_csv_of_a_geo_scenario_has_lat_lon_depth(tmp_path):
    result = synthetic_result()
    frame = GeoFrame(48.3, -123.2, z_surface=50.0)
    write_trajectories_csv(tmp_path / "t.csv", result, frame)
    rows = _read_csv(tmp_path / "t.csv")
    assert rows[0][-4:] == ["heading_deg", "lat", "lon", "depth"]
    body = [r for r in rows[1:] if r[0] == "a"]
    local = np.array([[float(v) for v in r[2:5]] for r in body])
    geo = np.array([[float(v) for v in r[8:11]] for r in body])
    np.testing.assert_allclose(geo[:, 2], 50.0 - local[:, 2], atol=1e-4)  # depth, down
    assert np.all(np.abs(geo[:, 0] - 48.3) < 0.01) and np.all(np.abs(geo[:, 1] + 123.2) < 0.01)
    # Back to local metres through the published degrees: within 1 cm.
    back = frame.points_local(geo)
    np.testing.assert_allclose(back, local, atol=0.01)


def test_obstacles_csv_rows(tmp_path):
    result = synthetic_result()
    target = tmp_path / "obstacles.csv"
    write_obstacles_csv(target, result)
    rows = _read_csv(target)
    assert rows[0] == ["obstacle", "t", "x", "y", "z"]
    body = rows[1:]
    n_t = STEPS + 1
    assert len(body) == 2 * n_t
    assert [r[0] for r in body] == ["fish-1"] * n_t + ["fish-2"] * n_t
    for j in range(2):
        for k in range(n_t):
            row = body[j * n_t + k]
            assert float(row[1]) == pytest.approx(result.trace.t[k])
            np.testing.assert_allclose(
                [float(v) for v in row[2:]], result.trace.obstacle_positions[k, j], atol=1e-4
            )
    assert [p.name for p in tmp_path.iterdir()] == ["obstacles.csv"]


def test_no_obstacles_gives_the_header_alone(tmp_path):
    result = synthetic_result()
    result.obstacle_names = ()
    result.trace.obstacle_positions = np.empty((STEPS + 1, 0, 3))
    write_obstacles_csv(tmp_path / "o.csv", result)
    assert _read_csv(tmp_path / "o.csv") == [["obstacle", "t", "x", "y", "z"]]


def test_bad_trace_raises_and_writes_nothing(tmp_path):
    result = synthetic_result()
    result.trace.speeds = result.trace.speeds[:-1]
    with pytest.raises(ValueError, match="speeds has shape"):
        write_trajectories_csv(tmp_path / "t.csv", result)
    result = synthetic_result()
    result.obstacle_names = ("fish-1",)
    with pytest.raises(ValueError, match="obstacle_positions has shape"):
        write_obstacles_csv(tmp_path / "o.csv", result)
    assert list(tmp_path.iterdir()) == []


# --- atomic writes -------------------------------------------------------------------------

WRITERS = {
    "result.json": lambda path, result: write_result_json(path, _plan_doc(), result),
    "trajectories.csv": write_trajectories_csv,
    "obstacles.csv": write_obstacles_csv,
}


@pytest.mark.parametrize("name", list(WRITERS))
def test_failure_mid_write_leaves_no_half_file(name, tmp_path, monkeypatch):
    result = synthetic_result()
    fresh = tmp_path / name
    old = tmp_path / f"old-{name}"
    old.write_text("previous\n", encoding="utf-8")

    def broken_write_text(self, text, *args, **kwargs):
        with open(self, "w", encoding="utf-8") as fh:
            fh.write(text[: len(text) // 2])  # half the file, then the disk fills up
        raise OSError("disk full")

    monkeypatch.setattr(Path, "write_text", broken_write_text)
    for target in (fresh, old):
        with pytest.raises(OSError, match="disk full"):
            WRITERS[name](target, result)
    monkeypatch.undo()
    assert not fresh.exists()  # nothing at the target
    assert old.read_text(encoding="utf-8") == "previous\n"  # the old file untouched
    assert [p.name for p in tmp_path.iterdir()] == [old.name]  # no temporary left


def test_unserialisable_event_writes_nothing(tmp_path):
    result = synthetic_result()
    result.events.append({"t": 50.0, "auv": "a", "event": "replan", "detail": object()})
    with pytest.raises(TypeError):
        write_result_json(tmp_path / "result.json", {}, result)
    assert list(tmp_path.iterdir()) == []


def test_obstacles_csv_and_collisions_of_a_geo_scenario_carry_lat_lon_depth(tmp_path):
    result = synthetic_result()
    frame = GeoFrame(48.3, -123.2, z_surface=50.0)
    write_obstacles_csv(tmp_path / "o.csv", result, frame)
    rows = _read_csv(tmp_path / "o.csv")
    assert rows[0] == ["obstacle", "t", "x", "y", "z", "lat", "lon", "depth"]
    local = np.array([[float(v) for v in r[2:5]] for r in rows[1:]])
    geo = np.array([[float(v) for v in r[5:8]] for r in rows[1:]])
    np.testing.assert_allclose(frame.points_local(geo), local, atol=0.01)
    # result.json's collisions: the validator's local position and its lat/lon/depth.
    records = [{"position": [120.0, -40.0, 12.0]}, {"position": [0.0, 0.0, 50.0]}]
    add_geo_positions(records, {"origin": [48.3, -123.2], "z_surface": 50.0})
    assert records[1]["position_geo"] == [48.3, -123.2, 0.0]
    back = frame.points_local([records[0]["position_geo"]])[0]
    np.testing.assert_allclose(back, [120.0, -40.0, 12.0], atol=0.01)
    plain = [{"position": [1.0, 2.0, 3.0]}]
    add_geo_positions(plain, None)
    assert "position_geo" not in plain[0]
