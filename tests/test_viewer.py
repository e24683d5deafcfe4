"""The mission viewer's page (``mission.html``, ``plan.html``) read back as plotly JSON.

The mission folder is written by the real writers (``environment.json`` / ``.npz`` of the
conftest's small scenario with a second moving obstacle, ``result.json``,
``trajectories.csv``, ``obstacles.csv``) from a hand-made mission of 400 steps of 0.5 s:
"a" flies a wavy line and never arrives, "b" arrives at step 250 and stays there, so the
slider's frames are decimated and an arrived AUV must stay where it stopped.
"""

from __future__ import annotations

import csv
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from auvfleet.environment.build import build_environment
from auvfleet.io.environment_export import write_environment_json, write_environment_npz
from auvfleet.io.mission_export import (
    write_obstacles_csv,
    write_result_json,
    write_trajectories_csv,
)
from auvfleet.io.result_folder import MISSION_FILES, FolderError, read_mission_folder
from auvfleet.mission.result import MissionResult, MissionTrace
from auvfleet.scenario.geo import document_frame
from auvfleet.scenario.load import parse_scenario
from auvfleet.viz.mission_html import (
    DIV_ID,
    MAX_FRAMES,
    MAX_SURFACE,
    frame_steps,
    mission_figure,
    view_folder,
)
from auvfleet.viz.viewer_parts import colourscale, frame_label

STEPS = 400
DT = 0.5
B_ARRIVES = 250
SECOND_OBSTACLE = """
[[dynamic.obstacles]]
name = "fish-2"
start = [80.0, 60.0, 25.0]
waypoints = [[20.0, 60.0, 25.0]]
"""
GEO = {"origin": [48.3, -123.4], "z_surface": 50.0}


def synthetic_mission() -> MissionResult:
    """The hand-made mission of the module docstring."""
    n_t = STEPS + 1
    t = DT * np.arange(n_t)
    starts = np.array([[5.0, 10.0, 30.0], [5.0, 30.0, 30.0]])
    goals = np.array([[95.0, 70.0, 30.0], [95.0, 50.0, 30.0]])
    frac_a = np.linspace(0.0, 0.8, n_t)
    frac_b = np.minimum(np.arange(n_t) / B_ARRIVES, 1.0)
    pos = np.empty((n_t, 2, 3))
    pos[:, 0] = starts[0] + frac_a[:, None] * (goals[0] - starts[0])
    pos[:, 1] = starts[1] + frac_b[:, None] * (goals[1] - starts[1])
    pos[:, 0, 2] += 2.0 * np.sin(0.05 * np.arange(n_t))
    active = np.ones((n_t, 2), dtype=bool)
    active[B_ARRIVES:, 1] = False
    speeds = np.column_stack([np.full(n_t, 1.5), np.where(active[:, 1], 1.4, 0.0)])
    headings = np.column_stack([np.full(n_t, 0.6), np.full(n_t, 0.2)])
    obstacles = np.empty((n_t, 2, 3))
    obstacles[:, 0] = np.column_stack(
        [np.full(n_t, 50.0), 20.0 + 0.1 * np.arange(n_t), np.full(n_t, 30.0)]
    )
    obstacles[:, 1] = np.column_stack(
        [80.0 - 0.1 * np.arange(n_t), np.full(n_t, 60.0), np.full(n_t, 25.0)]
    )
    trace = MissionTrace(
        t=t,
        positions=pos,
        headings=headings,
        speeds=speeds,
        active=active,
        obstacle_positions=obstacles,
        separation=np.linalg.norm(pos[:, 0] - pos[:, 1], axis=1),
        clearance=np.full((n_t, 2), 5.0),
        d_safe_dynamic=np.full((n_t, 2), 4.0),
        segment=np.zeros((n_t, 2), dtype=np.int64),
    )
    paths = [np.linspace(s, g, 30) for s, g in zip(starts, goals, strict=True)]
    return MissionResult(
        names=("a", "b"),
        obstacle_names=("fish-1", "fish-2"),
        global_paths=paths,
        executed_paths=[pos[:, 0].copy(), pos[: B_ARRIVES + 1, 1].copy()],
        executed_times=[t.copy(), t[: B_ARRIVES + 1].copy()],
        segmentation_points=[paths[0][[29]], paths[1][[29]]],
        deviation_markers=[np.zeros((0, 3)), np.zeros((0, 3))],
        trace=trace,
        reached={"a": False, "b": True},
        arrival_times={"a": None, "b": float(t[B_ARRIVES])},
        collisions=[],
        metrics={"energy": 10.0, "steps": STEPS, "sim_time": float(t[-1])},
        events=[],
    )


