"""`tetherdyn steady SCENARIO`: the steady state under the steady wind (tetherdyn.solvers.steady)."""
from __future__ import annotations

import argparse
from pathlib import Path

from tetherdyn.cli import interrupts
from tetherdyn.cli.format import print_json, print_rows, say
from tetherdyn.cli.options import (
    about_option,
    add_scenario_arguments,
    check_output,
    default_output,
    load_from_args,
    output_path,
)
from tetherdyn.cli.progress import Phases, announce_compile
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError

MAX_ITERATIONS = 100  # default of --max-iterations (tetherdyn.solvers.steady.solve_steady's)


def _arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_arguments(p)
    p.add_argument("--target-altitude", type=float, metavar="Z",
                   help="find the unstretched tether length that puts the balloon at Z [m]")
    p.add_argument("--out", type=output_path, metavar="FILE", help="write the steady state (netCDF)")
    p.add_argument("--plot", nargs="?", const="", metavar="DIR",
                   help="write steady_shape.png and steady_tension.png (default DIR: "
                        "results/<scenario>_steady_plots)")
    p.add_argument("--max-iterations", type=int, default=MAX_ITERATIONS, metavar="N",
                   help="Newton iterations allowed for one start of the steady solve (default 100)")
    p.add_argument("--initial", type=Path, metavar="FILE.nc",
                   help="start the steady solve from the positions in FILE.nc (a `steady --out` "
                        "file or a run's results, last sample; another N is interpolated)")
    p.add_argument("--convergence", action="store_true",
                   help="also compare the discrete steady state with the continuous cable "
                        "(shooting) for N = 4, 8, 16, 32, 64 (balloon scenarios)")


@command("steady", "steady state under the steady wind: shape, tensions, blow-down, checks", _arguments)
def cmd_steady(args: argparse.Namespace) -> int:
    scenario = load_from_args(args)
    if args.out is not None:
        check_output("--out", args.out)
    plot_dir = None
    if args.plot is not None:
        plot_dir = check_output("--plot", Path(args.plot) if args.plot else
                                default_output(scenario.name, "_steady_plots"), folder=True,
                                default=not args.plot)
    if args.max_iterations < 1:
        raise ScenarioError(f"--max-iterations = {args.max_iterations}: must be a positive integer")
    if args.target_altitude is not None and (args.initial is not None or args.max_iterations != MAX_ITERATIONS):  # noqa: E501
        raise ScenarioError("--initial and --max-iterations cannot be combined with "
                            "--target-altitude (the length search makes its own starts)")
    with Phases() as phase:
        phase("loading the model and solver")
        return _steady(args, scenario, plot_dir, phase)


def _steady(args: argparse.Namespace, scenario, plot_dir: Path | None, phase: Phases) -> int:
    """cmd_steady once the input is checked."""
    with interrupts.deferred():  # Ctrl-C inside a library import acts after it
        from tetherdyn.analysis.steady_report import initial_guess, length_for_altitude, steady_state
        from tetherdyn.jit_cache import MODEL_KERNELS
        from tetherdyn.model.build import build_model

    announce_compile(MODEL_KERNELS)
    model = build_model(scenario)
    q0 = None
    if args.initial is not None:
        with about_option("--initial", args.initial):
            q0 = initial_guess(args.initial, model)
    doc: dict = {}
    phase("steady state" if args.target_altitude is None else
          f"tether length for a balloon at {args.target_altitude:g} m")
    if args.target_altitude is not None:
        with about_option("--target-altitude", f"{args.target_altitude:g}"):
            found = length_for_altitude(scenario, args.target_altitude)
        report = found.report
        doc["target_altitude_m"] = found.target
        doc["length_for_target_m"] = found.length
        doc["length_search"] = [{"length_m": L, "balloon_altitude_m": z} for L, z in found.history]
    else:
        report = steady_state(scenario, model=model, q0=q0, max_iterations=args.max_iterations)
    summary = report.summary()
    doc.update(summary)
    if args.convergence:
        from tetherdyn.analysis.cable import convergence_study

        phase("convergence to the continuous cable")
        with about_option("--convergence"):
            doc["convergence"] = convergence_study(scenario).as_dict()
    if args.out is not None:
        doc["output"] = str(report.save(args.out))
    if plot_dir is not None:
        from tetherdyn.plotting.linear import plot_steady

        phase("figures")
        doc["plots"] = [str(f) for f in plot_steady(report, plot_dir)]
    if args.json:
        print_json(doc)
    else:
        rows = [(k, v) for k, v in doc.items() if k not in ("warnings", "length_search", "convergence")]
        if "convergence" in doc:
            c = doc["convergence"]
            for n, e, t in zip(c["elements"], c["balloon_error_m"], c["tension_error_N"]):
                rows.append((f"N = {n}", f"balloon error {e:.4g} m, tension error {t:.4g} N"))
            rows.append(("observed order", c["observed_order"]))
        print_rows(rows, summary["warnings"])
    if not report.converged:
        say(f"error: {report.message}")
        return 1
    return 0
