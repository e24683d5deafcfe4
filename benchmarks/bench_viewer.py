"""Mission viewer benchmark: ``auvfleet view`` on the default mission, the page's size and
its slider-step redraw time in headless Chromium.

Run:  python benchmarks/bench_viewer.py [--repeats 5] [--folder DIR] [--steps 30]
      python benchmarks/bench_viewer.py --page FILE [--steps 30]

1. Without ``--folder``, ``auvfleet run --out <tmp>`` flies the default mission first (in a
   fresh process, not timed here); with it, DIR is a folder ``auvfleet run`` wrote.
2. ``auvfleet view DIR --out <tmp>/mission.html`` in a fresh process, ``--repeats`` times:
   median, min and max wall time (imports included: what a user waits for). Target ≤ 5 s.
   The build alone (:func:`auvfleet.viz.mission_html.view_folder` in this process, after
   one warm-up call) is timed too.
3. The page's size (target ≤ 10 MB, 1 MB = 10⁶ bytes), of which plotly's embedded
   JavaScript, and the figure's frames and traces.
4. If Playwright and the system Chromium (``/usr/bin/chromium``) are there: the page is
   opened headless (software WebGL) and ``--steps`` slider steps are timed in the page,
   ``performance.now()`` around a step as the time bar's slider takes it
   (``gd.auvfleet.show``) and the next animation frame, as the browser test does (target
   ≤ 100 ms, not asserted): median, min, max. Then the same steps until WebGL has drawn
   them (a one-pixel ``readPixels`` waits for the GPU process), and the CPU time that
   Chromium's processes spend per step (their idle rate subtracted): the work a step
   costs, which the machine's load stretches less than wall time. And the load time until
   the scene and its time bar are ready.

``--page FILE`` times an existing page in the browser alone (no build): a page written
before the time bar (2026-12-22) steps by ``Plotly.animate`` of its frames, as its plotly
slider did, so old and new pages compare under the same conditions.

The machine is shared and noisy: the 1-minute load average is printed beside the figures.
Prints Markdown, with the date and the command line.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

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
STEP_JS = """async ([n, synced]) => {
    const gd = document.getElementById('auvfleet-mission');
    const viewer = gd.auvfleet;
    const names = viewer ? null : gd._transitionData._frames.map(f => f.name);
    const count = viewer ? viewer.frames.length : names.length;
    const out = [];
    for (let k = 0; k < n; k++) {
        const frame = (k * 7 + 3) % count;
        const t0 = performance.now();
        if (viewer) viewer.show(frame);
        else await Plotly.animate(gd, [names[frame]], {mode: 'immediate',
            frame: {duration: 0, redraw: true}, transition: {duration: 0}});
        if (synced) {
            const gl = gd._fullLayout.scene._scene.glplot.gl;
            gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
        }
        await new Promise(r => requestAnimationFrame(() => r()));
        out.push(performance.now() - t0);
    }
    return out;
}"""
READY_JS = """() => {
    const gd = document.getElementById('auvfleet-mission');
    return gd && gd._fullLayout && gd._fullLayout.scene && (gd.auvfleet
        || (gd._transitionData && gd._transitionData._frames.length > 0));
}"""


def _cli() -> list[str]:
    # This interpreter's auvfleet (what `auvfleet` runs once installed).
    return [sys.executable, "-m", "auvfleet"]


def _stats(values: list[float], scale: float = 1.0, unit: str = "s", digits: int = 2) -> str:
    med, lo, hi = (scale * f(values) for f in (statistics.median, min, max))
    return f"{med:.{digits}f} {unit} (min {lo:.{digits}f}, max {hi:.{digits}f})"


def _chromium_cpu_s() -> float:
    """CPU time [s] of this process's Chromium descendants (the browser Playwright runs)."""
    import psutil

    total = 0.0
    for proc in psutil.Process().children(recursive=True):
        try:
            if "chrom" in proc.name():
                cpu = proc.cpu_times()
                total += cpu.user + cpu.system
        except psutil.Error:  # a helper process that ended meanwhile
            pass
    return total


def _cpu_per_step_ms(page, steps: int) -> float:
    """Chromium's CPU time per slider step [ms], its idle rate (2 s without steps, the
    page's render loop and the compositor) subtracted."""
    c0, t0 = _chromium_cpu_s(), time.perf_counter()
    time.sleep(2.0)
    idle = (_chromium_cpu_s() - c0) / (time.perf_counter() - t0)
    c0, t0 = _chromium_cpu_s(), time.perf_counter()
    page.evaluate(STEP_JS, [steps, True])
    spent = _chromium_cpu_s() - c0 - idle * (time.perf_counter() - t0)
    return 1000.0 * spent / steps


