"""tetherdyn: dynamics and control of tethered balloons.

The public API mirrors the command line::

    from tetherdyn import load_scenario, simulate, steady_state, linearize, modes, design_lqr
    scenario = load_scenario("vhatb", {"simulation.duration": 600.0})
    result = simulate(scenario)            # result.dataset is an xarray Dataset
    result = run("vhatb-ship")             # closed loop: builds the scenario's controller
    report = steady_state(scenario)        # equilibrium under the steady wind
    linear = linearize(scenario)           # M, C, K and A, B, C, D about it

Names are imported on first use, so that ``import tetherdyn`` (and the CLI's start-up)
does not pay for numba, xarray or sympy.

The package is layered (docs/architecture.md): ``physics`` and ``environment`` (forces and
the air), ``scenarios`` (the input schema), ``model`` (assembly), ``numerics`` (Jacobians,
tangent matrices, Newton), ``io``, ``solvers`` (simulate, steady, linearize, modes),
the analyses (``control``, ``analysis``, ``validation``, ``study``, ``energy``) and the
interfaces (``plotting``, ``cli``). A module imports only from its own layer or below.
"""
from __future__ import annotations

import importlib
from typing import Any

from tetherdyn.kernel_cache import use_keyed_cache_dir

__version__ = "0.1.0"

use_keyed_cache_dir()  # numba's cache folder keyed by the kernels' sources (kernel_cache)

_API = {
    "load_scenario": "tetherdyn.scenarios.loader",
    "scenario_to_toml": "tetherdyn.scenarios.loader",
    "Scenario": "tetherdyn.scenarios.schema.scenario",
    "build_model": "tetherdyn.model.build",
    "simulate": "tetherdyn.solvers.simulate",
    "run": "tetherdyn.control.run_scenario",
    "solve_steady": "tetherdyn.solvers.steady",
    "steady_state": "tetherdyn.analysis.steady_report",
    "length_for_altitude": "tetherdyn.analysis.steady_report",
    "linearize": "tetherdyn.solvers.linearize",
    "LinearModel": "tetherdyn.solvers.linearize",
    "modes": "tetherdyn.solvers.modes",
    "design_lqr": "tetherdyn.control.lqr",
    "read_dataset": "tetherdyn.io.results",
    "write_dataset": "tetherdyn.io.results",
}

__all__ = ["__version__", *_API]


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562)."""
    if name not in _API:
        raise AttributeError(f"module 'tetherdyn' has no attribute {name!r}")
    value = getattr(importlib.import_module(_API[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_API})
