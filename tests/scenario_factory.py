"""Small scenarios for the physics tests, built as dicts and validated by the schema."""
from __future__ import annotations

import copy

from tetherdyn.scenarios.schema.scenario import Scenario

STILL_AIR = {"atmosphere": "constant", "air_density": 1.2, "gravity": 9.81,
             "wind": {"profile": "uniform", "speed": 0.0}}

TETHER = {"length": 100.0, "elements": 10, "outer_diameter": 0.01, "inner_diameter": 0.0,
          "wall_density": 1000.0, "youngs_modulus": 1.0e9, "drag_coefficient": 0.0,
          "added_mass_coefficient": 0.0}

BALLOON = {"diameter": 6.0, "envelope_mass": 20.0, "gas_mass": 10.0, "drag_coefficient": 0.0,
           "added_mass_coefficient": 0.5, "fluid_inertia": False}


def _merge(base: dict, changes: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def tethered_balloon(**changes) -> Scenario:
    """A 100 m tether under a 6 m balloon in still air of constant density."""
    data = {"name": "test-balloon", "environment": STILL_AIR, "tether": TETHER,
            "balloon": BALLOON, "simulation": {"initial": "steady"}}
    return Scenario.model_validate(_merge(data, changes))


def hanging_chain(**changes) -> Scenario:
    """A 1 m chain hanging from a pinned top, free bottom, top strain ~1e-4."""
    data = {"name": "test-chain", "environment": STILL_AIR,
            "tether": {"length": 1.0, "elements": 40, "outer_diameter": 0.003,
                       "wall_density": 7000.0, "youngs_modulus": 7.0e9, "drag_coefficient": 0.0},
            "base": {"kind": "free"}, "top": {"kind": "pinned", "position": [0.0, 0.0, 1.0]},
            "simulation": {"initial": "vertical"}}
    return Scenario.model_validate(_merge(data, changes))
