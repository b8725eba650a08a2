"""The inextensible chain against the extensible tether at rising axial rigidity (thesis ch. 5,
docs/chain-model.md): both models run from their own steady state and their tip motions are
compared."""
from __future__ import annotations

import time as wallclock
from dataclasses import dataclass

import numpy as np

from tetherdyn.scenarios.loader import loads_scenario, scenario_to_toml
from tetherdyn.scenarios.schema.ends import BaseKind
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.scenarios.schema.tether import TetherModel as TetherKind
from tetherdyn.solvers.simulate import simulate


@dataclass
class ExtensibleComparison:
    """The chain against the extensible model at rising axial rigidity (thesis ch. 5).

    ``difference[k]`` is max_t |d_ext(t) - d_chain(t)| / max_t |d_chain(t)| for the tip
    displacement d(t) = r_tip(t) - r_tip(0) from each model's own steady state (the
    static stretch, about strain x L / 2 at the tip, is left out: it is known in
    closed form); ``offset[k]`` the static tip offset [m] between the models.
    """

    scenario_name: str
    tip_node: int
    strain: np.ndarray  # T_max / EA of the chain's steady state [-]
    axial_rigidity: np.ndarray  # EA [N]
    time: np.ndarray  # s
    tip_chain: np.ndarray  # (nt, 3) m
    tip_extensible: np.ndarray  # (len(strain), nt, 3) m
    difference: np.ndarray  # [-]
    offset: np.ndarray  # m
    wall_time_chain: float  # s
    wall_time_extensible: np.ndarray  # s
    solver_chain: str
    solver_extensible: list


def compare_with_extensible(scenario: Scenario, strains, duration: float) -> ExtensibleComparison:
    """Run ``scenario`` as a chain and as an extensible tether with EA = T_max / strain.

    T_max is the largest link tension of the chain's steady state. Both runs start
    from their own steady state (``simulation.initial`` is set to "steady") and keep
    every other setting of the scenario (tolerances, gusts, damping), without bending
    stiffness in either. The tip is the
    free bottom end of a hanging tether, otherwise the top node.
    """
    text = scenario_to_toml(scenario)

    def variant(**overrides):
        return loads_scenario(text, source_dir=scenario.source_dir, label=scenario.name, overrides={
            "simulation.initial": "steady", "tether.bending": False, **overrides})

    def run(sc):
        start = wallclock.perf_counter()
        result = simulate(sc, duration=duration)
        return result, wallclock.perf_counter() - start

    tip = 0 if scenario.base.kind is BaseKind.free else -1
    chain, wall_chain = run(variant(**{"tether.model": TetherKind.inextensible.value}))
    ds = chain.dataset
    tip_chain = ds["position"].values[:, tip]
    motion = np.max(np.linalg.norm(tip_chain - tip_chain[0], axis=1))
    t_max = float(np.max(ds["tension"].values[0]))
    strains = np.asarray(strains, float)
    rigidity = t_max / strains
    tips, walls, solvers = [], [], []
    for ea in rigidity:
        result, wall = run(variant(**{"tether.model": TetherKind.extensible.value,
                                      "tether.youngs_modulus": float(ea / chain.model.tether.wall_area)}))
        tips.append(result.dataset["position"].values[:, tip])
        walls.append(wall)
        solvers.append(result.summary["solver"])
    tips = np.array(tips)
    moved = tips - tips[:, :1]
    difference = np.max(np.linalg.norm(moved - (tip_chain - tip_chain[0]), axis=2), axis=1) / motion
    return ExtensibleComparison(
        scenario_name=scenario.name, tip_node=tip % chain.model.n_nodes, strain=strains,
        axial_rigidity=rigidity, time=ds["time"].values, tip_chain=tip_chain, tip_extensible=tips,
        difference=difference, offset=np.linalg.norm(tips[:, 0] - tip_chain[0], axis=1),
        wall_time_chain=wall_chain, wall_time_extensible=np.array(walls),
        solver_chain=chain.summary["solver"], solver_extensible=solvers)
