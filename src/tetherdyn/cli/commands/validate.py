"""`tetherdyn validate`: run the theory-vs-model cases of :mod:`tetherdyn.validation`."""
from __future__ import annotations

import argparse
from pathlib import Path

from tetherdyn.cli.format import print_json
from tetherdyn.cli.options import about_option, check_output, output_path
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--case", dest="cases", action="append", metavar="NAME",
                   help="run only this case (repeatable; see --list)")
    p.add_argument("--fast", action="store_true", help="only the fast cases (those the test suite runs)")
    p.add_argument("--list", action="store_true", help="list the cases and exit")
    p.add_argument("--plots", type=output_path, metavar="DIR", help="draw each case's figure into DIR")
    p.add_argument("--markdown", type=Path, metavar="FILE",
                   help="write the results table (and the plots' links) into FILE between its "
                        "'<!-- validation-results:begin/end -->' lines")


@command("validate", "compare the model with theory: each case's values, errors and tolerances",
         _arguments)
def cmd_validate(args: argparse.Namespace) -> int:
    from tetherdyn.validation import cases, run_cases
    from tetherdyn.validation.report import counts, text_report, update_markdown

    registry = cases()
    if args.list:
        rows = [{"name": c.name, "speed": "fast" if c.fast else "slow", "title": c.title}
                for c in registry.values()]
        if args.json:
            print_json(rows)
        else:
            width = max(len(r["name"]) for r in rows)
            for r in rows:
                print(f"{r['name']:<{width}}  {r['speed']}  {r['title']}")
        return 0
    unknown = [n for n in args.cases or [] if n not in registry]
    if unknown:
        raise ScenarioError(f"--case {unknown[0]!r}: no such validation case",
                            [f"known cases: {', '.join(registry)}"])
    if args.markdown is not None and not args.markdown.is_file():
        raise ScenarioError(f"--markdown {str(args.markdown)!r}: file not found")
    if args.markdown is not None:
        check_output("--markdown", args.markdown)
    if args.plots is not None:
        check_output("--plots", args.plots, folder=True)
    results = run_cases(args.cases, plots_dir=args.plots, fast_only=args.fast)
    if args.markdown is not None:
        with about_option("--markdown"):
            update_markdown(args.markdown, results)
    tally = counts(results)
    if args.json:
        print_json({"passed": tally["failed"] == 0, "counts": tally,
                    "cases": [r.as_dict() for r in results]})
    else:
        print(text_report(results))
    return 1 if tally["failed"] else 0
