"""The linear model's outputs at an equilibrium: which they are (balloon altitude and position,
top and base tension, the maximum longitudinal stress [Pa], the ship's position [m]) and their
values from the model's work arrays (:mod:`tetherdyn.solvers.linearize`, module docstring).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tetherdyn.model.extensible import TetherModel
from tetherdyn.physics.stresses import axial_stress, bending_stress

BETA_LINEAR = 1e-3  # rad: a smaller bend angle leaves its bending stress out of the linear max_stress


@dataclass
class Outputs:
    """Output definitions at an equilibrium: names, units and what each reads."""

    names: list
    units: list
    stress_element: int  # 0-based element of max_stress
    stress_node: int  # node whose bending stress enters max_stress (-1: none)
    bending_linear: bool  # its angle is at least BETA_LINEAR: the bending term is linearised


def output_set(model: TetherModel) -> Outputs:
    from tetherdyn.solvers.steady import stresses  # noqa: PLC0415

    w = model.work
    _, bending, longitudinal = stresses(model, w.tension, w.moment)
    j = int(np.argmax(longitudinal))
    node = j if bending[j] >= bending[j + 1] else j + 1
    names = ["balloon_altitude", "top_tension", "base_tension", "max_stress"]
    units = ["m", "N", "N", "Pa"]
    if model.is_ship:
        names += ["ship_x", "ship_y"]
        units += ["m", "m"]
    names += ["balloon_x", "balloon_y"]
    units += ["m", "m"]
    beta = w.moment[node] / model.kb[node] if model.kb[node] > 0.0 else 0.0
    return Outputs(names, units, j, node if bending[node] > 0.0 else -1, beta >= BETA_LINEAR)


def output_values(model: TetherModel, outputs: Outputs, linearised: bool = False) -> np.ndarray:
    """Output vector from the work arrays of the last evaluation (absolute values);
    ``linearised`` leaves out a bending term that is not linearised (see BETA_LINEAR)."""
    w = model.work
    tp = model.tether
    stress = float(axial_stress(w.tension[outputs.stress_element], tp.wall_area))
    if outputs.stress_node >= 0 and (outputs.bending_linear or not linearised):
        stress += float(bending_stress(w.moment[outputs.stress_node], tp.outer_diameter,
                                       tp.second_moment))
    top = w.r[-1]
    values = {"balloon_altitude": top[2], "top_tension": w.tension[-1],
              "base_tension": w.tension[0], "max_stress": stress, "ship_x": w.r[0, 0],
              "ship_y": w.r[0, 1], "balloon_x": top[0], "balloon_y": top[1]}
    return np.array([values[n] for n in outputs.names])
