"""Mission viewer benchmark: ``auvfleet view`` on the default mission, the page's size and
its slider-step redraw time in headless Chromium.

Run:  python benchmarks/bench_viewer.py [--repeats 5] [--folder DIR] [--steps 30]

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
   ``performance.now()`` around ``Plotly.animate`` of a frame and the next animation frame
   (target ≤ 100 ms, not asserted): median, min, max; and the load time until the scene
   and its frames are ready.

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
STEP_JS = """async (n) => {
    const gd = document.getElementById('auvfleet-mission');
    const names = gd._fullLayout.sliders[0].steps.map(s => s.args[0][0]);
    const out = [];
    for (let k = 0; k < n; k++) {
        const name = names[(k * 7 + 3) % names.length];
        const t0 = performance.now();
        await Plotly.animate(gd, [name], {mode: 'immediate',
            frame: {duration: 0, redraw: true}, transition: {duration: 0}});
        await new Promise(r => requestAnimationFrame(() => r()));
        out.push(performance.now() - t0);
    }
    return out;
}"""
READY_JS = """() => {
    const gd = document.getElementById('auvfleet-mission');
    return gd && gd._fullLayout && gd._fullLayout.scene && gd._transitionData
        && gd._transitionData._frames.length > 0;
}"""


def _cli() -> list[str]:
    # This interpreter's auvfleet (what `auvfleet` runs once installed).
    return [sys.executable, "-m", "auvfleet"]


def _stats(values: list[float], scale: float = 1.0, unit: str = "s", digits: int = 2) -> str:
    med, lo, hi = (scale * f(values) for f in (statistics.median, min, max))
    return f"{med:.{digits}f} {unit} (min {lo:.{digits}f}, max {hi:.{digits}f})"


def browser_timings(page_path: Path, steps: int) -> dict | None:
    """Load time [s] and slider-step redraw times [ms] in headless Chromium, or None."""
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
        redraw = page.evaluate(STEP_JS, steps)
        browser.close()
    return {"load_s": load_s, "redraw_ms": redraw}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--folder", type=Path, default=None)
    parser.add_argument("--steps", type=int, default=30)
    args = parser.parse_args()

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
        f"1-minute load average at the end: {load:.1f} (2 cores, shared).\n"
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
    if timings is not None:
        print(f"| page load to a ready scene, headless Chromium | {timings['load_s']:.1f} s | |")
        print(
            f"| slider-step redraw, headless Chromium ({len(timings['redraw_ms'])} steps) | "
            f"{_stats(timings['redraw_ms'], unit='ms', digits=0)} | ≤ 100 ms |"
        )
    print()
    print(
        json.dumps(
            {
                "view_s": walls,
                "build_s": builds,
                "size": size,
                "redraw_ms": None if timings is None else timings["redraw_ms"],
            }
        )
    )


if __name__ == "__main__":
    main()