def plan_document(result: MissionResult, geo=None) -> dict:
    """The plan part of ``result.json``: the global paths of ``result`` at 1.5 m/s."""
    paths = []
    for name, pts in zip(result.names, result.global_paths, strict=True):
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        paths.append({"auv": name, "points": pts.tolist(), "t": (s / 1.5).tolist(), "speed": 1.5})
    return {
        "scenario": "small",
        "algorithm": "imopso",
        "seed": 0,
        "feasible": True,
        "z_surface": 50.0,
        "geo": geo,
        "paths": paths,
    }


def write_mission_folder(out: Path, scenario_text: str, geo=None) -> Path:
    """Write the files ``auvfleet run`` would for the synthetic mission into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    loaded = parse_scenario(scenario_text + SECOND_OBSTACLE)
    env = build_environment(loaded.scenario)
    write_environment_json(out / "environment.json", env, loaded.scenario)
    write_environment_npz(out / "environment.npz", env)
    result = synthetic_mission()
    frame = document_frame(geo)
    write_result_json(out / "result.json", plan_document(result, geo), result)
    write_trajectories_csv(out / "trajectories.csv", result, frame)
    write_obstacles_csv(out / "obstacles.csv", result, frame)
    return out


def figure_of_html(text: str) -> dict:
    """The plotly figure (data, layout) a viewer page draws, parsed from its
    ``Plotly.newPlot`` call, and the time bar's ``frames`` and ``label`` from the page's
    JSON element ``#auvfleet-steps`` (none in a page without a time bar)."""
    dec = json.JSONDecoder()

    def value_after(marker: str, start: int = 0) -> tuple[object, int]:
        i = text.index(marker, start) + len(marker)
        while text[i] in " \n\t,":
            i += 1
        return dec.raw_decode(text, i)

    data, end = value_after(f'Plotly.newPlot(                        "{DIV_ID}"')
    layout, end = value_after("", end)
    fig = {"data": data, "layout": layout, "frames": [], "label": None}
    marker = '<script type="application/json" id="auvfleet-steps">'
    if marker in text:
        steps, _ = value_after(marker)
        fig.update(steps)
    assert "Plotly.addFrames" not in text[end:]  # the time bar moves the traces, not plotly
    return fig


