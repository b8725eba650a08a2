"""`tetherdyn worst-case SCENARIO`: the worst 1-cos gust over duration, amplitude profile, axis
and loop, searched on Dask (tetherdyn.sweep.worst)."""
from __future__ import annotations

import argparse
import math

from tetherdyn.cli import interrupts
from tetherdyn.cli.commands.sweep import add_cluster_arguments
from tetherdyn.cli.format import print_json
from tetherdyn.cli.options import add_scenario_arguments, check_output, default_output, load_from_args
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError


def _arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_arguments(p)
    p.add_argument("--durations", metavar="LO:HI",
                   help="range of the gust duration [s] (default: half the shortest to twice the longest "
                        "period of the relevant modes)")
    p.add_argument("--profile", action="append", default=[], metavar="NAME=LO:HI:TAPER:A",
                   help="an amplitude profile: band LO-HI [m] with TAPER [m] and amplitude A [m/s], or "
                        "NAME=full:A; repeatable (default: the scenario's gusts and the full height)")
    p.add_argument("--axes", default="x,y", metavar="x,y", help="gust axes (default x,y)")
    p.add_argument("--loops", metavar="open,closed",
                   help="loops (default: open and closed when the scenario has a [control] table)")
    p.add_argument("--coarse", type=int, default=8, metavar="N",
                   help="durations of the coarse grid (default 8)")
    p.add_argument("--refine", type=int, default=2, metavar="K",
                   help="local maxima refined per objective and loop (default 2)")
    p.add_argument("--max-evaluations", type=int, default=8, metavar="M",
                   help="runs per refinement (default 8)")
    p.add_argument("--xtol", type=float, default=0.02, metavar="R",
                   help="relative tolerance in the duration of a refinement (default 0.02)")
    p.add_argument("--extend", type=int, default=3, metavar="E",
                   help="durations added at most beyond an end of the range where a maximum lies, "
                        "by the grid's ratio (default 3; 0: the range is kept)")
    p.add_argument("--start", type=float, default=60.0, metavar="S", help="gust start [s] (default 60)")
    p.add_argument("--after", type=float, metavar="S",
                   help="simulated time after the gust [s] (default: twice the longest relevant period)")
    add_cluster_arguments(p)


def _choices(text: str, option: str, allowed: tuple[str, ...]) -> tuple[str, ...]:
    items = tuple(dict.fromkeys(i.strip() for i in text.split(",") if i.strip()))
    bad = [i for i in items if i not in allowed]
    if bad or not items:
        raise ScenarioError(f"{option} = {text!r}: allowed are {', '.join(allowed)} (comma-separated)")
    return items


def _positive(value, option: str, *, integer: bool = False, zero: bool = False) -> None:
    ok = value is None or (math.isfinite(value) and (value >= 0 if zero else value > 0))
    if not ok:
        raise ScenarioError(f"{option} = {value}: must be {'at least 0' if zero else 'positive'}"
                            f"{' (an integer)' if integer else ''}")


def _setup(args: argparse.Namespace, scenario):
    """The search set-up of the command line, every option checked before anything runs."""
    from tetherdyn.scenarios.loader import parse_override  # noqa: PLC0415
    from tetherdyn.solvers.modes import modes  # noqa: PLC0415 (start-up: imported when run)
    from tetherdyn.sweep import worst  # noqa: PLC0415

    checks = ((args.coarse, "--coarse", False), (args.refine, "--refine", True),
              (args.max_evaluations, "--max-evaluations", False), (args.xtol, "--xtol", False),
              (args.extend, "--extend", True), (args.start, "--start", True), (args.after, "--after", False))
    for value, option, zero in checks:
        _positive(value, option, zero=zero)
    if args.coarse < 3:
        raise ScenarioError(f"--coarse = {args.coarse}: at least 3 durations")
    has_control = scenario.control is not None
    axes = _choices(args.axes, "--axes", tuple(worst.AXES))
    loops = _choices(args.loops or ("open,closed" if has_control else "open"), "--loops",
                     ("open", "closed") if has_control else ("open",))
    profiles = tuple(worst.parse_profile(p) for p in args.profile) or worst.profiles_of(scenario)
    if not profiles:
        raise ScenarioError(f"scenario {scenario.name!r} has no gust to take a profile from: give --profile")
    table = worst.relevant_modes(modes(scenario, 20).table())
    if args.durations is not None:
        lo, sep, hi = args.durations.partition(":")
        try:
            durations = (float(lo), float(hi))
        except ValueError:
            durations = (math.nan, math.nan)
        if not sep or not 0 < durations[0] < durations[1] < math.inf:
            raise ScenarioError(f"--durations = {args.durations!r}: expected LO:HI in s, 0 < LO < HI")
    else:
        durations = worst.duration_range(table)
    after = args.after if args.after is not None else 2.0 * max(m["period_s"] for m in table)
    space = worst.SearchSpace(durations, profiles, axes, loops, args.coarse, args.refine,
                              args.max_evaluations, args.xtol, args.extend)
    overrides = dict(parse_override(item) for item in args.overrides)
    return worst.WorstCaseSetup(args.scenario, overrides, space, args.start, after, tuple(table)), has_control


@command("worst-case", "search the worst 1-cos gust (duration, profile, axis, loop) for stress and altitude",
         _arguments)
def cmd_worst_case(args: argparse.Namespace) -> int:
    with interrupts.deferred():  # Ctrl-C inside a library import acts after it
        from tetherdyn.io.results import write_json_atomic  # noqa: PLC0415 (start-up)
        from tetherdyn.sweep.execute import ClusterOptions, Progress, Runner, dask_client  # noqa: PLC0415
        from tetherdyn.sweep.store import Store  # noqa: PLC0415
        from tetherdyn.sweep.worst import find_worst, write_search  # noqa: PLC0415

    scenario = load_from_args(args)
    out = check_output("--out", args.out or default_output(scenario.name, "-worst"), folder=True,
                       default=args.out is None)
    setup, has_control = _setup(args, scenario)
    store = Store(out)
    bar = Progress(None, enabled=not args.no_progress, label="worst-case runs")
    try:  # Ctrl-C and SIGTERM (tetherdyn.cli.main) stop the cluster; finished runs stay stored
        with dask_client(ClusterOptions(args.scheduler, args.workers)) as client:
            result = find_worst(setup, Runner(client, store, bar), has_control)
    except KeyboardInterrupt:
        raise KeyboardInterrupt(f"the runs finished are kept in {store.runs}; "
                                "the same command resumes") from None
    finally:
        bar.close()
    doc = write_search(result, setup, store)
    write_json_atomic(doc, out / "worst.json")
    if args.json:
        print_json(doc)
    else:
        print("\n".join(doc["summary"]))
        print(f"written: {out / 'worst.json'}, {doc['evaluations_table']}, {doc['table']}")
    return 0
