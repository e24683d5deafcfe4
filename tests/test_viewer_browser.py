"""``mission.html`` in a real browser: headless Chromium driven by Playwright.

A real mission of the conftest's small scenario (small planning budget, 30 s of mission)
is flown by ``auvfleet run``, which writes ``mission.html``; the page is opened in the
system Chromium (the Debian package at ``/usr/bin/chromium``; Playwright's own browser
download is never used) and checked: no JavaScript error on the console, one marker per
AUV and one sphere per moving obstacle in the page's ``gd.data``; moving the time bar's
slider, playing and pausing put the drawn AUVs (with their hover values) and obstacles
where ``trajectories.csv`` / ``obstacles.csv`` say at that step's time, and so does
showing again an AUV hidden from the legend while the slider moved. A screenshot at the
slider's middle is saved in the test's ``tmp_path`` (``artefacts/mission-middle.png``),
and the slider-step redraw time measured in the page is printed
(``benchmarks/bench_viewer.py`` measures it on the default mission for
``benchmarks/RESULTS.md``).

Without Chromium or Playwright the browser tests skip, saying which is missing — unless
``AUVFLEET_REQUIRE_BROWSER=1`` (as ``.ci/run`` sets), when they fail.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import statistics
from pathlib import Path

import numpy as np
import pytest

from test_viewer import read_csv_rows

#: Chromium's switches: headless, no sandbox (root in a container), software rendering,
#: and nothing that would reach the network.
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
DIV_ID = "auvfleet-mission"
MISSION = "\n[mission]\nmax_duration = 30.0\n\n[planner]\nenforce_flyability = false\n"


def chromium_path() -> str | None:
    for candidate in (shutil.which("chromium"), "/usr/bin/chromium"):
        if candidate and Path(candidate).is_file():
            return candidate
    return None


def require_browser() -> str:
    """The Chromium executable; skip (or fail with AUVFLEET_REQUIRE_BROWSER=1) without
    Chromium or Playwright."""
    reason = None
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        reason = "Playwright for Python is not installed (pip install '.[dev]')"
    exe = chromium_path()
    if exe is None:
        reason = "no Chromium at /usr/bin/chromium (apt-get install -y chromium)"
    if reason is not None:
        if os.environ.get("AUVFLEET_REQUIRE_BROWSER") == "1":
            pytest.fail(f"AUVFLEET_REQUIRE_BROWSER=1 but {reason}")
        pytest.skip(reason)
    return exe


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, small_scenario_text) -> Path:
    """A folder written by ``auvfleet run`` of a short real mission."""
    from auvfleet.cli import main

    base = tmp_path_factory.mktemp("browser")
    scenario = base / "small.toml"
    scenario.write_text(small_scenario_text + MISSION, encoding="utf-8")
    out = base / "run"
    args = ["run", str(scenario), "--particles", "10", "--iterations", "5", "--out", str(out)]
    code = main(args)
    assert code in (0, 3)  # the verdict is not this test's concern; the files are
    return out


@pytest.fixture(scope="module")
def browser_page(run_dir):
    """The page of ``run_dir/mission.html`` loaded in headless Chromium, and the list of
    console errors and uncaught exceptions seen while it ran."""
    exe = require_browser()
    from playwright.sync_api import sync_playwright

    errors: list[str] = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS, headless=True)
        page = browser.new_page(viewport={"width": 1280, "height": 860})
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda exc: errors.append(f"uncaught: {exc}"))
        page.goto((run_dir / "mission.html").resolve().as_uri())
        page.wait_for_function(
            f"""() => {{
                const gd = document.getElementById({json.dumps(DIV_ID)});
                return gd && gd._fullLayout && gd._fullLayout.scene && gd.auvfleet
                    && gd.auvfleet.frames.length > 0;
            }}""",
            timeout=120_000,
        )
        page.wait_for_timeout(500)  # let the first WebGL frame draw
        yield page, errors
        browser.close()


def _roles(page) -> list[dict]:
    return page.evaluate(
        f"""() => document.getElementById({json.dumps(DIV_ID)}).data.map(
            (t, i) => ({{index: i, role: t.meta.role, name: t.meta.name}}))"""
    )


def _drawn(page, indices: list[int]) -> dict:
    """x, y, z (and customdata, what hover shows) of traces as the page holds them
    (``gd.data``) and as it draws them (``gd._fullData``)."""
    return page.evaluate(
        f"""(ix) => {{
            const gd = document.getElementById({json.dumps(DIV_ID)});
            const pick = (t) => ({{x: Array.from(t.x), y: Array.from(t.y), z: Array.from(t.z),
                                   customdata: t.customdata || null}});
            return {{data: ix.map(i => pick(gd.data[i])),
                     full: ix.map(i => pick(gd._fullData[i]))}};
        }}""",
        indices,
    )


def _step(page) -> tuple[int, float]:
    """The time bar's frame and its time [s]."""
    k, name = page.evaluate(
        f"""() => {{
            const viewer = document.getElementById({json.dumps(DIV_ID)}).auvfleet;
            return [viewer.frame, viewer.frames[viewer.frame].name];
        }}"""
    )
    return int(k), float(name)


