"""``build_model(scenario)``: the model a scenario asks for, by ``tether.model``."""
from __future__ import annotations

from tetherdyn.environment.wind import WindField
from tetherdyn.model.chain import build_chain_model
from tetherdyn.model.extensible import TetherModel, build_extensible_model
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.scenarios.schema.tether import TetherModel as TetherKind


def build_model(scenario: Scenario, wind_field: WindField | None = None) -> TetherModel:
    """Turn a validated scenario into its model: the extensible tether
    (:mod:`tetherdyn.model.extensible`) or, for ``tether.model = "inextensible"``, the chain
    (:mod:`tetherdyn.model.chain`, a subclass); ``wind_field`` replaces the scenario's wind."""
    if scenario.tether.model is TetherKind.inextensible:
        return build_chain_model(scenario, wind_field)
    return build_extensible_model(scenario, wind_field)
