"""Shared pieces of the validation cases: test scenarios, equilibria, error estimates."""
from __future__ import annotations

import copy

import numpy as np

from tetherdyn.model.build import build_model
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.solvers.steady import SteadyState, solve_steady
from tetherdyn.validation import Check

GRAVITY = 9.81  # m/s^2
AIR_DENSITY = 1.2  # kg/m^3, constant (so buoyancy does not change with height)
STILL_AIR = {"atmosphere": "constant", "air_density": AIR_DENSITY, "gravity": GRAVITY,
             "wind": {"profile": "uniform", "speed": 0.0}}
# No drag, no tether added mass or buoyancy, no slack switch: the references leave them out
# (slack off also keeps the equilibrium Jacobian smooth where a tension is tiny).
PLAIN_TETHER = {"drag_coefficient": 0.0, "added_mass_coefficient": 0.0, "buoyancy": False,
                "slack": False}
SAFETY = 1.5  # factor on an estimated leading error term, for the terms beyond it
EIGEN_FLOOR = 1e-8  # relative accuracy of frequencies from the difference Jacobian


def scenario(name: str, tether: dict, **tables) -> Scenario:
    """A validated scenario in still air of constant density with a plain tether; ``tables``
    are further top-level tables (base, top, balloon, simulation, environment changes)."""
    environment = {**STILL_AIR, **tables.pop("environment", {})}
    data = {"name": f"validation-{name}", "environment": environment,
            "tether": {**PLAIN_TETHER, **tether}, **copy.deepcopy(tables)}
    return Scenario.model_validate(data)


def equilibrium(sc: Scenario, q0_positions=None):
    """(model, steady state) of a scenario; ``q0_positions`` (n_nodes, 3) is an optional
    starting guess. Raises RuntimeError with the solver's message when it does not converge."""
    model = build_model(sc)
    q0 = None if q0_positions is None else model.pack(q0_positions)[: model.n_dof]
    st: SteadyState = solve_steady(model, q0)
    if not st.converged:
        raise RuntimeError(f"{sc.name}: no equilibrium: {st.message}")
    return model, st


def richardson_error(coarse: np.ndarray, fine: np.ndarray, order: float) -> np.ndarray:
    """Estimated relative discretisation error of ``coarse`` (N elements) from the same
    quantity at 2N, for an error ~ C / N^order: (coarse - fine) / ((1 - 2^-order) fine)."""
    coarse, fine = np.asarray(coarse, float), np.asarray(fine, float)
    return (coarse - fine) / ((1.0 - 2.0**-order) * fine)


def observed_order(elements, errors) -> float:
    """-slope of log|error| against log N (least squares): the observed convergence order."""
    return float(-np.polyfit(np.log(np.asarray(elements, float)),
                             np.log(np.abs(np.asarray(errors, float))), 1)[0])


def richardson_checks(labels, theory, coarse, fine, order: float, elements: int, unit: str = "",
                      floor: float = EIGEN_FLOOR, extra: float = 0.0, what: str = "") -> list:
    """Checks of ``coarse`` (model at ``elements``) against ``theory`` with the tolerance
    SAFETY x |Richardson estimate from ``fine`` (model at 2N)| + ``extra`` + ``floor``
    (relative errors). ``what`` names further terms in ``extra`` for the basis text."""
    estimate = np.abs(richardson_error(coarse, fine, order))
    basis = (f"{SAFETY:g} x Richardson estimate of the O(1/N^{order:g}) error "
             f"(N = {elements} vs {2 * elements})" + (f" + {what}" if what else ""))
    return [Check(label, float(t), float(c), float(SAFETY * e + extra + floor), unit, True, basis)
            for label, t, c, e in zip(labels, theory, coarse, estimate)]