def _click_slider(page, fraction: float) -> tuple[int, float]:
    """Click the time bar's slider at ``fraction`` of its length, as a user would; wait
    for the step to be drawn; the frame it landed on and that frame's time [s]."""
    page.evaluate(
        f"""() => {{
            const gd = document.getElementById({json.dumps(DIV_ID)});
            window.__stepped = false;
            gd.addEventListener('auvfleet-step', () => {{ window.__stepped = true; }},
                                {{once: true}});
        }}"""
    )
    rail = page.locator(".auvfleet-time input[type=range]").bounding_box()
    assert rail is not None
    page.mouse.click(rail["x"] + fraction * rail["width"], rail["y"] + rail["height"] / 2)
    page.wait_for_function("() => window.__stepped === true", timeout=30_000)
    return _step(page)


def _assert_at_csv_positions(page, run_dir, roles, t: float) -> None:
    """Every AUV marker (and its hover values) and every obstacle sphere where the CSV
    files put them at time ``t``, in ``gd.data`` and ``gd._fullData``."""
    auv_ix = [r["index"] for r in roles if r["role"] == "auv"]
    obs_ix = [r["index"] for r in roles if r["role"] == "obstacle"]
    traj = read_csv_rows(run_dir / "trajectories.csv", "auv")
    obst = read_csv_rows(run_dir / "obstacles.csv", "obstacle")
    drawn = _drawn(page, auv_ix + obs_ix)
    for source in ("data", "full"):
        for k, r in enumerate(roles[i] for i in auv_ix):
            rows = [row for row in traj[r["name"]] if float(row["t"]) <= t + 1e-9]
            want = [float(rows[-1][c]) for c in "xyz"]
            got = [drawn[source][k][c][0] for c in "xyz"]
            assert got == pytest.approx(want, abs=1e-9), (r["name"], t, source)
            hover_t, _, speed, _ = drawn[source][k]["customdata"][0]
            assert (hover_t, speed) == pytest.approx(
                (float(rows[-1]["t"]), float(rows[-1]["speed"])), abs=1e-5
            )
        for k, r in enumerate((roles[i] for i in obs_ix), start=len(auv_ix)):
            row = next(row for row in obst[r["name"]] if float(row["t"]) == t)
            sphere = np.column_stack([drawn[source][k][c] for c in "xyz"])
            centre = [float(row[c]) for c in "xyz"]
            np.testing.assert_allclose(sphere.mean(axis=0), centre, atol=0.01)


@pytest.mark.slow
def test_run_writes_mission_html_and_view_rewrites_it_the_same(run_dir, tmp_path, cli):
    page = run_dir / "mission.html"
    assert page.is_file() and 0 < page.stat().st_size <= 10_000_000
    res = cli("view", run_dir, "--out", tmp_path / "again.html")
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "again.html").read_bytes() == page.read_bytes()


@pytest.mark.slow
def test_page_shows_no_javascript_errors(browser_page):
    page, errors = browser_page
    page.wait_for_timeout(300)
    assert errors == []