def read_csv_rows(path: Path, key: str) -> dict[str, list[dict[str, str]]]:
    """A CSV's rows grouped by ``key``, read with the csv module alone."""
    out: dict[str, list[dict[str, str]]] = {}
    with open(path, newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            out.setdefault(row[key], []).append(row)
    return out


def roles(fig: dict) -> dict[str, list[int]]:
    """Trace indices by their ``meta.role``."""
    out: dict[str, list[int]] = {}
    for i, trace in enumerate(fig["data"]):
        out.setdefault(trace["meta"]["role"], []).append(i)
    return out


@pytest.fixture(scope="module")
def mission_dir(tmp_path_factory, small_scenario_text) -> Path:
    return write_mission_folder(tmp_path_factory.mktemp("mission") / "out", small_scenario_text)


@pytest.fixture(scope="module")
def page(mission_dir) -> tuple[Path, dict]:
    """``mission.html`` of the synthetic mission, and its figure parsed back."""
    path = view_folder(mission_dir)
    return path, figure_of_html(path.read_text("utf-8"))


def test_view_writes_mission_html_with_plotly_embedded_and_small(page, mission_dir):
    path, _ = page
    assert path == mission_dir / "mission.html"
    text = path.read_text("utf-8")
    assert "plotly.js v" in text[:2000]  # the library itself, not a link to it
    assert re.findall(r"<script[^>]*\bsrc\s*=", text) == []  # opens offline
    assert re.findall(r"<link[^>]*\bhref\s*=", text) == []
    assert "<title>Mission of &#x27;small&#x27;" in text
    assert path.stat().st_size <= 10_000_000
    assert not [p for p in mission_dir.iterdir() if p.name.startswith(".")]  # no temp left


def test_trace_counts_legend_groups_and_hidden_currents(page):
    _, fig = page
    by = roles(fig)
    counts = {role: len(ix) for role, ix in by.items()}
    assert counts == {
        "seabed": 1, "solid": 2, "global": 2, "track": 2, "auv": 2,
        "obstacle-track": 2, "obstacle": 2, "current": 2,
    }  # fmt: skip
    data = fig["data"]
    assert [data[i]["meta"]["name"] for i in by["auv"]] == ["a", "b"]
    assert [data[i]["meta"]["name"] for i in by["obstacle"]] == ["fish-1", "fish-2"]
    for role in ("global", "track", "auv"):  # one legend entry toggles an AUV's traces
        assert [data[i]["legendgroup"] for i in by[role]] == ["a", "b"]
    assert [data[i].get("showlegend", True) for i in by["track"]] == [True, True]
    assert not any(data[i].get("showlegend", True) for i in by["global"] + by["auv"])
    assert all(data[i]["visible"] == "legendonly" for i in by["current"])
    # The current menu shows one layer at a time.
    [menu] = fig["layout"]["updatemenus"]
    assert [b["label"] for b in menu["buttons"]] == [
        "currents: hidden", "current, 40 m deep", "current, 10 m deep"
    ]  # fmt: skip
    assert menu["buttons"][1]["args"] == [{"visible": [True, "legendonly"]}, by["current"]]


def test_the_time_bar_has_its_script_and_no_plotly_slider(page):
    path, fig = page
    text = path.read_text("utf-8")
    # The steps' JSON stands before the plot's script, which runs the time bar after it.
    assert text.index('id="auvfleet-steps"') < text.index("Plotly.newPlot(")
    assert "gd.auvfleet = {" in text[text.index("Plotly.newPlot(") :]
    assert f"document.getElementById('{DIV_ID}')" in text  # the plot's id filled in
    assert "sliders" not in fig["layout"]
    assert fig["label"] == f" s  (a frame every {3 * DT:g} s)"


def test_seabed_is_decimated_and_coloured_by_depth(page, mission_dir):
    _, fig = page
    seabed = fig["data"][roles(fig)["seabed"][0]]
    npz = np.load(mission_dir / "environment.npz")
    ny, nx = npz["terrain_seabed"].shape
    assert (ny, nx) == (41, 51)  # small enough to draw at full resolution
    assert seabed["type"] == "mesh3d" and seabed["meta"]["shape"] == [ny, nx]
    z = np.asarray(seabed["z"]).reshape(ny, nx)
    np.testing.assert_allclose(z, npz["terrain_seabed"], atol=0.005)
    gx, gy = np.meshgrid(npz["terrain_x"], npz["terrain_y"])
    np.testing.assert_allclose(np.reshape(seabed["x"], (ny, nx)), gx, atol=0.005)
    np.testing.assert_allclose(np.reshape(seabed["y"], (ny, nx)), gy, atol=0.005)
    np.testing.assert_allclose(seabed["intensity"], 50.0 - z.ravel(), atol=0.05)
    assert seabed["colorbar"]["title"]["text"] == "depth [m]"
    # Two triangles per grid cell, every index a node.
    faces = np.column_stack([seabed["i"], seabed["j"], seabed["k"]])
    assert faces.shape == (2 * (ny - 1) * (nx - 1), 3) and faces.max() == ny * nx - 1
    # The solids stand on it: the cylinder's footprint is not raised into the seabed.
    cx, cy = 60.0, 40.0
    assert z[round(cy / 2), round(cx / 2)] < 40.0 - 5.0
    # A larger grid is taken every k-th node, its edges kept.
    steps = frame_steps(201, MAX_SURFACE)
    assert steps.size <= MAX_SURFACE and steps[0] == 0 and steps[-1] == 200


def test_frames_put_every_auv_and_obstacle_where_the_csv_files_say(page, mission_dir):
    _, fig = page
    frames = fig["frames"]
    by = roles(fig)
    traj = read_csv_rows(mission_dir / "trajectories.csv", "auv")
    obst = read_csv_rows(mission_dir / "obstacles.csv", "obstacle")
    times = [float(r["t"]) for r in obst["fish-1"]]
    assert len(times) == STEPS + 1
    # Decimated: every 3rd of the 401 samples (ceil(400 / 149)) and the last one.
    assert len(frames) <= MAX_FRAMES
    frame_t = [float(f["name"]) for f in frames]
    assert frame_t[0] == 0.0 and frame_t[-1] == times[-1]
    assert np.allclose(np.diff(frame_t)[:-1], 3 * DT)
    radius = {"fish-1": 3.0, "fish-2": 3.0}
    for f in frames:
        t = float(f["name"])
        assert f["traces"] == by["auv"] + by["obstacle"]
        drawn = dict(zip(by["auv"] + by["obstacle"], f["data"], strict=True))
        for i in by["auv"]:
            name = fig["data"][i]["meta"]["name"]
            rows = [r for r in traj[name] if float(r["t"]) <= t]
            row = rows[-1]  # the row at t, or the arrival row of an AUV that stopped
            if name == "a" or t <= B_ARRIVES * DT:
                assert float(row["t"]) == t
            got = [drawn[i][c][0] for c in "xyz"]
            assert got == [float(row[c]) for c in "xyz"], (name, t)
            assert drawn[i]["customdata"][0][0] == float(row["t"])
            assert drawn[i]["customdata"][0][2] == pytest.approx(float(row["speed"]))
        for i in by["obstacle"]:
            name = fig["data"][i]["meta"]["name"]
            row = next(r for r in obst[name] if float(r["t"]) == t)
            v = np.column_stack([drawn[i][c] for c in "xyz"])
            centre = np.array([float(row[c]) for c in "xyz"])
            np.testing.assert_allclose(v.mean(axis=0), centre, atol=0.01)
            np.testing.assert_allclose(np.linalg.norm(v - centre, axis=1), radius[name], atol=0.02)
    # The page opens at t = 0: the traces hold the first frame.
    for i, d in zip(by["auv"] + by["obstacle"], frames[0]["data"], strict=True):
        assert fig["data"][i]["x"] == d["x"]


def test_track_hover_shows_t_depth_speed_and_altitude(page, mission_dir):
    _, fig = page
    by = roles(fig)
    track = fig["data"][by["track"][0]]
    assert "altitude %{customdata[3]" in track["hovertemplate"]
    assert "lat" not in track["hovertemplate"]  # no [geo] origin
    rows = read_csv_rows(mission_dir / "trajectories.csv", "auv")["a"]
    assert len(track["x"]) == len(rows)  # 401 rows: below the track's decimation
    npz = np.load(mission_dir / "environment.npz")
    from scipy.interpolate import RegularGridInterpolator

    seabed = RegularGridInterpolator((npz["terrain_y"], npz["terrain_x"]), npz["terrain_seabed"])
    for k in (0, 137, 400):
        r = rows[k]
        x, y, z = (float(r[c]) for c in "xyz")
        t, depth, speed, altitude = track["customdata"][k]
        assert (t, speed) == (float(r["t"]), float(r["speed"]))
        assert depth == pytest.approx(50.0 - z, abs=1e-4)
        assert altitude == pytest.approx(z - seabed([[y, x]])[0], abs=1e-3)


def test_geo_scenario_shows_latitude_and_longitude(tmp_path, small_scenario_text):
    folder = write_mission_folder(tmp_path / "geo", small_scenario_text, geo=GEO)
    fig = figure_of_html(view_folder(folder).read_text("utf-8"))
    by = roles(fig)
    rows = read_csv_rows(folder / "trajectories.csv", "auv")["b"]
    track = fig["data"][by["track"][1]]
    assert "lat %{customdata[4]" in track["hovertemplate"]
    for k in (0, 100, B_ARRIVES):
        assert track["customdata"][k][4:] == pytest.approx(
            [float(rows[k]["lat"]), float(rows[k]["lon"])], abs=1e-5
        )
        assert track["customdata"][k][1] == pytest.approx(float(rows[k]["depth"]), abs=1e-4)
    seabed = fig["data"][by["seabed"][0]]
    assert "lat %{customdata[1]" in seabed["hovertemplate"]
    lat0, lon0 = seabed["customdata"][0][1:]
    assert (lat0, lon0) == pytest.approx(GEO["origin"], abs=1e-5)  # the corner x = y = 0


def test_view_of_a_plan_folder_writes_plan_html(tmp_path, mission_dir, cli):
    folder = tmp_path / "plan"
    folder.mkdir()
    plan = json.loads((mission_dir / "result.json").read_text("utf-8"))["plan"]
    (folder / "plan.json").write_text(json.dumps(plan), "utf-8")
    res = cli("view", folder)
    assert res.returncode == 0 and "plan.html shows the paths only" in res.stderr
    path = folder / "plan.html"
    fig = figure_of_html(path.read_text("utf-8"))
    assert fig["frames"] == []
    assert {role: len(ix) for role, ix in roles(fig).items()} == {"global": 2}
    assert "paths only" in fig["layout"]["title"]["text"]
    assert fig["data"][0]["x"][0] == plan["paths"][0]["points"][0][0]
    for name in ("environment.json", "environment.npz"):  # with the environment: the seabed
        shutil.copy(mission_dir / name, folder / name)
    fig = figure_of_html(view_folder(folder, tmp_path / "elsewhere" / "p.html").read_text("utf-8"))
    assert {role: len(ix) for role, ix in roles(fig).items()} == {
        "seabed": 1, "solid": 2, "global": 2, "current": 2
    }  # fmt: skip


@pytest.mark.parametrize("missing", MISSION_FILES[1:])
def test_a_folder_without_a_needed_file_is_one_line_naming_it(tmp_path, mission_dir, missing, cli):
    folder = tmp_path / "partial"
    shutil.copytree(mission_dir, folder)
    (folder / missing).unlink()
    (folder / "mission.html").unlink()
    with pytest.raises(FolderError, match=missing):
        read_mission_folder(folder)
    res = cli("view", folder)
    assert res.returncode == 2
    assert res.stderr.startswith(str(folder / missing)) and res.stderr.count("\n") == 1
    assert not (folder / "mission.html").exists()


def test_view_of_an_empty_or_bad_folder_exits_2(tmp_path, cli):
    res = cli("view", tmp_path)
    assert res.returncode == 2 and res.stderr.startswith(str(tmp_path / "plan.json"))
    res = cli("view", tmp_path / "nowhere")
    assert res.returncode == 2 and "not a directory" in res.stderr
    for name in MISSION_FILES:
        (tmp_path / name).write_text("", "utf-8")
    (tmp_path / "result.json").write_text("{not json", "utf-8")
    res = cli("view", tmp_path)
    assert res.returncode == 2 and res.stderr.startswith(str(tmp_path / "result.json"))
    assert "Traceback" not in res.stderr


def test_view_cli_writes_the_same_page_again(mission_dir, tmp_path, cli, page):
    res = cli("view", mission_dir, "--out", tmp_path / "again.html")
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().endswith(str(tmp_path / "again.html"))
    assert (tmp_path / "again.html").read_bytes() == page[0].read_bytes()


def test_frame_names_are_the_csv_times_and_unique():
    assert [frame_label(t) for t in (0.0, 0.25, 0.5, 12.0, 14516.25)] == [
        "0", "0.25", "0.5", "12", "14516.25"
    ]  # fmt: skip
    times = np.round(0.05 * np.arange(2000), 4)
    assert len({frame_label(t) for t in times}) == times.size


def test_frame_steps_decimate_evenly_and_keep_the_last():
    for n in range(1, 700):
        steps = frame_steps(n, 150)
        assert steps[0] == 0 and steps[-1] == n - 1 and steps.size <= 150
        assert steps.size == n or steps.size >= 75
    assert frame_steps(0).tolist() == []
    assert frame_steps(5, 150).tolist() == [0, 1, 2, 3, 4]
    steps = frame_steps(1000, 150)
    assert steps.size <= 150 and steps[-1] == 999
    assert set(np.diff(steps[:-1]).tolist()) == {7}


def test_mission_figure_of_the_folder_is_strict_json(mission_dir):
    fig = mission_figure(read_mission_folder(mission_dir))
    json.dumps(fig, allow_nan=False)  # what the page holds is strict JSON


def test_an_obstacle_too_small_to_see_also_gets_a_marker_where_the_csv_puts_it(mission_dir):
    data = read_mission_folder(mission_dir)
    for d in data.environment.doc["dynamic_obstacles"]:
        d["radius"] = 0.2  # under 100 m / 300: less than a pixel in the page
    fig = mission_figure(data)
    by = roles(fig)
    assert [fig["data"][i]["meta"]["name"] for i in by["obstacle-marker"]] == ["fish-1", "fish-2"]
    obst = read_csv_rows(mission_dir / "obstacles.csv", "obstacle")
    for f in fig["frames"][::10]:
        drawn = dict(zip(f["traces"], f["data"], strict=True))
        for i in by["obstacle-marker"]:
            name = fig["data"][i]["meta"]["name"]
            row = next(r for r in obst[name] if float(r["t"]) == float(f["name"]))
            assert [drawn[i][c][0] for c in "xyz"] == [float(row[c]) for c in "xyz"]
    # At its true size the sphere is still there.
    sphere = fig["data"][by["obstacle"][0]]
    assert sphere["meta"]["radius"] == 0.2


def test_a_viewer_that_fails_does_not_change_the_runs_outcome(tmp_path, monkeypatch, capsys):
    from auvfleet.cli.export import write_viewer
    from auvfleet.viz import mission_html

    def broken(folder, out=None):
        raise RuntimeError("no room on the device")

    monkeypatch.setattr(mission_html, "view_folder", broken)
    assert write_viewer(tmp_path) == []  # nothing written, nothing raised
    err = capsys.readouterr().err
    assert err == "note: mission.html not written: no room on the device\n"


@pytest.mark.parametrize("name", ["deep", "speed"])
def test_colourscales_are_cmoceans_colours(name):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import cmocean
    cmap = getattr(cmocean.cm, name)
    scale = colourscale(name, 16)
    assert [s for s, _ in scale] == pytest.approx(np.linspace(0.0, 1.0, 16).tolist())
    for s, colour in scale:
        want = "rgb({},{},{})".format(*(round(255 * c) for c in cmap(s)[:3]))
        assert colour == want, s
