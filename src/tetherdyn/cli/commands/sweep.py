"""`tetherdyn sweep SCENARIO`: scenario keys over a grid, a Latin hypercube or a list, on Dask
(tetherdyn.sweep); `tetherdyn worst-case SCENARIO`: the worst 1-cos gust searched."""
from __future__ import annotations

import argparse
import sys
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
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError


def add_cluster_arguments(p: argparse.ArgumentParser) -> None:
    """--scheduler, --workers, --out, --no-progress: shared by sweep and worst-case."""
    p.add_argument("--out", type=output_path, metavar="DIR",
                   help="output folder; runs stored there are not run again "
                        "(default: results/<scenario>-sweep)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on this Dask scheduler (e.g. tcp://host:8786) instead of a local cluster")
    p.add_argument("--workers", type=int, default=2, metavar="N",
                   help="processes of the local cluster, one thread each (default 2)")
    p.add_argument("--no-progress", action="store_true", help="no progress on stderr")


def _arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_arguments(p)
    p.add_argument("--vary", action="append", default=[], metavar="KEY=VALUES",
                   help="a factor: KEY=v1,v2,... (grid of every combination) or KEY=lo:hi (with --lhs); "
                        "repeatable; values read as TOML like --set")
    p.add_argument("--lhs", type=int, metavar="N",
                   help="N points of a Latin hypercube over the KEY=lo:hi ranges")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the Latin hypercube (default 0)")
    p.add_argument("--list", type=Path, metavar="FILE.csv",
                   help="the runs as a CSV table: a header of keys, one run per row")
    p.add_argument("--seeds", type=int, metavar="N",
                   help="Monte Carlo: every point with environment.turbulence.seed = 0..N-1")
    p.add_argument("--open-and-closed", action="store_true",
                   help="every point open loop (control.enabled=false) and closed loop (true)")
    add_cluster_arguments(p)


def sweep_points(args: argparse.Namespace) -> list[dict]:
    """The points of ``--vary`` / ``--lhs`` / ``--list``, expanded by ``--seeds`` and
    ``--open-and-closed``."""
    from tetherdyn.sweep import design, spec  # noqa: PLC0415 (start-up: imported when run)

    if args.list is not None and (args.vary or args.lhs is not None):
        raise ScenarioError("--list gives the runs itself: use it without --vary and --lhs")
    if args.list is not None:
        points = spec.read_list(args.list)
    else:
        factors = [spec.parse_vary(v) for v in args.vary]
        keys = [f.key for f in factors]
        if len(set(keys)) != len(keys):
            raise ScenarioError(f"--vary: a key is given twice ({', '.join(keys)})")
        if args.lhs is not None:
            if not factors:
                raise ScenarioError("--lhs needs at least one --vary KEY=lo:hi")
            points = design.latin_hypercube(factors, args.lhs, args.seed)
        else:
            points = design.grid(factors)
    if not points or points == [{}] and args.seeds is None and not args.open_and_closed:
        raise ScenarioError("nothing to sweep: give --vary KEY=v1,v2,..., --list FILE.csv, --seeds N "
                            "or --open-and-closed")
    return design.expand(points, args.seeds, args.open_and_closed)


@command("sweep", "run a scenario over a grid, Latin hypercube or list of key values (on Dask)", _arguments)
def cmd_sweep(args: argparse.Namespace) -> int:
    with interrupts.deferred():  # Ctrl-C inside a library import acts after it
        from tetherdyn.scenarios.loader import parse_override  # noqa: PLC0415 (start-up)
        from tetherdyn.sweep import spec  # noqa: PLC0415
        from tetherdyn.sweep.execute import ClusterOptions, Interrupted, run_sweep  # noqa: PLC0415
        from tetherdyn.sweep.store import Store  # noqa: PLC0415

    base = load_from_args(args)  # the base scenario and --set checked first
    points = sweep_points(args)
    overrides = dict(parse_override(item) for item in args.overrides)
    tasks = spec.resolve(spec.SweepSpec(args.scenario, points, overrides))
    out = check_output("--out", args.out or default_output(base.name, "-sweep"), folder=True,
                       default=args.out is None)
    store = Store(out)
    try:  # Ctrl-C and SIGTERM (tetherdyn.cli.main) stop the cluster; finished runs stay stored
        records, ran = run_sweep(tasks, store, ClusterOptions(args.scheduler, args.workers),
                                 progress=not args.no_progress)
    except Interrupted as exc:
        raise KeyboardInterrupt(f"{exc.finished} of {exc.total} runs finished and kept in "
                                f"{store.runs}; the same command resumes") from None
    paths = store.write_outputs(records)
    failed = [r for r in records if r.status != "completed"]
    unique = len({t.run_id for t in tasks})
    report = {"scenario": base.name, "runs": len(records), "ran": ran, "reused": unique - ran,
              "failed": len(failed), "out": str(out), **paths}
    if args.json:
        print_json(report)
    else:
        for k, v in report.items():
            print(f"{k:<9} {v}")
    for r in failed:
        print(f"tetherdyn: run {r.run_id} {r.inputs} {r.status}: {r.message}", file=sys.stderr)
    return 1 if failed else 0
