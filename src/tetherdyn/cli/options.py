"""Options shared by the commands: the scenario with its ``--set`` overrides, and output
paths, each checked (:func:`check_output`) before any computing starts."""
from __future__ import annotations

import argparse
import contextlib
import os
from pathlib import Path
from typing import Any, Iterator

from tetherdyn.errors import ScenarioError

NAME_MAX = 255  # bytes per path component on the usual file systems


def add_scenario_arguments(p: argparse.ArgumentParser, duration: bool = False) -> None:
    """SCENARIO plus ``--set KEY=VALUE`` (and ``--duration S``): for every command that loads one."""
    p.add_argument("scenario", metavar="SCENARIO",
                   help="built-in name (see `tetherdyn scenarios`) or path to a TOML file")
    if duration:
        p.add_argument(
            "--duration", type=float, metavar="S", help="simulated time [s] (sets simulation.duration)"
        )
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario value, VALUE read as TOML (e.g. --set tether.elements=10); repeatable",
    )


def load_from_args(args: argparse.Namespace):
    """The scenario named by ``args.scenario`` with ``--set`` and ``--duration`` applied."""
    from tetherdyn.scenarios.loader import load_scenario, parse_override

    overrides: dict[str, Any] = dict(parse_override(item) for item in args.overrides)
    if getattr(args, "duration", None) is not None:
        overrides["simulation.duration"] = args.duration
    return load_scenario(args.scenario, overrides or None)


def output_path(text: str) -> Path:
    """argparse ``type`` of an output path: refuses an empty one or a NUL byte."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path: give a file or folder name")
    if "\0" in text:
        raise argparse.ArgumentTypeError(f"{text!r}: a path cannot hold a NUL byte")
    return Path(text)


def default_output(stem: str, suffix: str) -> Path:
    """``results/<stem><suffix>``, the default output of a command; ``stem`` is a scenario
    name, which the schema keeps to a safe file stem, so the path stays inside results/."""
    from tetherdyn.scenarios.fields import NAME_PATTERN, NAME_RULE

    if not NAME_PATTERN.fullmatch(stem):
        raise ScenarioError(f"name = {stem!r}: must be {NAME_RULE}")
    return Path("results") / f"{stem}{suffix}"


def check_output(option: str, path: Path, *, folder: bool = False, default: bool = False) -> Path:
    """Refuse an output ``path`` (a file, or a ``folder``) that cannot be written, before any
    computing: a ScenarioError naming the option, the value and the problem. Missing parent
    folders are fine (they are made on writing) as long as the nearest existing one is a
    writable folder."""

    def refuse(problem: str) -> ScenarioError:
        return ScenarioError(f"{option} {str(path)!r}{' (the default)' if default else ''}: {problem}")

    text = str(path)
    if not text or "\0" in text:
        raise refuse("not a path (empty, or holds a NUL byte)")
    if any(len(os.fsencode(part)) > NAME_MAX for part in path.parts):
        raise refuse(f"a name in the path is longer than {NAME_MAX} bytes")
    if path.exists() or path.is_symlink():
        if folder and not path.is_dir():
            raise refuse("is a file, not a folder")
        if not folder and path.is_dir():
            raise refuse("is a folder, not a file")
        if not folder and not path.is_file():
            raise refuse("is not a regular file")
        if not os.access(path, os.W_OK | (os.X_OK if folder else 0)):
            raise refuse("is not writable")
    parent = path.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise refuse(f"{str(parent)!r} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK) or not _can_create_in(parent):
        raise refuse(f"the folder {str(parent)!r} is not writable")
    return path


def _can_create_in(folder: Path) -> bool:
    """Whether a file can be made in ``folder`` (made and removed at once; catches what
    permission bits do not show: read-only mounts, special file systems, root)."""
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".tetherdyn-probe-"):
            return True
    except OSError:
        return False


@contextlib.contextmanager
def about_option(option: str, value: Any = None) -> Iterator[None]:
    """A ValueError or ScenarioError that the library raises about a value the user gave on the
    command line becomes a ScenarioError naming the option (and the value): bad input, exit 2."""
    try:
        yield
    except (ValueError, ScenarioError) as exc:
        given = "" if value is None else f" = {value}"
        raise ScenarioError(f"{option}{given}: {exc}") from None
