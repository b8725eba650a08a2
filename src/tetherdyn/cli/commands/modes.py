"""`tetherdyn modes SCENARIO`: natural frequencies, damping and mode shapes (tetherdyn.solvers.modes)."""
from __future__ import annotations

import argparse
from pathlib import Path

from tetherdyn.cli.format import print_json
from tetherdyn.cli.options import (
    add_scenario_arguments,
    check_output,
    default_output,
    load_from_args,
    output_path,
)
from tetherdyn.cli.progress import announce_compile
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError


def _arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_arguments(p)
    p.add_argument("--count", type=int, default=10, metavar="K", help="number of modes (default 10)")
    p.add_argument("--wind", choices=("design", "still", "both"), default="both",
                   help="about the steady state in the design wind, in still air, or both (default)")
    p.add_argument("--plot", nargs="?", const="", metavar="DIR",
                   help="write mode-shape figures (default DIR: results/<scenario>_modes)")
    p.add_argument("--out", type=output_path, metavar="FILE",
                   help="netCDF file of the modes (one per condition: FILE's stem + _design/_still)")


@command("modes", "natural frequencies, damping ratios and mode shapes about the steady state", _arguments)
def cmd_modes(args: argparse.Namespace) -> int:
    if args.count < 1:
        raise ScenarioError(f"--count = {args.count}: must be at least 1")
    scenario = load_from_args(args)
    from tetherdyn.solvers.modes import modes

    conditions = ("design", "still") if args.wind == "both" else (args.wind,)
    outs = {wind: check_output("--out", args.out.with_name(f"{args.out.stem}_{wind}{args.out.suffix or '.nc'}"))
            for wind in conditions} if args.out is not None else {}
    plot_dir = None
    if args.plot is not None:
        plot_dir = check_output("--plot", Path(args.plot) if args.plot else default_output(scenario.name, "_modes"),
                                folder=True, default=not args.plot)
    from tetherdyn.jit_cache import MODEL_KERNELS

    announce_compile(MODEL_KERNELS)
    doc: dict = {"scenario": scenario.name}
    text = []
    for wind in conditions:
        ms = modes(scenario, args.count, wind=wind)
        entry = {"modes": ms.table(), "warnings": ms.warnings}
        if wind in outs:
            entry["output"] = str(ms.save(outs[wind]))
        if plot_dir is not None:
            from tetherdyn.plotting.linear import plot_modes

            entry["plot"] = str(plot_modes(ms, plot_dir))
        doc[ms.condition] = entry
        text.append(f"{scenario.name}: {ms.condition}")
        text.append(f"{'mode':>4}  {'label':<13} {'f [Hz]':>11} {'period [s]':>11} {'zeta':>8}")
        for row in entry["modes"]:
            text.append(f"{row['mode']:>4}  {row['label']:<13} {row['frequency_hz']:>11.5g} "
                        f"{row['period_s']:>11.5g} {row['damping_ratio']:>8.3g}")
        text += [f"written: {entry[k]}" for k in ("output", "plot") if k in entry]
        text += [f"warning: {w}" for w in ms.warnings]
    if args.json:
        print_json(doc)
    else:
        print("\n".join(text))
    return 0
