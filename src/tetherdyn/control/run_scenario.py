"""``run(scenario)``: a scenario simulated as its file says, closed loop when ``[control]`` is on.

:func:`tetherdyn.solvers.simulate.simulate` integrates with the controller it is given and
nothing else (the solver layer knows no control design); this façade builds the scenario's
own controller (:func:`~tetherdyn.control.closed_loop.controller_for`: the gain file, or an
LQR designed now) and passes it on. ``tetherdyn run`` and the public ``tetherdyn.run`` use it.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from tetherdyn.model.build import build_model
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.solvers.simulate import SimulationResult, simulate
from tetherdyn.solvers.steady import as_scenario


def run(scenario: Scenario | str | Path, *, gain_file: Path | None = None,
        **options: Any) -> SimulationResult:
    """Simulate ``scenario`` (a Scenario, a built-in name or a TOML path) with its controller
    when ``control.enabled`` (or a ``gain_file`` is given); ``options`` go to ``simulate``
    (duration, progress, checkpoint, resume, model, y0, controller)."""
    scenario = as_scenario(scenario)
    control_on = scenario.control is not None and scenario.control.enabled
    if options.get("controller") is None and (control_on or gain_file is not None):
        from tetherdyn.control.closed_loop import controller_for  # noqa: PLC0415 (start-up of open-loop runs)

        options["model"] = options.get("model") or build_model(scenario)
        options["controller"] = controller_for(scenario, options["model"], gain_file=gain_file)
    return simulate(scenario, **options)