@pytest.mark.slow
def test_page_holds_one_marker_per_auv_and_one_sphere_per_obstacle(browser_page, run_dir):
    page, _ = browser_page
    roles = _roles(page)
    result = json.loads((run_dir / "result.json").read_text("utf-8"))
    auvs = [p["auv"] for p in result["plan"]["paths"]]
    obstacles = list(read_csv_rows(run_dir / "obstacles.csv", "obstacle"))
    assert [r["name"] for r in roles if r["role"] == "auv"] == auvs == ["a", "b"]
    assert [r["name"] for r in roles if r["role"] == "track"] == auvs
    assert [r["name"] for r in roles if r["role"] == "obstacle"] == obstacles == ["fish-1"]
    assert sum(r["role"] == "seabed" for r in roles) == 1
    assert sum(r["role"] == "solid" for r in roles) == 2


@pytest.mark.slow
def test_moving_the_slider_moves_the_auvs_to_the_csv_positions(browser_page, run_dir, tmp_path):
    page, errors = browser_page
    roles = _roles(page)
    auv_ix = [r["index"] for r in roles if r["role"] == "auv"]
    before = _drawn(page, auv_ix)["full"]
    seen = set()
    for fraction in (0.7, 0.3, 0.5):
        step, t = _click_slider(page, fraction)
        seen.add(step)
        _assert_at_csv_positions(page, run_dir, roles, t)
        assert page.locator(".auvfleet-time span").inner_text().startswith(f"t = {t:g} s")
    assert len(seen) == 3 and 0 not in seen  # three different steps, none the first
    assert _drawn(page, auv_ix)["full"] != before
    # The slider stands at its middle now: the screenshot artefact.
    artefacts = tmp_path / "artefacts"
    artefacts.mkdir()
    shot = artefacts / "mission-middle.png"
    page.screenshot(path=str(shot))
    from matplotlib.image import imread

    image = imread(shot)
    assert image.shape[0] >= 800 and image[..., :3].reshape(-1, 3).std(axis=0).max() > 0.05
    print(f"\nscreenshot at the slider's middle (step {step}, t = {t} s): {shot}")
    assert errors == []


@pytest.mark.slow
def test_play_moves_everything_on_and_pause_stops_it(browser_page, run_dir):
    page, errors = browser_page
    roles = _roles(page)
    start, _ = _click_slider(page, 0.1)
    page.get_by_role("button", name="▶ play").click()
    page.wait_for_function(
        f"() => document.getElementById({json.dumps(DIV_ID)}).auvfleet.frame >= {start + 3}",
        timeout=60_000,
    )
    page.get_by_role("button", name="❚❚ pause").click()
    paused, t = _step(page)
    page.wait_for_timeout(500)
    assert _step(page) == (paused, t)  # stopped
    _assert_at_csv_positions(page, run_dir, roles, t)
    assert errors == []


@pytest.mark.slow
def test_an_auv_hidden_from_the_legend_comes_back_where_the_slider_stands(browser_page, run_dir):
    page, errors = browser_page
    roles = _roles(page)
    marker = next(r["index"] for r in roles if r["role"] == "auv" and r["name"] == "a")
    visible = f"() => document.getElementById({json.dumps(DIV_ID)})._fullData[{marker}].visible"
    entry = page.locator(".legend text.legendtext", has_text=re.compile(r"^a$")).bounding_box()
    assert entry is not None
    centre = (entry["x"] + entry["width"] / 2, entry["y"] + entry["height"] / 2)
    page.mouse.click(*centre)  # one legend entry toggles the AUV's traces
    page.wait_for_function(f"() => ({visible})() === 'legendonly'", timeout=30_000)
    _, t = _click_slider(page, 0.8)
    page.mouse.click(*centre)
    page.wait_for_function(f"() => ({visible})() === true", timeout=30_000)
    _assert_at_csv_positions(page, run_dir, roles, t)
    assert errors == []


