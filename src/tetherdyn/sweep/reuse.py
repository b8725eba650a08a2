"""What a worker process reuses between runs: the steady state a run starts from and the LQR
design of a closed loop.

Both are independent of the gusts, of the turbulence and of the run's length: the steady state
is solved under the steady wind with the gusts dropped (:func:`tetherdyn.solvers.steady.solve_steady`),
and the design linearises about it, again without gusts (:func:`tetherdyn.solvers.linearize.linearize`);
the turbulence is generated after the start, on its node altitudes
(:func:`tetherdyn.solvers.simulate.add_turbulence`). So runs whose scenarios differ only in
``environment.gusts``, ``environment.turbulence`` (a Monte Carlo over seeds),
``simulation.duration`` / ``output_interval`` / ``checkpoint_interval`` or ``control.enabled``
share one start
(:func:`start_key`), computed by the same functions ``simulate`` calls for the first of them;
:func:`simulate_reusing` then gives the results of ``simulate(scenario)`` bit for bit
(tests/sweep/test_sweep.py) at the cost of the integration alone. A vhatb run at N = 50 spends
seconds in the steady state and tens of seconds in the design, against a fraction of a second
of integration for a short gust run.
"""
from __future__ import annotations

import hashlib
import json
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from tetherdyn.control.closed_loop import ShipLimits, controller_from_design, set_point
from tetherdyn.control.design import design_for_scenario
from tetherdyn.control.run_scenario import run
from tetherdyn.model.build import build_model
from tetherdyn.solvers.simulate import initial_state, simulate
from tetherdyn.solvers.steady import solve_steady

CACHE_SIZE = 8  # starts kept per process (a few MB each at N = 50 with the design)
_CACHE: "OrderedDict[str, Start]" = OrderedDict()


@dataclass(frozen=True)
class Start:
    """A scenario family's start: steady state [model state], steady thrust [N] (3,), and
    (ship scenarios with control, no gain file) the LQR design with its set point."""

    state: np.ndarray
    thrust: np.ndarray
    design: Any = None
    x0: Optional[np.ndarray] = None
    u0: Optional[np.ndarray] = None


def start_key(scenario) -> str:
    """Hash of everything in the scenario but what the start does not depend on (module doc)."""
    data = scenario.model_dump(mode="json")
    data["environment"]["gusts"] = []
    data["environment"].pop("turbulence", None)
    for key in ("duration", "output_interval", "checkpoint_interval"):
        data["simulation"].pop(key, None)
    if data.get("control") is not None:
        data["control"].pop("enabled", None)
    text = json.dumps([str(scenario.source_dir), data], sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _compute(scenario, model, closed: bool) -> Start:
    design = x0 = u0 = None
    if closed:  # in the order simulate() takes: the controller (controller_for), then the start
        _, design = design_for_scenario(scenario)
        x0, u0 = set_point(design, model, solve_steady(model))
    state, _ = initial_state(model)  # checks the lift, solves the steady state, sets the thrust
    return Start(state, model.thrust.copy(), design, x0, u0)


def reusable(scenario) -> bool:
    """Whether a run of ``scenario`` can reuse a start: it starts from the steady state and a
    closed loop designs a state-feedback gain (a gain file, an estimator or MPC: :func:`run` builds
    the controller itself)."""
    control = scenario.control
    return scenario.simulation.initial == "steady" and not (
        control is not None and control.enabled
        and (control.gain_file is not None or control.estimator.enabled or control.mpc.enabled))


def simulate_reusing(scenario):
    """``simulate(scenario)`` with this process's start of the scenario's family (computed now
    if not yet cached); the same result as ``simulate(scenario)``."""
    if not reusable(scenario):
        return run(scenario)
    closed = scenario.control is not None and scenario.control.enabled
    key = start_key(scenario) + ("/closed" if closed else "")
    model = build_model(scenario)
    start = _CACHE.get(key)
    if start is None:
        start = _compute(scenario, model, closed)
        _CACHE[key] = start
        while len(_CACHE) > CACHE_SIZE:
            _CACHE.popitem(last=False)
    _CACHE.move_to_end(key)
    model.thrust[:] = start.thrust
    controller = None
    if closed:
        controller = controller_from_design(start.design, model, ShipLimits.from_scenario(scenario),
                                            scenario.control.interval, x0=start.x0, u0=start.u0)
    return simulate(scenario, model=model, y0=start.state.copy(), controller=controller)
