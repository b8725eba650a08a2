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


def test_a_swallowed_interrupt_acts_at_the_next_check():
    """Library code that drops the KeyboardInterrupt (an import lock's callback does) does not
    end the signal: check() raises it again, and the unraisable report is silenced."""
    with interrupts.watch() as received:
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            pass  # swallowed, as "Exception ignored in ..." would
        assert received == [signal.SIGINT]
        with pytest.raises(KeyboardInterrupt):
            interrupts.check()
    interrupts.check()  # outside a command nothing is pending any more
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_an_error_in_the_wake_of_a_signal_exits_as_interrupted(monkeypatch, capsys):
    """A command that fails because a signal broke a module half-way (an AttributeError, say)
    ends with 130 and 'interrupted', not as an internal error; one that swallowed the signal
    and finished ends with 130 too."""
    from tetherdyn.cli import main, registry

    registry.load_command_modules()
    monkeypatch.setattr(registry, "COMMANDS", dict(registry.COMMANDS))

    def interrupted_then(outcome):
        def run(args):
            try:
                signal.raise_signal(signal.SIGINT)
            except KeyboardInterrupt:
                pass
            return outcome()
        return run

    def broken():
        raise AttributeError("partially initialized module")

    registry.command("broken-by-signal", "fails after a swallowed signal")(interrupted_then(broken))
    registry.command("finished-despite-signal", "ends after a swallowed signal")(
        interrupted_then(lambda: 0))
    assert main(["broken-by-signal"]) == 130
    assert main(["finished-despite-signal"]) == 130
    err = capsys.readouterr().err
    assert err.count("interrupted by SIGINT") == 2 and "internal error" not in err
