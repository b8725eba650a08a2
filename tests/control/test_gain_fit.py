"""A saved gain names the scenario and element count it fits when it is used on another."""
from __future__ import annotations

import pytest

from tetherdyn.control.closed_loop import controller_for
from tetherdyn.control.design import design_for_scenario
from tetherdyn.control.design_io import save_design
from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios.loader import load_scenario, scenario_to_toml


def test_a_gain_for_another_element_count_says_which_and_how_to_design_one(tmp_path):
    designed = load_scenario("vhatb-ship", {"tether.elements": 4})
    _, design = design_for_scenario(designed)
    path = save_design(design, tmp_path / "K.nc", scenario_to_toml(designed))
    controller_for(designed, gain_file=path)  # fits the scenario it was designed for
    other = load_scenario("vhatb-in-plane-jet", {"tether.elements": 5})
    with pytest.raises(ScenarioError) as info:
        controller_for(other, gain_file=path)
    text = str(info.value)
    for part in ("'vhatb-ship' with tether.elements = 4", "28 states do not match the model's 34",
                 "this run has tether.elements = 5",
                 f"`tetherdyn control vhatb-in-plane-jet --out {path}`"):
        assert part in text, text
