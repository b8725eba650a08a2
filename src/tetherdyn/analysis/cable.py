"""The discrete steady state against the continuous cable (:func:`tetherdyn.solvers.shooting.solve_cable`)
as the number of elements N grows: the balloon-position and tension errors and the observed order
(docs/steady-state.md)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tetherdyn.model.build import build_model
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.solvers.shooting import ContinuousCable, solve_cable
from tetherdyn.solvers.steady import solve_steady


@dataclass
class ConvergenceStudy:
    """Discrete steady states against the continuous cable as N grows."""

    elements: list[int]
    balloon_error: list[float]  # m, |r_N - r_cable(L)|
    tension_error: list[float]  # N, max over elements |T_j - T_cable(s_mid)|
    order: float  # fitted slope of log(balloon_error) against log(1/N)
    cable: ContinuousCable

    def as_dict(self) -> dict:
        return {"elements": self.elements, "balloon_error_m": self.balloon_error,
                "tension_error_N": self.tension_error, "observed_order": self.order,
                "cable_balloon_position_m": self.cable.balloon_position.tolist(),
                "cable_top_tension_N": self.cable.top_tension,
                "cable_base_tension_N": self.cable.base_tension}


def convergence_study(scenario: Scenario, elements=(4, 8, 16, 32, 64)) -> ConvergenceStudy:
    """Solve the discrete steady state for each N and compare with :func:`solve_cable`.

    The discrete element tension is compared with the cable's at the element
    midpoint (unstretched arc). Raises RuntimeError when the cable or a discrete
    solve fails.
    """
    cable = solve_cable(scenario)
    if not cable.converged:
        raise RuntimeError(f"continuous cable: {cable.message}")
    pos_err, ten_err = [], []
    for n in elements:
        sc = scenario.model_copy(deep=True)
        sc.tether.elements = int(n)
        model = build_model(sc)
        st = solve_steady(model)
        if not st.converged:
            raise RuntimeError(f"discrete steady state at N = {n}: {st.message}")
        pos_err.append(float(np.linalg.norm(st.positions[-1] - cable.balloon_position)))
        s_mid = (np.arange(n) + 0.5) * model.tether.element_length
        ten_err.append(float(np.max(np.abs(st.tension - cable.tension(s_mid)))))
    order = float(-np.polyfit(np.log(elements), np.log(pos_err), 1)[0])
    return ConvergenceStudy(list(map(int, elements)), pos_err, ten_err, order, cable)
