"""``auvfleet scenario random --max-current F``: the current stays below F × cruise speed,
and only the current changes."""

from __future__ import annotations

import pytest

from auvfleet.environment.build import build_loaded
from auvfleet.environment.random_scenes import SCENARIO_FILE, random_scenario, write_scene
from auvfleet.scenario.load import load_scenario


def _current_ratio(scene, folder) -> float:
    write_scene(scene, folder)
    loaded = load_scenario(folder / SCENARIO_FILE)
    env = build_loaded(loaded)
    return env.current_field.max_speed / min(a.speed for a in loaded.scenario.auvs)


def _without_current(text: str) -> list[str]:
    """The scenario's lines outside the [current] tables, without the header's comments
    (whose summary states the current's strength)."""
    out, inside = [], False
    for line in text.splitlines():
        if line.startswith("["):
            inside = line.startswith(("[current", "[[current"))
        if not inside and not line.startswith("#"):
            out.append(line)
    return out


@pytest.mark.parametrize(("seed", "kind"), [(3, "canyon"), (0, "islands")])
def test_the_cap_holds_and_changes_only_the_current(seed, kind, tmp_path):
    free = random_scenario(seed, kind, 3)
    capped = random_scenario(seed, kind, 3, max_current=0.5)
    assert _current_ratio(free, tmp_path / "free") > 0.5  # these scenes' currents exceed it
    ratio = _current_ratio(capped, tmp_path / "capped")
    assert 0.4 < ratio <= 0.5
    assert _without_current(capped.text) == _without_current(free.text)
    assert capped.files == free.files
    assert capped.command == free.command + " --max-current 0.5"


def test_a_cap_above_the_drawn_current_changes_nothing():
    free = random_scenario(5, "seamounts", 2)
    assert random_scenario(5, "seamounts", 2, max_current=2.0).text == free.text


@pytest.mark.parametrize("value", ["x", "0", "-1", "nan", "3"])
def test_a_bad_cap_exits_2_naming_the_option(value, tmp_path, cli):
    r = cli("scenario", "random", "--seed", "1", "--max-current", value, "--out", tmp_path / "o")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("--max-current: "), lines
    assert not (tmp_path / "o").exists()
