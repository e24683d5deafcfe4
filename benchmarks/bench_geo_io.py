"""Geo I/O benchmark: bathymetry and current files onto the local grid, environment.npz size.

Run:  python benchmarks/bench_geo_io.py [--repeats 5] [--only bathymetry,current,npz]

``--only`` takes one of ``bathymetry``, ``current``, ``npz``, repeated or as a comma list
(default: all three). Prints Markdown tables, with the date and the command line:

1. ``read_bathymetry``: a 2,000 × 2,000 GEBCO-layout NetCDF tile (lat 48–49° N, lon
   124–123° W, 1.8″ cells, int16 metres, zlib; a smooth synthetic seabed with land)
   resampled onto a 1,000 × 1,000-node local grid at 50 m spacing centred on the tile
   (50 km × 50 km, 12 km or more from every edge). Target ≤ 2 s.
2. ``read_current_file``: a CMEMS-layout file of 24 hourly times × 10 depths × 200 × 200
   (lat 48–49° N, lon 124–123° W, 0.005° cells, float32 ``uo``/``vo`` with NaN land,
   zlib), over a domain covering 90 % of the file's extent in x and in y. Target ≤ 2 s.
   Building ``LayeredCurrent(**result)`` from the result is timed separately.
3. ``auvfleet env default --out <tmp> --no-figures`` in a fresh process: the size of
   ``environment.npz`` (target ≤ 8 MB, 1 MB = 10⁶ bytes) and each array's dtype, shape
   and compressed size. The file is deterministic, so this runs once.

The input files are written once into a temporary folder (not timed as part of the reads).
Each timing is the median, min and max of ``--repeats`` calls, each from a fresh state:
the reader opens, reads and resamples the file anew (nothing is kept between calls but the
OS file cache). One untimed call first pays the one-time imports (xarray, netCDF4,
pymap3d); its time is reported as "first call".
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

from auvfleet.scenario.geo import GeoFrame, metres_per_degree

SECTIONS = ("bathymetry", "current", "npz")

# The tile / file area: lat 48–49° N, lon 124–123° W.
LAT_RANGE = (48.0, 49.0)
LON_RANGE = (-124.0, -123.0)
Z_SURFACE = 250.0  # [m] the sea surface, as in the salish-sea scenario: depth = 250 − z
Z_MIN = 0.0  # [m] the domain's floor: 250 m below the surface

BATHY_CELLS = 2000  # per axis: 1/2000° = 1.8″
BATHY_NODES = 1000  # local grid nodes per axis
BATHY_SPACING = 50.0  # [m] local grid spacing

CURRENT_SHAPE = (24, 10, 200, 200)  # time, depth, lat, lon
CURRENT_DEPTHS = (0.5, 5.0, 10.0, 20.0, 30.0, 50.0, 75.0, 100.0, 150.0, 200.0)  # [m]
CURRENT_COVER = 0.9  # fraction of the file's extent the domain spans, in x and in y


# ---------------------------------------------------------------------------------------
# Helpers


def _sections(values: list[str] | None) -> list[str]:
    if not values:
        return list(SECTIONS)
    chosen = []
    for value in values:
        for name in value.split(","):
            name = name.strip().lower()
            if not name:
                continue
            if name not in SECTIONS:
                raise SystemExit(f"--only: unknown section {name!r} (use {', '.join(SECTIONS)})")
            if name not in chosen:
                chosen.append(name)
    return [s for s in SECTIONS if s in chosen]


def _timed(fn):
    gc.collect()
    start = time.perf_counter()
    result = fn()
    return time.perf_counter() - start, result


def _fmt(seconds: float) -> str:
    return f"{seconds * 1e3:.0f} ms" if seconds < 1.0 else f"{seconds:.2f} s"


def _row(label: str, times: list[float], first: float | None, target: float | None) -> str:
    med = statistics.median(times)
    verdict = "" if target is None else f"≤ {target:g} s: {'met' if med <= target else 'MISSED'}"
    return (
        f"| {label} | {_fmt(med)} | {_fmt(min(times))} | {_fmt(max(times))} | "
        f"{'' if first is None else _fmt(first)} | {verdict} |"
    )


def _bytes(n: int) -> str:
    return f"{n / 1e6:.2f} MB" if n >= 100_000 else f"{n / 1e3:.1f} kB"


TABLE_HEAD = "| what | median | min | max | first call | target |\n|---|---:|---:|---:|---:|---|"


def _centred_frame(half_x: float, half_y: float) -> GeoFrame:
    """The frame whose (x, y) ∈ [0, 2·half_x] × [0, 2·half_y] is centred on the area."""
    lat_c, lon_c = 0.5 * sum(LAT_RANGE), 0.5 * sum(LON_RANGE)
    m_lat, m_lon = metres_per_degree(lat_c)
    return GeoFrame(lat_c - half_y / m_lat, lon_c - half_x / m_lon, z_surface=Z_SURFACE)


# ---------------------------------------------------------------------------------------
# 1. Bathymetry


def _synthetic_elevation(lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
    """A smooth seabed [m, positive up, whole metres] with a coast to the north and islands.

    From about −400 m in the south-west to land along the north and north-east, with
    ridges, two islands and a shallow bank; over the benchmark's grid about 20 % is land
    and 10 % deeper than the domain's floor. Whole metres, so the GEBCO writer stores it as
    int16 as GEBCO does.
    """
    s = (lat[:, None] - LAT_RANGE[0]) / (LAT_RANGE[1] - LAT_RANGE[0])  # 0 south … 1 north
    w = (lon[None, :] - LON_RANGE[0]) / (LON_RANGE[1] - LON_RANGE[0])  # 0 west … 1 east
    e = -330.0 + 380.0 * s**2 + 200.0 * w * s
    e = e + 90.0 * np.sin(2.0 * np.pi * 2.5 * w) * np.cos(2.0 * np.pi * 1.5 * s)
    e = e + 600.0 * np.exp(-((w - 0.62) ** 2 + (s - 0.52) ** 2) / 0.004)  # island
    e = e + 450.0 * np.exp(-((w - 0.35) ** 2) / 0.002 - (s - 0.40) ** 2 / 0.006)  # island
    e = e + 250.0 * np.exp(-((w - 0.45) ** 2 + (s - 0.65) ** 2) / 0.01)  # bank
    return np.round(e)


def bench_bathymetry(folder: Path, repeats: int) -> list[str]:
    from auvfleet.scenario.bathymetry import read_bathymetry, write_gebco_netcdf

    step = (LAT_RANGE[1] - LAT_RANGE[0]) / BATHY_CELLS
    lat = LAT_RANGE[0] + (np.arange(BATHY_CELLS) + 0.5) * step
    lon = LON_RANGE[0] + (np.arange(BATHY_CELLS) + 0.5) * step
    path = folder / "tile-gebco.nc"
    write_time, _ = _timed(
        lambda: write_gebco_netcdf(
            path,
            lat,
            lon,
            _synthetic_elevation(lat, lon),
            title="bench_geo_io synthetic GEBCO tile",
            source="synthetic (benchmarks/bench_geo_io.py)",
        )
    )
    span = (BATHY_NODES - 1) * BATHY_SPACING
    frame = _centred_frame(0.5 * span, 0.5 * span)
    x = np.arange(BATHY_NODES) * BATHY_SPACING
    y = np.arange(BATHY_NODES) * BATHY_SPACING

    def read():
        return read_bathymetry(path, frame, x, y, z_min=Z_MIN)

    first, z = _timed(read)
    times = []
    for _ in range(repeats):
        t, z = _timed(read)
        times.append(t)
    assert z.shape == (BATHY_NODES, BATHY_NODES), z.shape
    land = float(np.mean(z >= Z_SURFACE))
    floor = float(np.mean(z <= Z_MIN))
    nodes = f"{BATHY_NODES:,} × {BATHY_NODES:,}"
    return [
        f"### Bathymetry: {BATHY_CELLS:,} × {BATHY_CELLS:,} GEBCO tile → {nodes} local grid",
        "",
        f"Tile: lat {LAT_RANGE[0]:g}–{LAT_RANGE[1]:g}, lon {LON_RANGE[0]:g}–{LON_RANGE[1]:g}, "
        f"{step * 3600:.1f}″ cells, {path.stat().st_size / 1e6:.1f} MB (made, written in "
        f"{write_time:.2f} s). Grid: {BATHY_SPACING:g} m spacing ({span / 1e3:.2f} km square) "
        f"from origin ({frame.lat0:.4f}, {frame.lon0:.4f}); result: {100 * land:.0f} % land "
        f"(z = z_surface), {100 * floor:.0f} % clamped to z_min.",
        "",
        TABLE_HEAD,
        _row("`read_bathymetry` (open, read, resample, map to z)", times, first, 2.0),
    ]


# ---------------------------------------------------------------------------------------
# 2. Current file


def _synthetic_current(
    hours: np.ndarray, depth: np.ndarray, lat: np.ndarray, lon: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """An M2 tidal ebb and flood, weaker with depth, NaN on an island and below a shelf."""
    s = ((lat - LAT_RANGE[0]) / (LAT_RANGE[1] - LAT_RANGE[0]))[None, None, :, None]
    w = ((lon - LON_RANGE[0]) / (LON_RANGE[1] - LON_RANGE[0]))[None, None, None, :]
    phase = (2.0 * np.pi * hours / 12.42)[:, None, None, None]
    decay = np.exp(-depth / 120.0)[None, :, None, None]
    amp = 0.5 * decay * (1.0 + 0.3 * np.sin(2.0 * np.pi * (w + 0.5 * s)))
    uo = amp * np.cos(phase) + 0.05 * np.sin(2.0 * np.pi * s) * decay
    vo = 0.4 * amp * np.cos(phase + 0.7) * np.cos(2.0 * np.pi * w)
    island = ((w - 0.62) ** 2 + (s - 0.52) ** 2) < 0.003
    shelf = (s > 0.85) & (depth[None, :, None, None] > 40.0)  # the seabed above 40 m
    land = np.broadcast_to(island | shelf, uo.shape)
    uo = np.where(land, np.nan, uo)
    vo = np.where(land, np.nan, vo)
    return uo, vo


def bench_current(folder: Path, repeats: int) -> list[str]:
    from auvfleet.environment.currents import LayeredCurrent
    from auvfleet.scenario.current_file import read_current_file, write_cmems_netcdf

    nt, nl, n_lat, n_lon = CURRENT_SHAPE
    assert len(CURRENT_DEPTHS) == nl
    step_lat = (LAT_RANGE[1] - LAT_RANGE[0]) / n_lat
    step_lon = (LON_RANGE[1] - LON_RANGE[0]) / n_lon
    lat = LAT_RANGE[0] + (np.arange(n_lat) + 0.5) * step_lat
    lon = LON_RANGE[0] + (np.arange(n_lon) + 0.5) * step_lon
    depth = np.asarray(CURRENT_DEPTHS)
    hours = np.arange(nt, dtype=np.float64)
    when = np.datetime64("2024-03-01T00:00:00") + np.arange(nt) * np.timedelta64(1, "h")
    path = folder / "current-cmems.nc"
    write_time, _ = _timed(
        lambda: write_cmems_netcdf(
            path,
            when,
            depth,
            lat,
            lon,
            *_synthetic_current(hours, depth, lat, lon),
            title="bench_geo_io synthetic CMEMS current",
            source="synthetic (benchmarks/bench_geo_io.py)",
        )
    )
    # The domain: CURRENT_COVER of the file's cell-centre extent, centred, in x and y.
    lat_c = 0.5 * sum(LAT_RANGE)
    m_lat, m_lon = metres_per_degree(lat_c)
    width = CURRENT_COVER * (lon[-1] - lon[0]) * m_lon
    height = CURRENT_COVER * (lat[-1] - lat[0]) * m_lat
    frame = _centred_frame(0.5 * width, 0.5 * height)
    x_range, y_range = (0.0, width), (0.0, height)

    def read():
        return read_current_file(path, frame, x_range, y_range)

    first, result = _timed(read)
    first_build, _ = _timed(lambda: LayeredCurrent(**result))
    read_times, build_times = [], []
    for _ in range(repeats):
        del result
        t_read, result = _timed(read)
        t_build, current = _timed(lambda: LayeredCurrent(**result))  # noqa: B023
        read_times.append(t_read)
        build_times.append(t_build)
        del current
    u = result["u"]
    assert u.shape[:2] == (nt, nl), u.shape
    grid = f"{u.shape[3]} × {u.shape[2]}"
    both = [r + b for r, b in zip(read_times, build_times, strict=True)]
    return [
        f"### Current file: CMEMS layout, {nt} times × {nl} depths × {n_lat} × {n_lon}",
        "",
        f"File: lat {LAT_RANGE[0]:g}–{LAT_RANGE[1]:g}, lon {LON_RANGE[0]:g}–{LON_RANGE[1]:g}, "
        f"{step_lat:g}° cells, hourly, {path.stat().st_size / 1e6:.1f} MB (made, written in "
        f"{write_time:.2f} s). Domain: {width / 1e3:.1f} km × {height / 1e3:.1f} km "
        f"({100 * CURRENT_COVER:.0f} % of the file's extent in x and y); result: {grid} "
        f"nodes × {u.shape[1]} layers × {u.shape[0]} times "
        f"({2 * u.nbytes / 1e6:.0f} MB of float64 u, v).",
        "",
        TABLE_HEAD,
        _row("`read_current_file` (open, read, resample)", read_times, first, 2.0),
        _row("`LayeredCurrent(**result)`", build_times, first_build, None),
        _row("both", both, None, None),
    ]


# ---------------------------------------------------------------------------------------
# 3. environment.npz


def bench_npz(folder: Path) -> list[str]:
    out = folder / "env-default"
    cmd = [sys.executable, "-m", "auvfleet", "env", "default", "--out", str(out), "--no-figures"]
    wall, res = _timed(lambda: subprocess.run(cmd, capture_output=True, text=True))
    if res.returncode != 0:
        raise SystemExit(f"auvfleet env failed ({res.returncode}): {res.stderr.strip()}")
    path = out / "environment.npz"
    size = path.stat().st_size
    with zipfile.ZipFile(path) as zf:
        compressed = {
            info.filename.removesuffix(".npy"): info.compress_size for info in zf.infolist()
        }
    lines = [
        "### `environment.npz` of the default scenario",
        "",
        f"`auvfleet env default --out <tmp> --no-figures` (fresh process, {wall:.1f} s): "
        f"**{size / 1e6:.2f} MB** ({size:,} bytes); target ≤ 8 MB: "
        f"{'met' if size <= 8e6 else 'MISSED'}.",
        "",
        "| array | dtype | shape | compressed |",
        "|---|---|---|---:|",
    ]
    with np.load(path) as npz:
        for name in npz.files:
            a = npz[name]
            shape = " × ".join(str(n) for n in a.shape)
            lines.append(f"| `{name}` | {a.dtype} | {shape} | {_bytes(compressed.get(name, 0))} |")
    return lines


# ---------------------------------------------------------------------------------------


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--only",
        action="append",
        metavar="SECTION",
        help=f"run only these ({', '.join(SECTIONS)}); repeatable or a comma list",
    )
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    sections = _sections(args.only)
    command = shlex.join(["python", *sys.argv])
    print(
        f"Geo I/O benchmark — {time.strftime('%Y-%m-%d %H:%M')}, `{command}`; median of "
        f"{args.repeats} runs; Python {platform.python_version()}, numpy {np.__version__}, "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
    )
    with tempfile.TemporaryDirectory(prefix="bench_geo_io-") as tmp:
        folder = Path(tmp)
        for section in sections:
            print()
            if section == "bathymetry":
                lines = bench_bathymetry(folder, args.repeats)
            elif section == "current":
                lines = bench_current(folder, args.repeats)
            else:
                lines = bench_npz(folder)
            print("\n".join(lines), flush=True)


if __name__ == "__main__":
    main()
