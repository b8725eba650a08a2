"""Adapter between the study and tetherdyn.control (LQR on the linear model, ship force input).

Everything the study needs from the control package goes through :func:`make_controller`;
when a module is missing it raises :class:`ControlUnavailable` whose message
("not available: <module> missing") the report prints instead of numbers.
"""
from __future__ import annotations

import importlib

import numpy as np

# LQR weightings of the cost-function study: changes to the scenario's [control.weights]
# (tetherdyn.scenarios.schema.ControlWeights, Bryson's rule: each term weighted by
# 1/(allowed size)^2). "closed" is the scenario's own (nominal) design.
WEIGHTINGS = {
    "closed": {},
    "altitude-heavy": {"altitude": 2.0, "stress": 5.0e6},  # tighter altitude and stress allowances
    "cheap-control": {"effort": 0.1},  # thrust ten times cheaper
}
CONTROL_INTERVAL = 1.0  # s, zero-order hold when the scenario has no [control] table


class ControlUnavailable(RuntimeError):
    """The control package (or a part of it) is not installed in this tree."""


class ConstantThrust:
    """Open loop: the ship holds its trim thrust [N] for the whole run."""

    def __init__(self, thrust: np.ndarray, interval: float):
        self.interval = float(interval)
        self._thrust = np.asarray(thrust, dtype=float).copy()

    def thrust(self, t: float, y: np.ndarray) -> np.ndarray:
        return self._thrust.copy()


def _import_control():
    return tuple(_module(name) for name in
                 ("tetherdyn.solvers.linearize", "tetherdyn.control.lqr", "tetherdyn.control.closed_loop"))


def _module(name: str):
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise ControlUnavailable(f"not available: {exc.name or name} missing") from None


def available() -> str | None:
    """None when the control package can be used, else the "not available" reason."""
    try:
        _import_control()
    except ControlUnavailable as exc:
        return str(exc)
    return None


def _linearize(lin, trim):
    """Linear model (numerical route) about the trimmed steady state."""
    return lin.linearize(trim.model, steady=trim.steady)


def make_controller(trim, weighting: str, with_margins: bool = False):
    """(controller, info) for ``simulate``: trim thrust + LQR feedback designed on the linear model
    about ``trim`` with the named weighting; ``info`` has the closed-loop poles' largest real part
    and, with ``with_margins``, the loop-at-input margins."""
    lin, lqr, closed_loop = _import_control()
    sc = trim.model.scenario
    lm = _linearize(lin, trim)
    control_table = getattr(sc, "control", None)
    weights = control_table.weights.model_dump() if control_table is not None else {}
    weights.update(WEIGHTINGS[weighting])
    design = lqr.design_lqr(lm, weights, max_thrust=sc.base.ship.max_thrust)
    interval = control_table.interval if control_table is not None else CONTROL_INTERVAL
    u0 = np.array([trim.thrust[closed_loop.AXES.index(n.rsplit("_", 1)[-1])]
                   for n in design.control_names])
    ctrl = closed_loop.controller_from_design(design, trim.model,
                                              closed_loop.ShipLimits.from_scenario(sc), interval,
                                              x0=trim.state, u0=u0)
    info = {"max_real_pole": design.max_real_pole, "weights": design.weights}
    if with_margins:
        info["margins"] = _margins(lm, design)
    return ctrl, info


def _margins(lm, design) -> dict | str:
    """Loop-at-input gain/phase and disk margins (tetherdyn.control.margins), or why not."""
    try:
        rep = _module("tetherdyn.control.margins").design_margins(lm, design)
    except ControlUnavailable as exc:
        return str(exc)
    return rep
