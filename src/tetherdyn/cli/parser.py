"""The argument parser, built from the registry (:mod:`tetherdyn.cli.registry`)."""
from __future__ import annotations

import argparse

from tetherdyn.cli import registry
from tetherdyn.cli.format import PROG

TRACEBACK_ENV = "TETHERDYN_TRACEBACK"


class _Formatter(argparse.HelpFormatter):
    """Help layout that keeps command names and their help on one line (argparse counts the
    sub-command names two columns short, so long names would wrap)."""

    def __init__(self, prog: str):
        super().__init__(prog, max_help_position=28)

    def add_argument(self, action: argparse.Action) -> None:
        super().add_argument(action)
        if isinstance(action, argparse._SubParsersAction) and hasattr(self, "_action_max_length"):
            self._action_max_length += 2


def build_parser() -> argparse.ArgumentParser:
    """``tetherdyn [--version] [--traceback] COMMAND ...`` with every registered command."""
    from tetherdyn import __version__

    registry.load_command_modules()
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Dynamics of tethered balloons: 3-D lumped-parameter tether, balloon and base.",
        epilog="`tetherdyn COMMAND --help` describes a command.",
        formatter_class=_Formatter,
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.add_argument("--traceback", action="store_true",
                        help=f"show the traceback of an internal error (or set {TRACEBACK_ENV}=1)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for cmd in registry.COMMANDS.values():
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help, formatter_class=_Formatter)
        cmd.add_arguments(p)
        p.add_argument("--traceback", action="store_true", default=argparse.SUPPRESS,
                       help="show the traceback of an internal error")
        if cmd.json_option:
            p.add_argument("--json", action="store_true", help="machine-readable output on stdout")
        p.set_defaults(_command=cmd)
    return parser
