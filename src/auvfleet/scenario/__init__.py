"""Scenario files: the data model, loading from TOML, and validation."""

from auvfleet.scenario.load import (
    BUILTIN_SCENARIOS,
    LoadedScenario,
    ScenarioError,
    builtin_scenario_text,
    load_scenario,
)
from auvfleet.scenario.model import Scenario

__all__ = [
    "BUILTIN_SCENARIOS",
    "LoadedScenario",
    "Scenario",
    "ScenarioError",
    "builtin_scenario_text",
    "load_scenario",
]
