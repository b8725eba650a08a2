"""Warm-up after install: compile (or load) every cached numba kernel the main paths use.

``tetherdyn warm-up`` (run by ``make .venv``) integrates a few built-in scenarios for a
simulated second and finds one set of modes, so that the native Radau IIA, the right-hand
side, the analytic Jacobian, the steady state, the ship base, continuous turbulence and
the inextensible chain are in numba's cache before the first real command; see :mod:`tetherdyn.jit_cache`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

from tetherdyn.jit_cache import CHAIN_KERNELS, RUN_KERNELS, cold_kernels, compile_seconds
from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.solvers.modes import modes
from tetherdyn.solvers.simulate import simulate

# (scenario, what it compiles): each integrated open loop for WARM_DURATION simulated seconds.
WARM_RUNS = (("vhatb", {}, "native Radau IIA, right-hand side, Jacobian, steady state"),
             ("vhatb-ship", {}, "ship base"),
             ("vhatb", {"environment.turbulence.seed": 1}, "turbulence generation and spline"),
             ("hanging-chain-inextensible", {}, "inextensible chain"))
WARM_DURATION = 1.0  # s simulated


@dataclass(frozen=True)
class WarmUp:
    """What a warm-up did: wall time [s] in all and numba's compile/load share of it."""

    seconds: float
    compile_s: float
    cold_before: list[str]


def warm_up() -> WarmUp:
    """Run the warm-up paths once (their results are discarded)."""
    started, compiled = time.perf_counter(), compile_seconds()
    cold = cold_kernels((*RUN_KERNELS, *CHAIN_KERNELS))
    for name, changes, _ in WARM_RUNS:
        changes = {**changes, "simulation.duration": WARM_DURATION}
        scenario = load_scenario(name, changes)
        if scenario.control is not None:
            scenario = load_scenario(name, {**changes, "control.enabled": False})
        simulate(scenario)
    modes(load_scenario("vhatb"))
    return WarmUp(time.perf_counter() - started, compile_seconds() - compiled, cold)
