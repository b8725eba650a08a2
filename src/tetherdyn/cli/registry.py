"""The registry of subcommands: :class:`Command` records made by the :func:`command` decorator.

A subcommand is a module of :mod:`tetherdyn.cli.commands` holding ``cmd_NAME(args) -> int``
decorated with ``@command(name, help, arguments)``, where ``arguments(parser)`` adds its
options. :func:`load_command_modules` imports every such module, so adding a command never
edits the parser or :func:`tetherdyn.cli.main`. A command module keeps its heavy imports
(numpy, numba, xarray, the solvers, matplotlib) inside the command function, so that building
the parser (``tetherdyn --help``) stays fast.
"""
from __future__ import annotations

import argparse
import importlib
import pkgutil
from dataclasses import dataclass
from typing import Callable

COMMAND_PACKAGE = "tetherdyn.cli.commands"

Run = Callable[[argparse.Namespace], int]
Arguments = Callable[[argparse.ArgumentParser], None]


@dataclass(frozen=True)
class Command:
    """One subcommand: its ``name``, one-line ``help``, the function that runs it (returns the
    exit code), the function that adds its options, and whether it gets ``--json``."""

    name: str
    help: str
    run: Run
    add_arguments: Arguments
    json_option: bool = True


COMMANDS: dict[str, Command] = {}


def _no_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``arguments`` of a command without options of its own."""


def command(name: str, help: str, arguments: Arguments = _no_arguments, *,
            json_option: bool = True) -> Callable[[Run], Run]:
    """Register ``cmd_NAME(args) -> int`` as subcommand ``name``; ``arguments(parser)`` adds
    its options. Every command gets ``--json`` unless ``json_option`` is False."""

    def register(func: Run) -> Run:
        if name in COMMANDS:
            raise ValueError(f"command {name!r} registered twice")
        COMMANDS[name] = Command(name, help, func, arguments, json_option)
        return func

    return register


def load_command_modules() -> None:
    """Import every module of :mod:`tetherdyn.cli.commands` (each registers its command).

    A module that fails to import is a bug in tetherdyn: the error propagates."""
    package = importlib.import_module(COMMAND_PACKAGE)
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if not info.name.startswith("_"):
            importlib.import_module(f"{COMMAND_PACKAGE}.{info.name}")
