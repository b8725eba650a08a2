"""Ctrl-C while a command loads its libraries is held to the end of the loading, then acts
as it would have (tetherdyn.cli.interrupts)."""
from __future__ import annotations

import signal
import threading

import pytest

from tetherdyn.cli import interrupts


@pytest.fixture(autouse=True)
def _main_thread():
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signal handlers can only be set in the main thread")


def test_a_held_interrupt_is_raised_after_the_block():
    before = signal.getsignal(signal.SIGINT)
    reached = []
    with pytest.raises(KeyboardInterrupt):
        with interrupts.deferred():
            signal.raise_signal(signal.SIGINT)
            reached.append("the rest of the block ran")
    assert reached and signal.getsignal(signal.SIGINT) is before


def test_a_held_sigterm_reaches_the_handler_in_force_before():
    seen = []
    previous = signal.signal(signal.SIGTERM, lambda signum, frame: seen.append(signum))
    try:
        with interrupts.deferred():
            signal.raise_signal(signal.SIGTERM)
            assert seen == []
        assert seen == [signal.SIGTERM]
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_nothing_happens_without_a_signal():
    with interrupts.deferred():
        pass
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
