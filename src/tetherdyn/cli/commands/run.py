"""`tetherdyn run SCENARIO`: integrate a scenario in time and write the result (netCDF)."""
from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any, Optional

from tetherdyn.cli import interrupts
from tetherdyn.cli.format import print_json, print_rows, say, warn
from tetherdyn.cli.options import (
    add_scenario_arguments,
    check_output,
    default_output,
    load_from_args,
    output_path,
)
from tetherdyn.cli.progress import RunProgress, announce_compile
from tetherdyn.cli.registry import command
from tetherdyn.errors import IntegrationError


def _arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_arguments(p, duration=True)
    p.add_argument("--out", type=output_path, metavar="FILE",
                   help="netCDF result file (default: results/<scenario name>.nc)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument(
        "--controller", type=Path, metavar="K.nc",
        help="feed back this LQR gain (from `tetherdyn control`) on the ship's thrust; ship bases only",
    )
    p.add_argument(
        "--checkpoint-interval", type=float, metavar="S",
        help="write a checkpoint (FILE's stem + '.checkpoint.nc', beside it) about every S simulated "
        "seconds (sets simulation.checkpoint_interval)",
    )
    p.add_argument(
        "--resume", action="store_true",
        help="continue from the checkpoint of an interrupted run of the same scenario",
    )


@command("run", "integrate a scenario in time and write the result (netCDF)", _arguments)
def cmd_run(args: argparse.Namespace) -> int:
    """Run the scenario; a failed run writes its partial result to FILE's stem + '.failed.nc'
    (an earlier good FILE is kept); a completed one removes the checkpoint and that file."""
    if args.checkpoint_interval is not None:
        args.overrides = [*args.overrides, f"simulation.checkpoint_interval={args.checkpoint_interval!r}"]
    scenario = load_from_args(args)
    out: Path = check_output("--out", args.out or default_output(scenario.name, ".nc"),
                             default=args.out is None)
    progress = RunProgress(enabled=not args.no_progress, label=scenario.name)
    try:
        return _run(args, scenario, out, progress)
    finally:
        progress.close()


def _run(args: argparse.Namespace, scenario, out: Path, progress: RunProgress) -> int:
    """cmd_run once the input is checked: the bar is drawn first, then the solver loaded."""
    progress.start(scenario.simulation.duration)
    with interrupts.deferred():  # Ctrl-C inside a library import acts after it
        from tetherdyn.control.run_scenario import run
        from tetherdyn.io.checkpoint import checkpoint_path, failed_path, read_checkpoint
        from tetherdyn.io.results import write_dataset
        from tetherdyn.jit_cache import CHAIN_KERNELS, RUN_KERNELS
        from tetherdyn.scenarios.loader import scenario_to_toml
        from tetherdyn.scenarios.schema.tether import TetherModel

    announce_compile(CHAIN_KERNELS if scenario.tether.model is TetherModel.inextensible else RUN_KERNELS,
                     progress.say)

    checkpoint = checkpoint_path(out)
    resume = read_checkpoint(checkpoint, scenario_to_toml(scenario)) if args.resume else None
    start = time.perf_counter()
    failure: Optional[IntegrationError] = None
    try:
        extra: dict[str, Any] = {}
        if scenario.simulation.checkpoint_interval is not None:
            extra["checkpoint"] = checkpoint
        if resume is not None:
            extra["resume"] = resume
        result = run(scenario, gain_file=args.controller, progress=progress, **extra)
    except IntegrationError as exc:
        failure, result = exc, exc.partial
    finally:
        progress.close()
    wall = time.perf_counter() - start

    written = None
    interrupts.check()  # a signal that library code swallowed: stop before writing
    if result is not None and getattr(result, "dataset", None) is not None:
        written = write_dataset(result.dataset, failed_path(out) if failure is not None else out)
        if failure is None:
            failed_path(out).unlink(missing_ok=True)
            checkpoint.unlink(missing_ok=True)

    summary = dict(getattr(result, "summary", None) or {})
    warnings = summary.pop("warnings", [])
    status = "failed" if failure is not None else getattr(result, "status", "completed")
    message = str(failure) if failure is not None else getattr(result, "message", "")
    solver = (summary.get("solver") or _dataset_attr(result, "solver_method")
              or scenario.simulation.solver.value)

    if args.json:
        print_json({"scenario": scenario.name, "status": status, "message": message, "solver": solver,
                    "wall_time_s": wall, "output": str(written) if written else None,
                    "warnings": warnings, "summary": summary})
    else:
        rows = [
            ("scenario", scenario.name),
            ("status", status + (f": {message}" if message and status != "completed" else "")),
            ("solver", solver),
            ("wall time", f"{wall:.3g} s"),
        ]
        rows += [(k, v) for k, v in summary.items() if k not in ("solver", "wall_time_s")]
        rows += [("warning", w) for w in warnings]
        rows.append(("written", str(written) if written else "nothing (no result)"))
        print_rows(rows)
    warn(warnings)
    if failure is not None or status == "failed":
        say(f"error: {message or 'integration failed'}")
        return 1
    return 0


def _dataset_attr(result: Any, name: str) -> Any:
    dataset = getattr(result, "dataset", None)
    attrs = getattr(dataset, "attrs", None) or {}
    return attrs.get(name)
