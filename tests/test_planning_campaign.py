"""The planning campaign's shipped OMPL references (issue 12, point 5): OMPL's paths of the
last full campaign ship with the benchmark, so that a campaign on a new machine compares
the planners with the same references and spends its time on the planners. A shipped
record is reused only for the same scene files and OMPL settings, and every shipped record
is of a scene the campaign writes today."""

from __future__ import annotations

import argparse
import gzip
import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def campaign():
    sys.path.insert(0, str(ROOT / "benchmarks"))  # its sibling ompl_peer (imports ompl lazily)
    spec = importlib.util.spec_from_file_location(
        "planning_campaign", ROOT / "benchmarks" / "planning_campaign.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["planning_campaign"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def _args(**kw):
    base = dict(
        ompl_time=5.0,
        ompl_clearance=0.0,
        ompl_no_climb=False,
        ompl_spacing=None,
        ompl_checks=None,
        algorithms=["imopso"],
        budgets=("paper",),
        fresh_planners=False,
    )
    return argparse.Namespace(**(base | kw))


def _record(campaign, scene, auv, **kw):
    return {
        "scene": scene.id,
        "scene_digest": scene.digest,
        "auv": auv,
        "settings": campaign.ompl_settings(_args()),
        "best": "bitstar",
        "best_length": 123.5,
        "made": "2026-12-25 09:00:00",
    } | kw


def test_exported_references_read_back_the_same_whatever_their_order(campaign, tmp_path):
    records = [
        {"scene": "islands-3", "auv": "auv-2", "best_length": 211.25, "runs": {"x": [1, 2]}},
        {"scene": "canyon-0", "auv": "auv-10", "best_length": None},
        {"scene": "canyon-0", "auv": "auv-1", "best_length": 87.0},
    ]
    a, b = tmp_path / "a.json.gz", tmp_path / "b.json.gz"
    campaign.export_ompl(a, records)
    campaign.export_ompl(b, records[::-1])
    assert a.read_bytes() == b.read_bytes()  # sorted, and no time stamp in the gzip header
    back = campaign.read_shipped(a)
    assert back == {(r["scene"], r["auv"]): r for r in records}
    assert [r["auv"] for r in json.loads(gzip.decompress(a.read_bytes()))] == [
        "auv-1",
        "auv-10",
        "auv-2",
    ]
    assert campaign.read_shipped(tmp_path / "missing.json.gz") == {}


def test_only_references_of_the_same_scene_and_settings_are_taken(campaign, tmp_path):
    cache = tmp_path / "cache"
    scenes = campaign.prepare_scenes(1, 1, 1, cache)
    scene = scenes[0]  # seamounts-0
    auvs = scene.auvs
    assert len(auvs) >= 3
    other = _args(ompl_time=2.0)
    shipped = {
        (scene.id, auvs[0]): _record(campaign, scene, auvs[0]),
        (scene.id, auvs[1]): _record(campaign, scene, auvs[1], scene_digest="0" * 16),
        (scene.id, auvs[2]): _record(
            campaign, scene, auvs[2], settings=campaign.ompl_settings(other)
        ),
    }
    ompl, planner, n_shipped = campaign.plan_work(_args(), scenes, cache, "f", shipped)
    assert n_shipped == 1
    jobs = {Path(path).stem: job for path, job in ompl if Path(path).parent.name == scene.id}
    assert jobs[auvs[0]] is None  # taken: nothing to compute
    assert jobs[auvs[1]] is not None and jobs[auvs[2]] is not None
    cached = json.loads((cache / "ompl" / scene.id / f"{auvs[0]}.json").read_text())
    assert cached == shipped[(scene.id, auvs[0])]
    # Once in the cache it stands by itself, and no other record was written.
    _, _, again = campaign.plan_work(_args(), scenes, cache, "f", {})
    assert again == 0
    assert sorted(p.stem for p in (cache / "ompl" / scene.id).iterdir()) == [auvs[0]]
    assert all(job is not None for _, job in planner)


def test_every_shipped_reference_is_of_a_scene_the_campaign_writes_today(campaign, tmp_path):
    """If the random scenes or a built-in change, the shipped references are stale: rerun
    the campaign with ``--ompl-fresh --export-ompl benchmarks/data/ompl_references.json.gz``.
    Checked on the first scene of each kind and the built-ins."""
    shipped = campaign.read_shipped(campaign.SHIPPED_OMPL)
    assert len(shipped) >= 600  # 100 random scenes and the built-ins: 645 AUVs
    scenes = campaign.prepare_scenes(4, 1, 1, tmp_path)
    for scene in scenes:
        refs = {auv: shipped.get((scene.id, auv)) for auv in scene.auvs}
        assert all(r is not None for r in refs.values()), scene.id
        assert {r["scene_digest"] for r in refs.values()} == {scene.digest}, scene.id
        assert all(r["settings"] == campaign.ompl_settings(_args()) for r in refs.values())
