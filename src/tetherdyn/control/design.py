"""A scenario's controller design: its linear model about the steady state and the LQR
(with integral action when ``[control.integral]`` is on) from its ``[control]`` weights."""
from __future__ import annotations

from tetherdyn.control.integral import design_integral_lqr
from tetherdyn.control.lqg import lqg_weights
from tetherdyn.control.lqr import design_lqr, input_allowance
from tetherdyn.errors import ScenarioError
from tetherdyn.model.build import build_model
from tetherdyn.scenarios.schema.control import ControlWeights
from tetherdyn.solvers.linearize import linearize
from tetherdyn.solvers.steady import has_closed_form


def design_for_scenario(scenario, weights: ControlWeights | dict | None = None, *,
                        linear_model=None):
    """(linear model, LqrDesign) of a ship-based scenario.

    The linear model comes from :func:`tetherdyn.solvers.linearize.linearize` (closed form for the
    extensible tether, numerical otherwise) unless given; the weights default to the
    scenario's ``[control.weights]`` (or the schema's defaults), the thrust allowance to
    ``base.ship.max_thrust``; with ``[control.integral]`` enabled (the default when the
    scenario has a ``[control]`` table) the design has integral action
    (:func:`tetherdyn.control.integral.design_integral_lqr`); with ``[control.estimator]``
    enabled the gain is the one flown on the estimate, its effort weight multiplied by the
    estimator's ``effort_factor`` (:func:`tetherdyn.control.lqg.lqg_weights`).
    """
    if scenario.base.ship is None:
        raise ScenarioError(f"LQR design needs base.kind = 'ship', not '{scenario.base.kind.value}'")
    linear_model = linear_model or linear_model_of(scenario)
    if weights is None and scenario.control is not None:
        weights = scenario.control.weights
    if scenario.control is not None and scenario.control.estimator.enabled:
        weights = lqg_weights(weights, scenario.control.estimator)
    integral = scenario.control.integral if scenario.control is not None else None
    if integral is not None and integral.enabled:
        design = design_integral_lqr(linear_model, weights, integral,
                                     max_thrust=input_allowance(scenario.base.ship))
    else:
        design = design_lqr(linear_model, weights, max_thrust=input_allowance(scenario.base.ship))
    return linear_model, design


def linear_model_of(scenario):
    """The linear model of ``scenario`` about its steady state: closed form for the
    extensible tether, numerical otherwise (:func:`tetherdyn.solvers.linearize.linearize`)."""
    model = build_model(scenario)
    return linearize(model, "closed-form" if has_closed_form(model) else "numerical")
