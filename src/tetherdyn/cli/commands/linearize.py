"""`tetherdyn linearize SCENARIO --out FILE`: the linear model about the steady state."""
from __future__ import annotations

import argparse

from tetherdyn.cli import interrupts
from tetherdyn.cli.format import print_json, print_rows
from tetherdyn.cli.options import (
    add_scenario_arguments,
    check_output,
    default_output,
    load_from_args,
    output_path,
)
from tetherdyn.cli.progress import Phases, announce_compile
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError, SteadyStateError


def _arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_arguments(p)
    p.add_argument("--out", type=output_path, metavar="FILE",
                   help="netCDF file for the linear model (default: results/<scenario>_linear.nc)")
    p.add_argument("--method", choices=("closed-form", "numerical", "both"), default="closed-form",
                   help="route: closed-form matrices (default; numerical for the inextensible "
                        "chain), numerical differences, or both (compared; the closed form is written)")


@command("linearize", "linear model (M, C, K and A, B, C, D) about the steady state", _arguments)
def cmd_linearize(args: argparse.Namespace) -> int:
    scenario = load_from_args(args)
    out = check_output("--out", args.out or default_output(scenario.name, "_linear.nc"),
                       default=args.out is None)
    with Phases() as phase:
        phase("loading the model and solver")
        return _linearize(args, scenario, out, phase)


def _linearize(args: argparse.Namespace, scenario, out, phase: Phases) -> int:
    """cmd_linearize once the input is checked (``--method both`` against the model first)."""
    with interrupts.deferred():  # Ctrl-C inside a library import acts after it
        import numpy as np

        from tetherdyn.jit_cache import MODEL_KERNELS
        from tetherdyn.model.build import build_model
        from tetherdyn.solvers.linearize import compare, linearize
        from tetherdyn.solvers.steady import has_closed_form, solve_steady

    model = build_model(scenario)
    closed = has_closed_form(model)
    if args.method == "both" and not closed:
        raise ScenarioError(f"--method both: tether.model = {scenario.tether.model.value!r} has no "
                            "closed form; use --method numerical")
    announce_compile(MODEL_KERNELS)
    phase("steady state")
    steady = solve_steady(model)
    if not steady.converged:
        raise SteadyStateError(f"scenario {scenario.name!r}: no steady state to linearise about "
                               f"({steady.message})")
    method = "numerical" if args.method == "numerical" or not closed else "closed-form"
    phase(f"linearisation ({method})")
    lm = linearize(model, method, steady=steady)
    doc = {"scenario": scenario.name, "method": lm.method, "states": lm.n_states,
           "dof": lm.n_dof, "inputs": lm.input_names, "outputs": lm.output_names,
           "n_control": lm.n_control, "u0": lm.u0.tolist(),
           "y0": dict(zip(lm.output_names, lm.y0.tolist())),
           "max_real_eigenvalue": float(np.max(np.linalg.eigvals(lm.A).real)),
           "route_time_s": lm.info["route_time_s"]}
    if args.method == "both":
        phase("linearisation (numerical, for the comparison)")
        other = linearize(model, "numerical", steady=steady)
        doc["agreement"] = compare(other, lm)
        doc["numerical_route_time_s"] = other.info["route_time_s"]
    doc["output"] = str(lm.save(out))
    if args.json:
        print_json({**doc, "warnings": lm.warnings})
    else:
        rows = [(k, v) for k, v in doc.items() if k != "agreement"]
        for name, values in doc.get("agreement", {}).items():
            rows.append((f"agreement {name}", f"norm {values['norm']:.2e}, entries {values['entry']:.2e}"))
        print_rows(rows, lm.warnings)
    return 0