@pytest.mark.slow
def test_hovering_an_auv_where_the_slider_put_it_shows_that_time(browser_page, run_dir):
    page, errors = browser_page
    roles = _roles(page)
    marker = next(r for r in roles if r["role"] == "auv")
    _, t = _click_slider(page, 0.6)
    # The marker's place on the screen: its data point through the scene's camera.
    x, y = page.evaluate(
        f"""(index) => {{
            const gd = document.getElementById({json.dumps(DIV_ID)});
            const scene = gd._fullLayout.scene._scene, trace = gd._fullData[index];
            const camera = scene.glplot.cameraParams, scale = scene.dataScale;
            const apply = (m, v) => [0, 1, 2, 3].map(
                i => [0, 1, 2, 3].reduce((sum, j) => sum + m[4 * j + i] * v[j], 0));
            const p = apply(camera.projection, apply(camera.view, apply(camera.model,
                [trace.x[0] * scale[0], trace.y[0] * scale[1], trace.z[0] * scale[2], 1])));
            const box = scene.container.getBoundingClientRect();
            return [box.left + (0.5 + 0.5 * p[0] / p[3]) * box.width,
                    box.top + (0.5 - 0.5 * p[1] / p[3]) * box.height];
        }}""",
        marker["index"],
    )
    page.mouse.move(x + 40, y + 40)
    page.mouse.move(x, y)
    page.wait_for_function("() => document.querySelector('.hovertext') !== null", timeout=30_000)
    label = page.locator(".hovertext").first.text_content()
    page.mouse.move(5, 5)
    rows = read_csv_rows(run_dir / "trajectories.csv", "auv")[marker["name"]]
    row = [r for r in rows if float(r["t"]) <= t + 1e-9][-1]
    assert label.startswith(marker["name"])
    assert f"t {float(row['t']):.1f} s" in label
    assert f"speed {float(row['speed']):.2f} m/s" in label and "altitude" in label
    assert errors == []


@pytest.mark.slow
def test_without_a_gpu_the_scene_is_drawn_without_multisampling(browser_page):
    page, errors = browser_page
    renderer, antialias = page.evaluate(
        f"""() => {{
            const gd = document.getElementById({json.dumps(DIV_ID)});
            const gl = gd._fullLayout.scene._scene.glplot.gl;
            const info = gl.getExtension('WEBGL_debug_renderer_info');
            return [gl.getParameter(info.UNMASKED_RENDERER_WEBGL),
                    gl.getContextAttributes().antialias];
        }}"""
    )
    assert "SwiftShader" in renderer  # headless Chromium draws WebGL in software
    assert antialias is False
    assert errors == []


@pytest.mark.slow
def test_slider_step_redraw_time_is_measured(browser_page):
    """A step as the slider takes it (``gd.auvfleet.show``) until the next animation
    frame, timed in the page; printed (``benchmarks/bench_viewer.py`` measures the same
    on the default mission)."""
    page, errors = browser_page
    times = page.evaluate(
        f"""async () => {{
            const viewer = document.getElementById({json.dumps(DIV_ID)}).auvfleet;
            const out = [];
            for (let k = 0; k < 15; k++) {{
                const t0 = performance.now();
                viewer.show((k * 7 + 3) % viewer.frames.length);
                await new Promise(r => requestAnimationFrame(() => r()));
                out.push(performance.now() - t0);
            }}
            return out;
        }}"""
    )
    assert len(times) == 15 and all(t > 0 for t in times)
    print(f"\nslider-step redraw in headless Chromium: median {statistics.median(times):.1f} ms")
    assert errors == []


def test_without_a_browser_the_tests_skip_or_with_require_browser_fail(monkeypatch):
    import test_viewer_browser as me

    monkeypatch.setattr(me, "chromium_path", lambda: None)
    monkeypatch.delenv("AUVFLEET_REQUIRE_BROWSER", raising=False)
    with pytest.raises(pytest.skip.Exception, match="no Chromium at /usr/bin/chromium"):
        me.require_browser()
    monkeypatch.setenv("AUVFLEET_REQUIRE_BROWSER", "1")
    with pytest.raises(pytest.fail.Exception, match="AUVFLEET_REQUIRE_BROWSER=1 but no Chromium"):
        me.require_browser()
