"""The entry points: draw a scene (:func:`random_scenario`) and write it
(:func:`write_scene`, :func:`write_random_scenario`)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from auvfleet._atomic import atomic_path
from auvfleet.environment.random_scenes.current import _current_lines
from auvfleet.environment.random_scenes.grids import _canyon_world, _islands_world
from auvfleet.environment.random_scenes.placement import _place_fleet, _place_movers
from auvfleet.environment.random_scenes.render import _render
from auvfleet.environment.random_scenes.salish import _real_world
from auvfleet.environment.random_scenes.scales import _scales
from auvfleet.environment.random_scenes.scene import (
    KINDS,
    MAX_AUVS,
    MIN_AUVS,
    SCENARIO_FILE,
    RandomScene,
    _check_arguments,
    _check_max_current,
)
from auvfleet.environment.random_scenes.seamounts import _seamounts_world

# Retries of a whole scene.
_SCENE_ATTEMPTS = 30
# Each kind's world, drawn from (rng, scales, seed); None when the draw failed.
_WORLDS = {
    "seamounts": _seamounts_world,
    "islands": _islands_world,
    "canyon": _canyon_world,
    "real": _real_world,
}


def random_scenario(
    seed: int,
    kind: str | None = None,
    auvs: int | None = None,
    size: float | None = None,
    max_current: float | None = None,
) -> RandomScene:
    """Draw a random scenario that validates.

    Parameters
    ----------
    seed : int
        ≥ 0; with ``kind`` it seeds every draw (``SeedSequence([seed, kind_index])``), and
        it is the scenario's own ``seed``.
    kind : {"seamounts", "islands", "canyon", "real"}, optional
        The kind of scene; by default a function of ``seed``.
    auvs : int, optional
        Fleet size, 2–10; by default drawn from the seed.
    size : float, optional
        Side of the square domain [m]; by default 300 m (25 km for ``real``). See
        :data:`SIZE_LIMITS`.
    max_current : float, optional
        The current's largest speed as a fraction of the AUVs' cruise speed, in (0, 2]:
        the drawn current is scaled down to stay below it. By default the current is as
        drawn (its layers' backgrounds up to half the cruise speed, plus vortices).

    Returns
    -------
    RandomScene
        The TOML text and the files it names; the same arguments give the same text and
        the same bytes.

    Raises
    ------
    RandomSceneError
        A bad argument, naming it (``option``).
    RuntimeError
        No scene could be drawn (not seen in practice).
    """
    seed, kind, count, size = _check_arguments(seed, kind, auvs, size)
    max_current = _check_max_current(max_current)
    rng = np.random.default_rng(np.random.SeedSequence([seed, KINDS.index(kind)]))
    drawn = int(rng.integers(MIN_AUVS, MAX_AUVS + 1))  # always drawn: keeps the stream
    count = drawn if count is None else count
    s = _scales(size)
    for _ in range(_SCENE_ATTEMPTS):
        world = _WORLDS[kind](rng, s, seed)
        if world is None:
            continue
        fleet = _place_fleet(rng, world, s, count)
        if fleet is None:
            continue
        movers = _place_movers(rng, world, s, fleet)
        if movers is None:
            continue
        current, current_summary = _current_lines(rng, s, max_current)
        text = _render(seed, kind, s, world, fleet, movers, current, current_summary)
        return RandomScene(
            seed, kind, count, size, text, world.make_files(), world.heights, max_current
        )
    raise RuntimeError(f"no {kind} scene could be drawn for seed {seed} (size {size:g} m)")


def write_scene(scene: RandomScene, out_dir: str | os.PathLike) -> list[Path]:
    """Write ``scene`` into ``out_dir`` (made if missing): its files, then ``scenario.toml``.

    Each file is written under a temporary name beside its target and renamed, so a
    reader never sees a half-written file; the scenario comes last, once the files it
    names are in place.

    Returns
    -------
    list of Path
        The files written, in the order written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    items = [*scene.files.items(), (SCENARIO_FILE, scene.text.encode("utf-8"))]
    for name, data in items:
        path = out / name
        with atomic_path(path) as tmp:
            tmp.write_bytes(data)
        written.append(path)
    return written


def write_random_scenario(
    out_dir: str | os.PathLike,
    seed: int,
    kind: str | None = None,
    auvs: int | None = None,
    size: float | None = None,
) -> list[Path]:
    """Draw a scene with :func:`random_scenario` and write it with :func:`write_scene`.

    Parameters
    ----------
    out_dir : path
        The folder to write ``scenario.toml`` (and its terrain file) into; made if missing.
    seed, kind, auvs, size
        As for :func:`random_scenario`; bad ones raise :class:`RandomSceneError` before
        anything is written.

    Returns
    -------
    list of Path
        The files written.
    """
    return write_scene(random_scenario(seed, kind, auvs, size), out_dir)
