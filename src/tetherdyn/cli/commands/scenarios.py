"""`tetherdyn scenarios [list | show NAME]`: the built-in scenarios."""
from __future__ import annotations

import argparse
import sys

from tetherdyn.cli.format import print_json
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "action", nargs="?", choices=("list", "show"), default="list", help="list (default) or show NAME"
    )
    p.add_argument("name", nargs="?", metavar="NAME", help="built-in scenario to show")


@command("scenarios", "list the built-in scenarios, or show one as shipped", _arguments)
def cmd_scenarios(args: argparse.Namespace) -> int:
    from tetherdyn.scenarios.loader import builtin_text, list_builtin

    if args.action == "list":
        if args.name is not None:
            raise ScenarioError(
                f"unexpected argument {args.name!r}; did you mean `tetherdyn scenarios show {args.name}`?"
            )
        items = list_builtin()
        if args.json:
            print_json([{"name": n, "description": d} for n, d in items])
        else:
            width = max((len(n) for n, _ in items), default=0)
            for name, description in items:
                print(f"{name:<{width}}  {description}")
        return 0
    if args.name is None:
        names = ", ".join(n for n, _ in list_builtin())
        raise ScenarioError("`tetherdyn scenarios show` needs a NAME", [f"built-in scenarios: {names}"])
    text = builtin_text(args.name)
    if args.json:
        print_json({"name": args.name, "toml": text})
    else:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
    return 0