def browser_timings(page_path: Path, steps: int) -> dict | None:
    """Load time [s], slider-step times [ms] (to the next animation frame, and until WebGL
    has drawn) and Chromium's CPU time per step [ms] in headless Chromium, or None."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        print("(no Playwright: browser timings skipped)", file=sys.stderr)
        return None
    exe = shutil.which("chromium") or "/usr/bin/chromium"
    if not Path(exe).is_file():
        print("(no Chromium: browser timings skipped)", file=sys.stderr)
        return None
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS, headless=True)
        page = browser.new_page(viewport={"width": 1280, "height": 860})
        start = time.perf_counter()
        page.goto(page_path.resolve().as_uri())
        page.wait_for_function(READY_JS, timeout=180_000)
        load_s = time.perf_counter() - start
        page.wait_for_timeout(500)
        redraw = page.evaluate(STEP_JS, [steps, False])
        drawn = page.evaluate(STEP_JS, [steps, True])
        cpu = _cpu_per_step_ms(page, steps)
        browser.close()
    return {"load_s": load_s, "redraw_ms": redraw, "drawn_ms": drawn, "cpu_ms": cpu}


def _browser_rows(timings: dict | None) -> None:
    if timings is None:
        return
    n = len(timings["redraw_ms"])
    print(f"| page load to a ready scene, headless Chromium | {timings['load_s']:.1f} s | |")
    print(
        f"| slider-step redraw, headless Chromium ({n} steps, to the next animation frame) | "
        f"{_stats(timings['redraw_ms'], unit='ms', digits=0)} | ≤ 100 ms |"
    )
    print(
        f"| the same until WebGL has drawn it (readPixels) | "
        f"{_stats(timings['drawn_ms'], unit='ms', digits=0)} | |"
    )
    print(f"| Chromium's CPU time per step, idle subtracted | {timings['cpu_ms']:.0f} ms | |")


def _time_page(page: Path, steps: int) -> None:
    """``--page``: the browser timings of an existing page alone."""
    load = os.getloadavg()[0]
    timings = browser_timings(page, steps)
    print(f"## Mission viewer, one page — {datetime.date.today().isoformat()}\n")
    print(
        f"Command: `python {shlex.join(sys.argv)}`. 1-minute load average before and after "
        f"the browser: {load:.1f}, {os.getloadavg()[0]:.1f} (2 cores, shared).\n"
    )
    print("| what | figure | target |")
    print("|---|---:|---:|")
    _browser_rows(timings)
    print()
    print(json.dumps(timings))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--folder", type=Path, default=None)
    parser.add_argument("--page", type=Path, default=None)
    parser.add_argument("--steps", type=int, default=30)
    args = parser.parse_args()
    if args.page is not None:
        _time_page(args.page, args.steps)
        return

    from auvfleet.viz.mission_html import view_folder

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        folder = args.folder
        if folder is None:
            folder = tmp / "run"
            res = subprocess.run([*_cli(), "run", "--out", str(folder)], capture_output=True)
            if not (folder / "result.json").is_file():
                sys.exit(f"auvfleet run failed:\n{res.stderr.decode()}")
        target = tmp / "mission.html"
        walls = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            res = subprocess.run(
                [*_cli(), "view", str(folder), "--out", str(target)], capture_output=True
            )
            walls.append(time.perf_counter() - start)
            if res.returncode != 0:
                sys.exit(f"auvfleet view failed:\n{res.stderr.decode()}")
        view_folder(folder, tmp / "warm.html")
        builds = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            view_folder(folder, tmp / "warm.html")
            builds.append(time.perf_counter() - start)
        size = target.stat().st_size
        from plotly.offline import get_plotlyjs

        js = len(get_plotlyjs().encode("utf-8"))
        text = target.read_text("utf-8")
        frames = text.count('"traces":[')
        load = os.getloadavg()[0]
        timings = browser_timings(target, args.steps)

    print(f"## Mission viewer — {datetime.date.today().isoformat()}\n")
    print(
        f"Command: `python {shlex.join(sys.argv)}`; folder: "
        f"{'auvfleet run (default mission)' if args.folder is None else args.folder}. "
        f"1-minute load average before and after the browser: {load:.1f}, "
        f"{os.getloadavg()[0]:.1f} (2 cores, shared).\n"
    )
    print("| what | figure | target |")
    print("|---|---:|---:|")
    print(
        f"| `auvfleet view` wall time, fresh process ({args.repeats} runs) | "
        f"{_stats(walls)} | ≤ 5 s |"
    )
    print(f"| the page's build and write alone, in process | {_stats(builds)} | |")
    print(
        f"| `mission.html` size | {size / 1e6:.2f} MB (plotly.js {js / 1e6:.2f} MB, "
        f"{frames} slider frames) | ≤ 10 MB |"
    )
    _browser_rows(timings)
    print()
    print(json.dumps({"view_s": walls, "build_s": builds, "size": size, **(timings or {})}))


if __name__ == "__main__":
    main()
