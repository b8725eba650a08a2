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
    enabled the gain is the one flown on the estimate, its weights changed by the estimator's
    ``weights`` (:func:`tetherdyn.control.lqg.lqg_weights`) and, with its ``rolloff``, designed
    with the thrusters' filter (:mod:`tetherdyn.control.rolloff`; thrust input, linear law only).
    """
    if scenario.base.ship is None:
        raise ScenarioError(f"LQR design needs base.kind = 'ship', not '{scenario.base.kind.value}'")
    linear_model = linear_model or linear_model_of(scenario)
    if weights is None and scenario.control is not None:
        weights = scenario.control.weights
    rolloff = None
    if scenario.control is not None and scenario.control.estimator.enabled:
        weights = lqg_weights(weights, scenario.control.estimator)
        rolloff = checked_rolloff(scenario)
    integral = scenario.control.integral if scenario.control is not None else None
    allowance = input_allowance(scenario.base.ship)
    if integral is not None and integral.enabled:
        design = design_integral_lqr(linear_model, weights, integral, max_thrust=allowance, rolloff=rolloff)
    else:
        design = design_lqr(linear_model, weights, max_thrust=allowance, rolloff=rolloff)
    return linear_model, design


def checked_rolloff(scenario) -> float | None:
    """``control.estimator.rolloff`` [rad/s] of a scenario, or None; refused (ScenarioError)
    with the motion input (its command is the DP reference's acceleration, not a thrust) and
    with ``[control.mpc]`` (which replaces the linear law the filter belongs to)."""
    corner = scenario.control.estimator.rolloff
    if corner is None:
        return None
    allowed = "a first-order low-pass on the thrust commands of the linear law"
    if scenario.base.ship.input.value != "thrust":
        raise ScenarioError(f"control.estimator.rolloff = {corner:g} rad/s needs base.ship.input = 'thrust', "
                            f"not '{scenario.base.ship.input.value}'", [allowed])
    if scenario.control.mpc.enabled:
        raise ScenarioError(f"control.estimator.rolloff = {corner:g} rad/s cannot be used with "
                            "control.mpc.enabled = true", [allowed])
    return corner


def linear_model_of(scenario):
    """The linear model of ``scenario`` about its steady state: closed form for the
    extensible tether, numerical otherwise (:func:`tetherdyn.solvers.linearize.linearize`)."""
    model = build_model(scenario)
    return linearize(model, "closed-form" if has_closed_form(model) else "numerical")
