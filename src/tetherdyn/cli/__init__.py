"""The ``tetherdyn`` command line: :func:`main`, the one place where outcomes become exit codes.

The package: :mod:`~tetherdyn.cli.registry` (the ``@command`` decorator),
:mod:`~tetherdyn.cli.parser` (argparse, built from the registry), :mod:`~tetherdyn.cli.options`
(the scenario and output-path options), :mod:`~tetherdyn.cli.format` (what is printed),
:mod:`~tetherdyn.cli.progress` (progress on stderr) and one module per command in
:mod:`tetherdyn.cli.commands`.

Exit codes, by the class of what ended the command (:data:`EXIT_CODES`, the most specific
class in the exception's MRO counts): 0 success; 1 a computation gave no result (any
:class:`~tetherdyn.errors.TetherdynError`, e.g. a failed integration; a command also returns 1
when it finished but its result failed, e.g. a steady state that does not converge); 2 bad input
(:class:`~tetherdyn.errors.ScenarioError` and its subclasses, unknown command or option, a file
that cannot be read or written); 3 an internal error, i.e. a bug in tetherdyn (any other
exception; ``--traceback`` or ``TETHERDYN_TRACEBACK=1`` shows its traceback); 128 + the signal
when interrupted (130 Ctrl-C, 143 SIGTERM). Messages go to stderr, one line each, no traceback.
"""
from __future__ import annotations

import os
import signal
from typing import Optional, Sequence

from tetherdyn.cli import interrupts
from tetherdyn.cli.format import say
from tetherdyn.cli.parser import TRACEBACK_ENV, build_parser
from tetherdyn.errors import ScenarioError, TetherdynError

# The commands' dense linear algebra (eigenvalues, Riccati, matrix exponentials) is on matrices
# of a few hundred rows, where BLAS threads cost more than they give (``tetherdyn modes vhatb``:
# 4.7 s -> 3.6 s of CPU with one thread); set before numpy loads, a user's own setting wins.
BLAS_THREADS = {"OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_INTERNAL = 3  # an exception tetherdyn did not raise on purpose: a bug
EXIT_CODES: dict[type, int] = {
    TetherdynError: EXIT_FAILED,
    ScenarioError: EXIT_BAD_INPUT,
    OSError: EXIT_BAD_INPUT,
}


def exit_code(exc: BaseException) -> int:
    """The exit code of ``exc``: that of the first class of its MRO in :data:`EXIT_CODES`
    (so a new subclass inherits its parent's), else :data:`EXIT_INTERNAL`."""
    for kind in type(exc).__mro__:
        if kind in EXIT_CODES:
            return EXIT_CODES[kind]
    return EXIT_INTERNAL


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the CLI with ``argv`` (default ``sys.argv[1:]``); returns the exit code (module
    docstring). A KeyboardInterrupt's message, if any, says what was kept."""
    for name, value in BLAS_THREADS.items():
        os.environ.setdefault(name, value)
    args = None
    with interrupts.watch() as received:
        try:
            parser = build_parser()
            try:
                args = parser.parse_args(argv)
            except SystemExit as exc:  # --help, --version, usage errors (argparse exits 2)
                return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else EXIT_BAD_INPUT)
            if not hasattr(args, "json"):
                args.json = False
            code = args._command.run(args)
            interrupts.check()  # a signal swallowed on the way (tetherdyn.cli.interrupts)
            return code
        except KeyboardInterrupt as exc:
            sig = received[0] if received else signal.SIGINT
            say(f"interrupted by {sig.name}" + (f": {exc}" if str(exc) else ""))
            return 128 + sig
        except Exception as exc:  # noqa: BLE001 (every exception ends here, as an exit code)
            if received:  # an error in the wake of a signal (e.g. a half-loaded module)
                say(f"interrupted by {received[0].name}")
                return 128 + received[0]
            code = exit_code(exc)
            if code != EXIT_INTERNAL:
                say(f"error: {_os_error_text(exc) if isinstance(exc, OSError) else exc}")
                return code
            say(f"internal error (a bug in tetherdyn): {type(exc).__name__}: {exc}")
            if getattr(args, "traceback", False) or os.environ.get(TRACEBACK_ENV, "") not in ("", "0"):
                import traceback

                traceback.print_exc()
            else:
                say(f"rerun with --traceback (or {TRACEBACK_ENV}=1) to see where; please report it")
            return EXIT_INTERNAL


def _os_error_text(exc: OSError) -> str:
    """``cannot read or write 'FILE': reason`` for a file-system error."""
    where = f" {str(exc.filename)!r}" if exc.filename else ""
    return f"cannot read or write{where}: {exc.strerror or exc}"
