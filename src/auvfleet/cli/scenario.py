"""``auvfleet scenario``: print, list, validate, summarise or generate scenarios."""

from __future__ import annotations

import sys
from pathlib import Path

from auvfleet.cli.output import out_dir
from auvfleet.cli.status import EXIT_OK, UsageError
from auvfleet.scenario.load import (
    BUILTIN_SCENARIOS,
    LoadedScenario,
    ScenarioError,
    builtin_scenario_text,
    load_scenario,
)

__all__ = ["cmd_scenario", "describe_scenario", "load_checked"]


def load_checked(spec: str, *, seed: int | None = None) -> LoadedScenario:
    """:func:`~auvfleet.scenario.load_scenario` and the scene checks its environment build
    runs (:func:`~auvfleet.environment.build.check_loaded`, on the terrain of ``seed``), so
    that a start inside a solid or below the seabed is exit 2 before a command writes
    anything."""
    from auvfleet.environment.build import check_loaded

    loaded = load_scenario(spec)
    check_loaded(loaded, seed=seed)
    return loaded


def cmd_scenario(args) -> int:
    action = args.scenario_command
    if action == "default":
        sys.stdout.write(builtin_scenario_text("default"))
    elif action == "list":
        for name in BUILTIN_SCENARIOS:
            loaded = load_scenario(name, check=False)
            print(f"{name:12s} {loaded.scenario.description}")
    elif action == "validate":
        load_checked(args.file if Path(args.file).exists() else _missing(args.file))
        print("ok")
    elif action == "show":
        print(describe_scenario(load_checked(args.scenario)))
    elif action == "random":
        return _cmd_scenario_random(args)
    return EXIT_OK


def _option_int(option: str, text: str, what: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise UsageError(f"{option}: must be {what} (got {text!r})") from None


def _cmd_scenario_random(args) -> int:
    import math

    from auvfleet.environment.random_scenes import RandomSceneError, random_scenario, write_scene

    seed = _option_int("--seed", args.seed, "a non-negative integer")
    auvs = None
    if args.auvs is not None:
        auvs = _option_int("--auvs", args.auvs, "an integer from 2 to 10")
    size = None
    if args.size is not None:
        try:
            size = float(args.size)
        except ValueError:
            size = math.nan
        if not math.isfinite(size):
            raise UsageError(f"--size: must be a positive number of metres (got {args.size!r})")
    cap = None
    if args.max_current is not None:
        try:
            cap = float(args.max_current)
        except ValueError:
            raise UsageError(
                f"--max-current: must be a fraction of the cruise speed (got {args.max_current!r})"
            ) from None
    try:
        scene = random_scenario(seed, args.kind, auvs, size, cap)
    except RandomSceneError as exc:
        raise UsageError(f"--{exc.option}: {exc.problem}") from None
    written = write_scene(scene, out_dir(args.out))
    print(
        f"scenario       {scene.name}: {scene.kind}, {scene.size:g} m, {scene.auvs} AUVs"
        f" — {scene.command}"
    )
    for path in written:
        print(f"wrote          {path}")
    return EXIT_OK


def _missing(file: str) -> str:
    # `validate` takes a FILE; a built-in name is fine too, a missing path is not.
    if file in BUILTIN_SCENARIOS:
        return file
    raise ScenarioError([f"FILE: no such file {file!r}"])


def describe_scenario(loaded: LoadedScenario) -> str:
    """A readable, multi-line summary of a scenario."""
    s = loaded.scenario
    d = s.domain
    lines = [
        f"scenario   {s.name}  ({loaded.source})",
    ]
    if s.description:
        lines.append(f"           {s.description}")
    lines += [
        f"seed       {s.seed}",
        f"domain     x {d.x[0]:g}..{d.x[1]:g} m, y {d.y[0]:g}..{d.y[1]:g} m, "
        f"z {d.z[0]:g}..{d.z[1]:g} m (surface at z = {d.z[1]:g} m)",
    ]
    if s.geo is not None:
        lat, lon = s.geo.origin
        ns, ew = ("N" if lat >= 0 else "S"), ("E" if 0 <= lon <= 180 else "W")
        lon_abs = abs(lon) if lon <= 180 else 360.0 - lon
        lines.append(
            f"geo        origin (x = 0, y = 0) at {abs(lat):.6f}° {ns}, {lon_abs:.6f}° {ew} (WGS84)"
        )
    t = s.terrain
    source = f"file {t.file}" if t.file else "procedural"
    lines.append(f"terrain    {source}, {t.resolution:g} m grid, {len(s.seamounts)} seamounts")
    lines.append(f"solids     {len(s.cylinders)} cylinders, {len(s.cuboids)} cuboids")
    for c in s.cylinders:
        lines.append(
            f"  cylinder {c.name:12s} centre ({c.center[0]:g}, {c.center[1]:g}) "
            f"R {c.radius:g} m, top z {c.height:g} m"
        )
    for c in s.cuboids:
        lines.append(
            f"  cuboid   {c.name:12s} corner ({c.corner[0]:g}, {c.corner[1]:g}) "
            f"{c.size[0]:g} × {c.size[1]:g} m, top z {c.height:g} m"
        )
    dyn = s.dynamic
    lines.append(
        f"moving     {len(dyn.obstacles)} spheres, R {dyn.radius:g} m, "
        f"κ {dyn.tendency_gain:g}, γ {dyn.damping:g} ({dyn.damping_model})"
    )
    for o in dyn.obstacles:
        lines.append(f"  {o.name:12s} start {_xyz(o.start)}, {len(o.waypoints)} waypoints")
    c = s.current
    if c.mode == "file":
        snaps = loaded.current_snapshots or {}
        n_t, n_l = len(snaps.get("t", ())), len(snaps.get("layers_z", ()))
        lines.append(
            f"current    file {c.file}: {n_l} layers, {n_t} snapshots"
            + (f" from {c.start_time}" if c.start_time else "")
        )
    else:
        lines.append(
            f"current    {c.mode}, {len(c.layers)} layers, {len(c.vortices)} vortices, "
            f"ν {c.viscosity:g} m²/s, {c.duration:g} s every {c.snapshot_dt:g} s"
        )
    for layer in c.layers:
        lines.append(
            f"  layer z {layer.z:g} m: background ({layer.background[0]:g}, "
            f"{layer.background[1]:g}) m/s"
        )
    lines.append(f"fleet      {len(s.auvs)} AUVs, d_safe {s.safety.d_safe:g} m")
    for a in s.auvs:
        dist = sum((g - st) ** 2 for g, st in zip(a.goal, a.start, strict=True)) ** 0.5
        lines.append(
            f"  {a.name:10s} {_xyz(a.start)} → {_xyz(a.goal)}  straight {dist:.1f} m, "
            f"V {a.speed:g} m/s, altitude {a.altitude[0]:g}..{a.altitude[1]:g} m"
        )
    p = s.planner
    lines.append(
        f"planner    {p.algorithm}: {p.particles} particles × {p.iterations} iterations, "
        f"{p.knots} knots, "
        + (
            "points per path from the route (auto)"
            if p.samples == "auto"
            else f"{p.samples} points per path"
        )
    )
    return "\n".join(lines)


def _xyz(p) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"
