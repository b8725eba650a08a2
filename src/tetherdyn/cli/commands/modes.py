"""`tetherdyn modes SCENARIO`: natural modes by kind, real poles apart (tetherdyn.solvers.modes)."""
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from tetherdyn.cli import interrupts
from tetherdyn.cli.format import print_json
from tetherdyn.cli.options import (
    add_scenario_arguments,
    check_output,
    default_output,
    load_from_args,
    output_path,
)
from tetherdyn.cli.progress import Phases, announce_compile
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError

SEARCHED_PER_KIND = 6  # modes computed per mode listed: the axial ones lie far up the spectrum


def _mode_lines(tables) -> list[str]:
    """The oscillatory modes by kind (damping '-' where it is round-off: an undamped mode),
    then the real (overdamped) poles with their time constants."""
    lines = [f"{'kind':<13} {'mode':>4} {'period [s]':>11} {'damped [s]':>11} {'zeta':>8}"]
    for kind, rows in tables.oscillatory.items():
        for row in rows:
            zeta = "-" if row["damping_ratio"] is None else f"{row['damping_ratio']:.3g}"
            lines.append(f"{kind:<13} {row['mode']:>4} {row['period_s']:>11.5g} "
                         f"{row['damped_period_s']:>11.5g} {zeta:>8}")
        if not rows:
            lines.append(f"{kind:<13}    - (none among the modes computed)")
    for row in tables.real:
        lines.append(f"real pole     {row['mode']:>4} time constant {row['time_constant_s']:.4g} s "
                     f"({row['kind']})")
    if any(row["damping_ratio"] is None for rows in tables.oscillatory.values() for row in rows):
        lines.append("zeta '-': undamped (|Re(lambda)| is round-off, below 1e-9 |lambda|)")
    if tables.rigid:
        lines.append(f"rigid or constraint modes: {tables.rigid}")
    return lines


def _arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_arguments(p)
    p.add_argument("--count", type=int, default=5, metavar="K",
                   help="oscillatory modes listed per kind: in-plane, out-of-plane, axial (default 5)")
    p.add_argument("--wind", choices=("design", "still", "both"), default="both",
                   help="about the steady state in the design wind, in still air, or both (default)")
    p.add_argument("--plot", nargs="?", const="", metavar="DIR",
                   help="write figures of the listed mode shapes (default DIR: results/<scenario>_modes)")
    p.add_argument("--out", type=output_path, metavar="FILE",
                   help="netCDF file of the modes (one per condition: FILE's stem + _design/_still)")


@command("modes", "natural frequencies, damping ratios and mode shapes about the steady state", _arguments)
def cmd_modes(args: argparse.Namespace) -> int:
    if args.count < 1:
        raise ScenarioError(f"--count = {args.count}: must be at least 1")
    scenario = load_from_args(args)
    conditions = ("design", "still") if args.wind == "both" else (args.wind,)
    outs = {wind: check_output("--out", args.out.with_name(f"{args.out.stem}_{wind}{args.out.suffix or '.nc'}"))
            for wind in conditions} if args.out is not None else {}
    plot_dir = None
    if args.plot is not None:
        plot_dir = check_output("--plot", Path(args.plot) if args.plot else default_output(scenario.name, "_modes"),
                                folder=True, default=not args.plot)
    with Phases() as phase:
        phase("loading the model and solver")
        return _modes(args, scenario, conditions, outs, plot_dir, phase)


def _modes(args, scenario, conditions, outs: dict, plot_dir: Path | None, phase: Phases) -> int:
    """cmd_modes once the input is checked."""
    with interrupts.deferred():  # Ctrl-C inside a library import acts after it
        from tetherdyn.jit_cache import MODEL_KERNELS
        from tetherdyn.solvers.modes import mode_tables, modes

    announce_compile(MODEL_KERNELS)
    doc: dict = {"scenario": scenario.name}
    text = []
    for wind in conditions:
        phase(f"steady state and modes, {'design wind' if wind == 'design' else 'still air'}")
        ms = modes(scenario, SEARCHED_PER_KIND * args.count, wind=wind)
        tables = mode_tables(ms, args.count)
        entry = {**dataclasses.asdict(tables), "warnings": ms.warnings}
        if wind in outs:
            entry["output"] = str(ms.save(outs[wind]))
        if plot_dir is not None:
            from tetherdyn.plotting.linear import plot_modes

            listed = [row["mode"] for rows in tables.oscillatory.values() for row in rows]
            entry["plot"] = str(plot_modes(ms, plot_dir, listed + [row["mode"] for row in tables.real]))
        doc[ms.condition] = entry
        text += [f"{scenario.name}: {ms.condition}", *_mode_lines(tables)]
        text += [f"written: {entry[k]}" for k in ("output", "plot") if k in entry]
        text += [f"warning: {w}" for w in ms.warnings]
    if args.json:
        print_json(doc)
    else:
        print("\n".join(text))
    return 0
