"""The ``tetherdyn`` command line: parse, call the library, print or write.

Each subcommand is one function ``cmd_NAME(args) -> int`` registered with :func:`command`,
together with a small function that adds its arguments. Adding a command is adding those two
functions, here or in a module of :mod:`tetherdyn.cli.commands` (imported when the parser is
built); :func:`build_parser` and :func:`main` need no change.

Heavy modules (numpy, xarray, the simulator, matplotlib) are imported inside the command
functions, so ``tetherdyn --help`` and ``tetherdyn scenarios`` start quickly.

Exit codes (mapped in one place, :data:`EXIT_CODES` and :func:`main`): 0 success; 1 a physics
failure (:class:`~tetherdyn.errors.IntegrationError`, a steady state that does not converge);
2 bad input (:class:`~tetherdyn.errors.ScenarioError`, unknown command or option, an output
path that cannot be written, a file that cannot be read); 3 an internal error, i.e. a bug in
tetherdyn (any other exception; ``--traceback`` or ``TETHERDYN_TRACEBACK=1`` shows its
traceback); 130 interrupted (Ctrl-C). Messages go to stderr, one line each, no traceback.
Every output path is checked (:func:`check_output`) before any computing starts.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

from tetherdyn.errors import IntegrationError, ScenarioError

PROG = "tetherdyn"
EXIT_CODES = ((ScenarioError, 2), (IntegrationError, 1), (OSError, 2))  # the first match counts
EXIT_INTERNAL = 3  # an exception tetherdyn did not raise on purpose: a bug
EXIT_INTERRUPTED = 130
TRACEBACK_ENV = "TETHERDYN_TRACEBACK"


# --------------------------------------------------------------------------- registry
@dataclass(frozen=True)
class Command:
    name: str
    help: str
    run: Callable[[argparse.Namespace], int]
    add_arguments: Callable[[argparse.ArgumentParser], None]
    json_option: bool = True


COMMANDS: dict[str, Command] = {}


def command(
    name: str,
    help: str,
    arguments: Callable[[argparse.ArgumentParser], None] = lambda p: None,
    *,
    json_option: bool = True,
) -> Callable[[Callable[[argparse.Namespace], int]], Callable[[argparse.Namespace], int]]:
    """Register ``cmd_NAME(args) -> int`` as subcommand ``name``; ``arguments(parser)`` adds
    its options. Every command gets ``--json`` unless ``json_option`` is False."""

    def register(func: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
        if name in COMMANDS:
            raise ValueError(f"command {name!r} registered twice")
        COMMANDS[name] = Command(name, help, func, arguments, json_option)
        return func

    return register


# --------------------------------------------------------------------------- shared helpers
def add_scenario_arguments(p: argparse.ArgumentParser, duration: bool = False) -> None:
    """SCENARIO plus ``--set KEY=VALUE`` (and ``--duration S``): for every command that loads one."""
    p.add_argument(
        "scenario", metavar="SCENARIO", help="built-in name (see `tetherdyn scenarios`) or path to a TOML file"
    )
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


def announce_compile(kernels: Sequence[tuple[str, str]]) -> None:
    """Say on stderr, before the work starts, that the ``kernels`` must be compiled first
    (an empty or stale numba cache; :mod:`tetherdyn.jit_cache`); silent when they are cached."""
    from tetherdyn.jit_cache import compile_notice

    notice = compile_notice(kernels)
    if notice is not None:
        print(f"{PROG}: {notice}", file=sys.stderr, flush=True)


class Phases:
    """Progress of a command made of phases: ``phase(text)`` prints one line on stderr as
    each starts (``tetherdyn: [i] text (t s so far)``), so that no phase runs unannounced."""

    def __init__(self) -> None:
        self.started = time.perf_counter()
        self.count = 0

    def __call__(self, text: str) -> None:
        self.count += 1
        self.detail(text)

    def detail(self, text: str) -> None:
        """A step inside the current phase."""
        print(f"{PROG}: [{self.count}] {text} ({time.perf_counter() - self.started:.1f} s so far)",
              file=sys.stderr, flush=True)

    def done(self) -> None:
        print(f"{PROG}: done in {time.perf_counter() - self.started:.1f} s", file=sys.stderr, flush=True)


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
    from tetherdyn.scenarios.schema import NAME_PATTERN, NAME_RULE

    if not NAME_PATTERN.fullmatch(stem):
        raise ScenarioError(f"name = {stem!r}: must be {NAME_RULE}")
    return Path("results") / f"{stem}{suffix}"


NAME_MAX = 255  # bytes per path component on the usual file systems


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


def print_json(doc: Any) -> None:
    """Write ``doc`` as JSON to stdout (numpy scalars and arrays, paths and enums converted)."""

    def default(obj: Any) -> Any:
        if hasattr(obj, "tolist"):  # numpy arrays and scalars
            return obj.tolist()
        if hasattr(obj, "value") and not callable(obj.value):  # enums
            return obj.value
        return str(obj)

    json.dump(doc, sys.stdout, indent=2, default=default)
    sys.stdout.write("\n")


def _fmt_number(value: Any) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    return f"{value:.6g}"


class _Progress:
    """``callback(t, t_end)`` for ``simulate``: a tqdm bar in simulated seconds on stderr."""

    def __init__(self, enabled: bool, label: str):
        self.enabled = enabled
        self.label = label
        self.bar = None

    def __call__(self, t: float, t_end: float) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(
                total=float(t_end),
                desc=self.label,
                unit="s",
                file=sys.stderr,
                dynamic_ncols=True,
                mininterval=0.5,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s [{elapsed}<{remaining}]",
            )
        self.bar.total = float(t_end)
        step = min(float(t), float(t_end)) - self.bar.n
        if step > 0:
            self.bar.update(step)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


# --------------------------------------------------------------------------- scenarios
def _scenarios_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "action", nargs="?", choices=("list", "show"), default="list", help="list (default) or show NAME"
    )
    p.add_argument("name", nargs="?", metavar="NAME", help="built-in scenario to show")


@command("scenarios", "list the built-in scenarios, or show one as shipped", _scenarios_arguments)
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
    # show
    if args.name is None:
        names = ", ".join(n for n, _ in list_builtin())
        raise ScenarioError("`tetherdyn scenarios show` needs a NAME", [f"built-in scenarios: {names}"])
    text = builtin_text(args.name)
    if args.json:
        print_json({"name": args.name, "toml": text})
    else:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
    return 0


# --------------------------------------------------------------------------- run
def _run_arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_arguments(p, duration=True)
    p.add_argument(
        "--out", type=output_path, metavar="FILE", help="netCDF result file (default: results/<scenario name>.nc)"
    )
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


@command("run", "integrate a scenario in time and write the result (netCDF)", _run_arguments)
def cmd_run(args: argparse.Namespace) -> int:
    """Run the scenario; a failed run writes its partial result to FILE's stem + '.failed.nc'
    (an earlier good FILE is kept); a completed one removes the checkpoint and that file."""
    if args.checkpoint_interval is not None:
        args.overrides = [*args.overrides, f"simulation.checkpoint_interval={args.checkpoint_interval!r}"]
    scenario = load_from_args(args)
    out: Path = check_output("--out", args.out or default_output(scenario.name, ".nc"),
                             default=args.out is None)

    from tetherdyn.control.run_scenario import run
    from tetherdyn.io.checkpoint import checkpoint_path, failed_path, read_checkpoint
    from tetherdyn.io.results import write_dataset
    from tetherdyn.jit_cache import CHAIN_KERNELS, RUN_KERNELS
    from tetherdyn.scenarios.loader import scenario_to_toml
    from tetherdyn.scenarios.schema import TetherModel

    announce_compile(CHAIN_KERNELS if scenario.tether.model is TetherModel.inextensible else RUN_KERNELS)

    checkpoint = checkpoint_path(out)
    resume = read_checkpoint(checkpoint, scenario_to_toml(scenario)) if args.resume else None
    progress = _Progress(enabled=not args.no_progress, label=scenario.name)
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
    if result is not None and getattr(result, "dataset", None) is not None:
        written = write_dataset(result.dataset, failed_path(out) if failure is not None else out)
        if failure is None:
            failed_path(out).unlink(missing_ok=True)
            checkpoint.unlink(missing_ok=True)

    summary = dict(getattr(result, "summary", None) or {})
    warnings = summary.pop("warnings", [])
    status = "failed" if failure is not None else getattr(result, "status", "completed")
    message = str(failure) if failure is not None else getattr(result, "message", "")
    solver = summary.get("solver") or _dataset_attr(result, "solver_method") or scenario.simulation.solver.value

    if args.json:
        print_json(
            {
                "scenario": scenario.name,
                "status": status,
                "message": message,
                "solver": solver,
                "wall_time_s": wall,
                "output": str(written) if written else None,
                "warnings": warnings,
                "summary": summary,
            }
        )
    else:
        rows = [
            ("scenario", scenario.name),
            ("status", status + (f": {message}" if message and status != "completed" else "")),
            ("solver", solver),
            ("wall time", f"{wall:.3g} s"),
        ]
        rows += [(k, _fmt_number(v)) for k, v in summary.items() if k not in ("solver", "wall_time_s")]
        rows += [("warning", w) for w in warnings]
        rows.append(("written", str(written) if written else "nothing (no result)"))
        width = max(len(k) for k, _ in rows)
        for key, value in rows:
            print(f"{key:<{width}}  {value}")
    for w in warnings:
        print(f"{PROG}: warning: {w}", file=sys.stderr)
    if failure is not None or status == "failed":
        print(f"{PROG}: error: {message or 'integration failed'}", file=sys.stderr)
        return 1
    return 0


def _dataset_attr(result: Any, name: str) -> Any:
    dataset = getattr(result, "dataset", None)
    attrs = getattr(dataset, "attrs", None) or {}
    return attrs.get(name)


# --------------------------------------------------------------------------- plot
def _plot_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", type=Path, metavar="FILE", help="netCDF result of `tetherdyn run`")
    p.add_argument(
        "--out", type=output_path, metavar="DIR",
        help="folder for the figures (default: FILE's stem + '_plots', next to FILE)",
    )
    p.add_argument("--times", type=float, nargs="+", metavar="T", help="times [s] for the snapshot plots")
    p.add_argument("--animate", nargs="?", const=True, type=Path, metavar="FILE", help="also an animation (.gif, or .mp4 with imageio-ffmpeg; default DIR/animation.gif)")


@command("plot", "plot a result file (figures into a folder)", _plot_arguments)
def cmd_plot(args: argparse.Namespace) -> int:
    source: Path = args.file
    if not source.is_file():
        raise ScenarioError(f"result file {str(source)!r} not found")
    outdir = check_output("--out", args.out or source.with_name(source.stem + "_plots"), folder=True,
                          default=args.out is None)

    from tetherdyn.plotting.run import plot_run, read_result, select_time_indices

    ds = read_result(source)
    if args.times is not None:
        try:
            select_time_indices(ds["time"].values, args.times)
        except ValueError as exc:
            raise ScenarioError(f"--times: {exc}") from None
    files = plot_run(ds, outdir, times=args.times, animate=args.animate)
    if args.json:
        print_json({"source": str(source), "outdir": str(outdir), "files": [str(f) for f in files]})
    else:
        for f in files:
            print(f)
    return 0


# --------------------------------------------------------------------------- main
class _Formatter(argparse.HelpFormatter):
    """Help layout that keeps command names and their help on one line (argparse counts the
    sub-command names two columns short, so long names would wrap)."""

    def __init__(self, prog: str):
        super().__init__(prog, max_help_position=28)

    def add_argument(self, action: argparse.Action) -> None:
        super().add_argument(action)
        if isinstance(action, argparse._SubParsersAction) and hasattr(self, "_action_max_length"):
            self._action_max_length += 2




def load_command_modules() -> None:
    """Import every module of :mod:`tetherdyn.cli.commands` so that each registers its command.

    Those modules must keep their heavy imports inside the command functions (like this
    file) so that building the parser stays fast."""
    import importlib
    import pkgutil

    try:
        package = importlib.import_module("tetherdyn.cli.commands")
    except ModuleNotFoundError as exc:
        if exc.name != "tetherdyn.cli.commands":
            raise
        return
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if not info.name.startswith("_"):
            importlib.import_module(f"{package.__name__}.{info.name}")


def build_parser() -> argparse.ArgumentParser:
    from tetherdyn import __version__

    load_command_modules()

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
    for cmd in COMMANDS.values():
        p = sub.add_parser(
            cmd.name, help=cmd.help, description=cmd.help, formatter_class=_Formatter
        )
        cmd.add_arguments(p)
        p.add_argument("--traceback", action="store_true", default=argparse.SUPPRESS,
                       help="show the traceback of an internal error")
        if cmd.json_option:
            p.add_argument("--json", action="store_true", help="machine-readable output on stdout")
        p.set_defaults(_command=cmd)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the CLI with ``argv`` (default ``sys.argv[1:]``); returns the exit code
    (module docstring). The one place where exceptions become exit codes."""
    args = None
    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help, --version, usage errors (argparse exits 2)
            return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
        if not hasattr(args, "json"):
            args.json = False
        return args._command.run(args)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:  # noqa: BLE001 (every exception ends here, as an exit code)
        for kind, code in EXIT_CODES:
            if isinstance(exc, kind):
                print(f"{PROG}: error: {_os_error_text(exc) if kind is OSError else exc}",
                      file=sys.stderr)
                return code
        print(f"{PROG}: internal error (a bug in tetherdyn): {type(exc).__name__}: {exc}",
              file=sys.stderr)
        if getattr(args, "traceback", False) or os.environ.get(TRACEBACK_ENV, "") not in ("", "0"):
            import traceback

            traceback.print_exc()
        else:
            print(f"{PROG}: rerun with --traceback (or {TRACEBACK_ENV}=1) to see where; "
                  "please report it", file=sys.stderr)
        return EXIT_INTERNAL


def _os_error_text(exc: OSError) -> str:
    """``cannot read or write 'FILE': reason`` for a file-system error."""
    where = f" {str(exc.filename)!r}" if exc.filename else ""
    return f"cannot read or write{where}: {exc.strerror or exc}"
