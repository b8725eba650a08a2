"""Scenarios: the TOML files that describe a run, their schema and the built-in set.

>>> from tetherdyn.scenarios import load_scenario, list_builtin
>>> s = load_scenario("vhatb", {"simulation.duration": 60.0})

The schema (pydantic, :mod:`tetherdyn.scenarios.schema`) is imported on first use of
``Scenario``, so that listing the built-in scenarios does not pay for it; its other tables are
imported from their modules.
"""
from __future__ import annotations

import importlib
from typing import Any

from tetherdyn.scenarios.loader import (
    builtin_dir,
    builtin_text,
    list_builtin,
    load_scenario,
    loads_scenario,
    parse_override,
    scenario_to_toml,
)

__all__ = [
    "Scenario",
    "load_scenario",
    "loads_scenario",
    "scenario_to_toml",
    "list_builtin",
    "builtin_text",
    "builtin_dir",
    "parse_override",
]


def __getattr__(name: str) -> Any:  # PEP 562: the schema on demand
    if name == "schema":
        return importlib.import_module("tetherdyn.scenarios.schema")
    if name == "Scenario":
        return importlib.import_module("tetherdyn.scenarios.schema.scenario").Scenario
    raise AttributeError(f"module 'tetherdyn.scenarios' has no attribute {name!r}")
