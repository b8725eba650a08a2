"""Ctrl-C and SIGTERM held back while a command loads its libraries.

A KeyboardInterrupt raised inside a third-party import can be swallowed there (the command
then runs to its end) or leave a half-initialised module behind (an internal error later).
Inside :func:`deferred` the signal is only recorded; at the end of the block it is raised
again under the handlers in force before it, so the command stops as it would have, at most
the import time later.
"""
from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

HELD = (signal.SIGINT, signal.SIGTERM)


@contextmanager
def deferred() -> Iterator[None]:
    """Record SIGINT/SIGTERM inside the block; re-raise the first one after it (outside the
    main thread, where no handler can be set, the block runs as it is)."""
    if threading.current_thread() is not threading.main_thread():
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
