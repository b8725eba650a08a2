"""Commands say what they are doing before the slow parts (issue 16 target 3): a run's bar is
drawn before the solver loads and keeps its clock running, and steady, modes and linearize
announce their phases on stderr, stdout unchanged."""
from __future__ import annotations

import json
import re
import time

from tetherdyn.cli import main, progress


def test_a_run_bar_is_drawn_at_start_and_redrawn_until_the_first_report(monkeypatch, capsys):
    monkeypatch.setattr(progress, "BAR_INTERVAL", 0.05)
    bar = progress.RunProgress(enabled=True, label="case")
    bar.start(60.0)
    time.sleep(0.5)
    before = capsys.readouterr().err
    bar(30.0, 60.0)
    bar.close()
    after = capsys.readouterr().err
    assert before.count("case:   0%") >= 4  # redrawn while nothing was reported
    assert "30.0/60.0 s" in after
    time.sleep(0.2)
    assert capsys.readouterr().err == ""  # no redraws once closed


def test_no_bar_without_progress(capsys):
    bar = progress.RunProgress(enabled=False, label="case")
    bar.start(60.0)
    bar(30.0, 60.0)
    bar.say("a notice")
    bar.close()
    assert capsys.readouterr().err == "tetherdyn: a notice\n"


def _phases(err: str) -> list[str]:
    return [re.sub(r"^tetherdyn: \[\d\] | \(\d+\.\d s so far\)$", "", line)
            for line in err.splitlines()
            if re.match(r"tetherdyn: \[\d\] ", line) and "still working" not in line]


def test_steady_modes_and_linearize_announce_their_phases(tmp_path, capsys):
    assert main(["steady", "lab-balloon", "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["converged"] is True
    assert _phases(err) == ["loading the model and solver", "steady state"]

    assert main(["modes", "lab-balloon", "--wind", "design", "--json"]) == 0
    out, err = capsys.readouterr()
    assert "design wind" in json.loads(out)
    assert _phases(err) == ["loading the model and solver", "steady state and modes, design wind"]

    assert main(["linearize", "lab-balloon", "--json", "--out", str(tmp_path / "lin.nc")]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["method"] == "closed-form"
    assert _phases(err) == ["loading the model and solver", "steady state",
                            "linearisation (closed-form)"]


def test_a_phase_with_a_bar_of_its_own_has_no_heartbeat(monkeypatch, capsys):
    """A silent phase says it is still working every HEARTBEAT s; one that draws its own bar
    (the study's runs) does not write over it, until the next phase starts."""
    monkeypatch.setattr(progress, "BAR_INTERVAL", 0.02)
    monkeypatch.setattr(progress, "HEARTBEAT", 0.05)
    with progress.Phases() as phase:
        phase("silent part")
        time.sleep(0.3)
        silent = capsys.readouterr().err
        phase("runs", bar=True)
        time.sleep(0.3)
        barred = capsys.readouterr().err
        phase("report")
        time.sleep(0.3)
        after = capsys.readouterr().err
    assert silent.count("silent part: still working") >= 2
    assert barred.count("\n") == 1 and "[2] runs" in barred
    assert "report: still working" in after


def test_closing_the_bar_does_not_wait_on_a_write_lock_left_held():
    """A Ctrl-C that lands inside tqdm's write lock (two Python-level acquires) leaves it held by
    the thread that drew the bar; the ticker then waits on it for ever, and close() must not
    join it for ever (this hung `run` after SIGINT in CI). The drawing thread is played by
    ``owner`` so that a hang fails the test instead of the suite."""
    import threading  # noqa: PLC0415

    bar = progress.RunProgress(enabled=True, label="case")

    def owner():
        bar.start(10.0)
        bar.bar._lock.acquire()  # what the interrupted acquire leaves behind
        time.sleep(2 * progress.BAR_INTERVAL)  # the ticker is now blocked on the lock
        bar.close()

    thread = threading.Thread(target=owner, daemon=True)
    thread.start()
    thread.join(timeout=30)
    assert not thread.is_alive(), "close() waits for ever on the ticker"
    assert bar.bar is None
