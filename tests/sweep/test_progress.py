"""The runs' progress (tetherdyn.sweep.execute.Progress, also the study's): never silent for
long, in a log (a line at least every interval) as on a terminal (the bar's clock redrawn)."""
from __future__ import annotations

import threading
import time

from tetherdyn.sweep import execute


def test_a_log_gets_a_line_every_interval_while_no_run_finishes(monkeypatch, capsys):
    monkeypatch.setattr(execute, "TICK", 0.02)
    bar = execute.Progress(10, enabled=True, interval=0.1, label="runs")
    time.sleep(0.55)  # no run finishes: the clock thread still reports
    quiet = capsys.readouterr().err.splitlines()
    bar.update("a")
    bar.close()
    end = capsys.readouterr().err.splitlines()
    assert len(quiet) >= 3 and all(line.startswith("tetherdyn: runs: 0/10 runs") for line in quiet)
    assert end[-1].startswith("tetherdyn: runs: 1/10 runs")
    time.sleep(0.2)
    assert capsys.readouterr().err == ""  # closed: no more lines, the clock thread joined


def test_disabled_progress_writes_nothing_and_starts_no_thread(capsys):
    before = threading.active_count()
    bar = execute.Progress(3, enabled=False)
    assert threading.active_count() == before
    bar.update()
    bar.close()
    assert capsys.readouterr().err == ""


def test_updates_from_several_threads_are_all_counted():
    bar = execute.Progress(None, enabled=True, interval=1e9)
    workers = [threading.Thread(target=lambda: [bar.update() for _ in range(500)]) for _ in range(4)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    bar.close()
    assert bar.count == 2000


def test_closing_does_not_wait_on_a_bar_lock_left_held(monkeypatch):
    """On a terminal the clock redraws a tqdm bar; a Ctrl-C inside tqdm's write lock leaves it
    held by the reporting thread, and close() must not wait for the clock for ever. That thread
    is played by ``owner`` so that a hang fails the test instead of the suite."""
    import io  # noqa: PLC0415
    import sys  # noqa: PLC0415

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr(sys, "stderr", Terminal())
    monkeypatch.setattr(execute, "TICK", 0.05)
    progress = execute.Progress(10, enabled=True, label="runs")
    assert progress.bar is not None

    def owner():
        progress.bar._lock.acquire()  # what the interrupted acquire leaves behind
        time.sleep(0.3)  # the clock is now blocked on it
        progress.close()

    thread = threading.Thread(target=owner, daemon=True)
    thread.start()
    thread.join(timeout=30)
    assert not thread.is_alive(), "close() waits for ever on the clock"
