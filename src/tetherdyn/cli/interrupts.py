"""Ctrl-C and SIGTERM while a command runs: they stop it, even where library code swallows them.

:func:`watch` (around every command, in :func:`tetherdyn.cli.main`) turns both signals into a
KeyboardInterrupt and remembers that one came. Python drops a KeyboardInterrupt raised in some
places (an import lock's weakref callback, a ``__del__``: "Exception ignored in ..."), and one
raised inside a third-party import can leave a half-initialised module behind. So the signal is
sticky: :func:`check`, called by the progress reporters between chunks of work and by commands
before they write a result, raises it again, and ``main`` reports any error that follows a
signal as the interruption it is (exit 128 + the signal), not as a bug.

:func:`deferred` holds the signals while a command loads its libraries; at the end of the block
the first one acts as it would have, at most the import time later.
"""
from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager

HELD = (signal.SIGINT, signal.SIGTERM)

_received: list[signal.Signals] = []  # the signals that came while :func:`watch` was active


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _interrupt(signum, frame):
    _received.append(signal.Signals(signum))
    raise KeyboardInterrupt


def _quiet_about_interrupts(default):
    """An unraisable hook that drops the KeyboardInterrupt of a signal already recorded (it
    is raised again by :func:`check`) and passes anything else to ``default``."""
    def hook(unraisable):
        if _received and isinstance(unraisable.exc_value, KeyboardInterrupt):
            return
        default(unraisable)
    return hook


@contextmanager
def watch() -> Iterator[list[signal.Signals]]:
    """Inside the block SIGINT and SIGTERM raise KeyboardInterrupt and are recorded in the
    list yielded (empty until one comes); outside the main thread, where no handler can be
    set, the block runs as it is. The record is cleared on leaving."""
    _received.clear()
    if not _in_main_thread():
        yield _received
        return
    previous = {sig: signal.signal(sig, _interrupt) for sig in HELD}
    hook = sys.unraisablehook
    sys.unraisablehook = _quiet_about_interrupts(hook)
    try:
        yield _received
    finally:
        sys.unraisablehook = hook
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        _received.clear()


def check() -> None:
    """Raise KeyboardInterrupt if a signal came under :func:`watch` (in the main thread; in
    another thread it does nothing, as the signal is the main thread's to act on)."""
    if _received and _in_main_thread():
        raise KeyboardInterrupt


@contextmanager
def deferred() -> Iterator[None]:
    """Record SIGINT/SIGTERM inside the block; re-raise the first one after it (outside the
    main thread the block runs as it is)."""
    if not _in_main_thread():
        yield
        return
    pending: list[int] = []

    def hold(signum, frame):
        pending.append(signum)

    previous = {sig: signal.signal(sig, hold) for sig in HELD}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if pending:
        signal.raise_signal(pending[0])
