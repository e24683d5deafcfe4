"""What an open-source research package carries: LICENSE, CITATION.cff, py.typed."""

from __future__ import annotations

import tomllib
from pathlib import Path

import yaml  # the dev extra's pyyaml

ROOT = Path(__file__).parents[1]
PAPER = (
    "Multi-AUV Dynamic Cooperative Path Planning with Hybrid Particle Swarm and Dynamic "
    "Window Algorithm in Three-Dimensional Terrain and Ocean Current Environment"
)


def test_license_is_the_bsd_3_clause_text_that_pyproject_names():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert meta["license"] == {"text": "BSD-3-Clause"}
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License")
    assert "Copyright (c) 2026, auvfleet developers" in text
    assert "Neither the name of the copyright holder nor the names of its" in text


def test_citation_cff_cites_the_software_and_the_paper():
    doc = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    for key in ("cff-version", "message", "title", "authors"):  # required by CFF 1.2.0
        assert doc[key], key
    assert doc["cff-version"] == "1.2.0" and doc["type"] == "software"
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert doc["version"] == meta["version"] and doc["license"] == "BSD-3-Clause"
    for paper in (doc["preferred-citation"], doc["references"][0]):
        assert " ".join(paper["title"].split()) == PAPER
        assert [a["family-names"] for a in paper["authors"]] == ["Sun", "Lv"]
        assert (paper["journal"], paper["volume"], paper["start"], paper["year"]) == (
            "Biomimetics",
            10,
            536,
            2025,
        )
        assert paper["doi"] == "10.3390/biomimetics10080536"


def test_changelog_has_an_unreleased_section_and_the_first_release():
    text = (ROOT / "CHANGELOG.md").read_text()
    assert "## [Unreleased]" in text and "## [0.1.0]" in text
    assert text.index("## [Unreleased]") < text.index("## [0.1.0]")


def test_py_typed_is_declared_as_package_data():
    assert (ROOT / "src" / "auvfleet" / "py.typed").is_file()
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert "py.typed" in data["package-data"]["auvfleet"]


def test_setuptools_ships_py_typed_the_scenarios_and_the_viewers_scripts(monkeypatch):
    """What setuptools puts in a wheel, asked of setuptools itself (its build_py command
    with this pyproject.toml; nothing is built or written)."""
    import os
    import warnings

    from setuptools.config.pyprojecttoml import apply_configuration
    from setuptools.dist import Distribution

    monkeypatch.chdir(ROOT)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # [tool.setuptools] in pyproject.toml is "beta"
        dist = apply_configuration(Distribution(), "pyproject.toml")
        dist.script_name = "setup.py"
        build_py = dist.get_command_obj("build_py")
        build_py.ensure_finalized()
        outputs = build_py.get_outputs(include_bytecode=False)
    files = {Path(os.path.relpath(f, build_py.build_lib)).as_posix() for f in outputs}
    assert "auvfleet/py.typed" in files
    assert "auvfleet/scenario/data/default.toml" in files
    assert "auvfleet/viz/viewer_controls.js" in files
    assert "auvfleet/viz/viewer_webgl.js" in files
