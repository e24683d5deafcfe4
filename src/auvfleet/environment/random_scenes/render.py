"""The TOML text of a scene: its values, the header comment and every section."""

from __future__ import annotations

import json
import textwrap

import numpy as np

from auvfleet import __version__
from auvfleet.environment.random_scenes.placement import _AUV, _Mover
from auvfleet.environment.random_scenes.scales import _Scales
from auvfleet.environment.random_scenes.scene import _command
from auvfleet.environment.random_scenes.world import _World


def _v(value: object) -> str:
    """``value`` as a TOML value: floats by their shortest repr, lists inline."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        x = float(value)
        return repr(0.0 if x == 0.0 else x)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_v(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {type(value).__name__}")


def _count(n: int, thing: str) -> str:
    """``1 seamount``, ``3 seamounts``."""
    return f"{n} {thing}" if n == 1 else f"{n} {thing}s"


_KIND_TITLES = {
    "seamounts": "a seamount field",
    "islands": "an island maze",
    "canyon": "a canyon",
    "real": "a window of the real Salish Sea",
}


def _bullet(text: str) -> list[str]:
    """A header comment's list item, wrapped."""
    return textwrap.wrap(
        text,
        width=90,
        initial_indent="# - ",
        subsequent_indent="#   ",
        break_on_hyphens=False,
        break_long_words=False,
    )


def _render(
    seed: int,
    kind: str,
    s: _Scales,
    world: _World,
    fleet: list[_AUV],
    movers: list[_Mover],
    current: list[str],
    current_summary: str,
) -> str:
    """The scenario file's text: the header comment, then every section."""
    L, D = s.size, s.depth
    name = f"random-{kind}-{seed}"
    size_text = f"{L / 1000:g} km" if L >= 1000 else f"{L:g} m"
    description = (
        f"Random {_KIND_TITLES[kind].split(' ', 1)[1]} (seed {seed}): {size_text}, "
        f"{len(fleet)} AUVs whose straight lines are blocked, {len(movers)} moving obstacles"
    )
    out = [
        f"# auvfleet — a random scene: {_KIND_TITLES[kind]}, {size_text} × {size_text} × {D:g} m.",
        "#",
        f"# Made by `{_command(seed, kind, len(fleet), L)}`",
        f"# (auvfleet {__version__}); the same command writes the same files, byte for byte.",
        "# Without --kind, --auvs or --size the kind is a function of the seed, the fleet",
        "# size is drawn from it and the size is the kind's default; the values used are above.",
        "#",
        *_bullet(f"Terrain: {world.summary}."),
        *_bullet(
            f"Fleet: {len(fleet)} AUVs; every straight start-goal line runs at least "
            f"{s.block_margin:g} m into {world.blocked_by}."
        ),
        *_bullet(
            f"{_count(len(movers), 'moving obstacle')} crossing the straight lines; "
            f"current: frozen, {current_summary}."
        ),
        *_bullet(
            "Lengths scale with the size, log-linearly between default.toml (200 m) and "
            "salish-sea.toml (30 km)."
        ),
        "#",
        f"# Frame: ENU, x east, y north, z up, metres, seconds; z = {D:g} is the sea surface.",
        "",
        f"name = {_v(name)}",
        f"description = {_v(description)}",
        f"seed = {seed}",
        f"density_radius = {_v(s.density_radius)}   # r_ρ [m]",
        "density_max = 0.5",
        "",
        "[domain]",
        f"x = {_v([0.0, L])}",
        f"y = {_v([0.0, L])}",
        f"z = {_v([0.0, D])}   # z = {D:g} is the sea surface",
        "",
    ]
    out += [*world.toml, ""]
    out += [
        "[dynamic]",
        f"radius = {_v(s.obstacle_radius)}   # R_obs [m]",
        f"tendency_gain = {_v(s.tendency_gain)}   # κ [m/s²]",
        f"damping = {_v(s.damping)}   # γ [1/s]: cruising at κ/γ",
        f"accel_noise_var = {_v(list(s.accel_noise_var))}",
        f"terrain_margin = {_v(s.terrain_margin)}",
    ]
    for k, m in enumerate(movers):
        out += [
            "",
            "[[dynamic.obstacles]]",
            f'name = "contact-{k + 1}"',
            f"start = {_v(m.start)}",
            f"velocity = {_v(m.velocity)}",
            f"waypoints = {_v([m.end, m.start])}",
        ]
    out += ["", *current, ""]
    out += [
        "[safety]",
        f"d_safe = {_v(s.d_safe)}   # [m]",
        f"delta_min = {_v(s.delta_min)}   # [m]",
        f"d_com = {_v(s.d_com)}   # [m]",
        f"t_resp = {_v(s.t_resp)}   # [s]",
    ]
    for k, auv in enumerate(fleet):
        out += ["", "[[auvs]]", f'name = "auv-{k + 1}"']
        if auv.start_geo is not None:
            out += [
                f"start_geo = {_v(list(auv.start_geo))}   # [lat, lon, depth]",
                f"goal_geo = {_v(list(auv.goal_geo))}",
            ]
        else:
            out += [f"start = {_v(auv.start)}", f"goal = {_v(auv.goal)}"]
        out += [
            f"speed = {_v(s.speed)}",
            f"max_speed = {_v(s.max_speed)}",
            f"max_accel = {_v(s.max_accel)}",
            f"max_yaw_rate = {_v(s.max_yaw_rate)}",
            f"max_yaw_accel = {_v(s.max_yaw_accel)}",
            f"max_vertical_speed = {_v(s.max_vertical_speed)}",
            f"max_vertical_accel = {_v(s.max_vertical_accel)}",
            f"sensing_range = {_v(s.sensing_range)}",
            f"altitude = {_v(list(s.altitude))}",
        ]
    out += [
        "",
        "[planner]",
        'algorithm = "imopso"',
        "particles = 100",
        "iterations = 100",
        "knots = 10",
        "samples = 200",
        f"altitude_margin = {_v(s.altitude_margin)}   # [m]",
        f"clearance_margin = {_v(s.clearance_margin)}",
        f"separation_margin = {_v(s.separation_margin)}",
        "",
        "[planner.penalty]",
        # The soft penalty (communication, timeliness) is off at every size, not only above
        # 1 km as in salish-sea: with AUVs crossing in all directions the communication term
        # swamps J (about 60,000 against 1,042 m of path on a 300 m seamounts scene) and the
        # plans come out infeasible.
        "# Off at every size: with the AUVs crossing in all directions the communication term",
        "# swamps J (about 60,000 against 1,042 m of path on a 300 m seamount field) and the",
        "# plans come out infeasible.",
        "soft = 0.0",
        "",
        "[dwa]",
        f"yaw_resolution = {_v(s.yaw_resolution)}   # Δω_base [rad/s]",
        "",
        "[mission]",
        f"dt = {_v(s.dt)}   # [s]",
        f"jerk_limit = {_v(s.jerk_limit)}   # [m/s³]",
        f"goal_tolerance = {_v(s.goal_tolerance)}   # [m]",
        f"segment_spacing = {_v(s.segment_spacing)}",
        f"replan_deviation = {_v(s.replan_deviation)}",
        f"stuck_time = {_v(s.stuck_time)}   # [s]",
        f"max_departure_delay = {_v(s.max_departure_delay)}",
        f"deviation_marker = {_v(s.deviation_marker)}",
    ]
    return "\n".join(out) + "\n"
