"""Adapter between the study and tetherdyn.control (LQR on the linear model, ship force input).

Everything the study needs from the control package goes through :func:`make_controller`.
"""
from __future__ import annotations

import hashlib
import json

import numpy as np

from tetherdyn.control import closed_loop, lqr
from tetherdyn.control.integral import design_integral_lqr
from tetherdyn.control.lqg import design_lqg, lqg_weights
from tetherdyn.control.margins import design_margins
from tetherdyn.scenarios.schema.control import Control
from tetherdyn.solvers.linearize import linearize

# LQR weightings of the cost-function study: changes to the scenario's [control.weights]
# (tetherdyn.scenarios.schema.control.ControlWeights, Bryson's rule: each term weighted by
# 1/(allowed size)^2). "closed" is the scenario's own (nominal) design.
WEIGHTINGS = {
    "closed": {},
    "altitude-heavy": {"altitude": 2.0, "stress": 5.0e6},  # tighter altitude and stress allowances
    "cheap-control": {"effort": 0.1},  # thrust ten times cheaper
}
CONTROL_INTERVAL = 1.0  # s, zero-order hold when the scenario has no [control] table


class ConstantThrust:
    """Open loop: the ship holds its trim thrust [N] for the whole run."""

    def __init__(self, thrust: np.ndarray, interval: float):
        self.interval = float(interval)
        self._thrust = np.asarray(thrust, dtype=float).copy()

    def thrust(self, t: float, y: np.ndarray) -> np.ndarray:
        return self._thrust.copy()


DESIGNS_KEPT = 8  # designs a worker process keeps (:func:`_design`)
_designs: dict[str, tuple] = {}


def _design_key(lm, trim, weights: dict, control_table: Control) -> str:
    """A digest of everything a design depends on: the linear model's matrices, the trim
    state and thrust, the weights, the [control] table and the ship's thrust limit."""
    h = hashlib.sha256()
    for a in (lm.A, lm.B, lm.C, lm.D, trim.state, trim.thrust):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    h.update(json.dumps([weights, control_table.model_dump(mode="json"),
                         trim.model.scenario.base.ship.max_thrust], sort_keys=True, default=str).encode())
    return h.hexdigest()


def _design(trim, lm, weights: dict, control_table: Control):
    """(LQR design, LQG estimator or None) for the trim: computed once per process and key
    (:func:`_design_key`). The gust and the turbulence seed of a run do not enter the linear
    model about its trim, so the study's closed-loop runs share one design (the Riccati solve
    of N = 40 takes seconds, several times the run itself)."""
    key = _design_key(lm, trim, weights, control_table)
    if key not in _designs:
        max_thrust = trim.model.scenario.base.ship.max_thrust
        if control_table.integral.enabled:
            design = design_integral_lqr(lm, weights, control_table.integral, max_thrust=max_thrust)
        else:
            design = lqr.design_lqr(lm, weights, max_thrust=max_thrust)
        lqg = None
        if control_table.estimator.enabled:
            lqg = design_lqg(lm, design, trim.model, control_table.estimator, control_table.interval)
        while len(_designs) >= DESIGNS_KEPT:
            _designs.pop(next(iter(_designs)))
        _designs[key] = (design, lqg)
    return _designs[key]


def make_controller(trim, weighting: str, with_margins: bool = False):
    """(controller, info) for ``simulate``: trim thrust + LQR feedback designed on the linear model
    about ``trim`` with the named weighting, with the integral action of the scenario's
    ``[control.integral]`` (on by default) and, when ``[control.estimator]`` is enabled, on the
    Kalman estimate from its sensors; ``info`` has the closed-loop poles' largest real part
    and, with ``with_margins``, the loop-at-input margins. The design is shared (:func:`_design`);
    the controller, which carries the run's integrator and estimator states, is new each call."""
    sc = trim.model.scenario
    lm = linearize(trim.model, steady=trim.steady)  # about the trim (closed form where it exists)
    control_table = getattr(sc, "control", None) or Control(interval=CONTROL_INTERVAL)
    weights = control_table.weights.model_dump()
    weights.update(WEIGHTINGS[weighting])
    if control_table.estimator.enabled:
        weights = lqg_weights(weights, control_table.estimator)
    design, lqg = _design(trim, lm, weights, control_table)
    u0 = np.array([trim.thrust[closed_loop.AXES.index(n.rsplit("_", 1)[-1])]
                   for n in design.control_names])
    ctrl = closed_loop.controller_from_design(design, trim.model, closed_loop.ShipLimits.from_scenario(sc),
                                              control_table.interval, x0=trim.state, u0=u0, lqg=lqg)
    info = {"max_real_pole": design.max_real_pole, "weights": design.weights}
    if with_margins:
        info["margins"] = design_margins(lm, design)
    return ctrl, info
