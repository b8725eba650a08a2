"""`tetherdyn control` announces each phase and each off-nominal plant on stderr (issue 16
target 3: no phase runs unannounced), and its report on stdout is unchanged by that."""
from __future__ import annotations

import json
import re

from tetherdyn.cli import main
from tetherdyn.control.robustness import CASES


def test_control_robustness_prints_a_line_per_phase_and_plant(tmp_path, capsys):
    argv = ["control", "vhatb-ship", "--set", "tether.elements=6", "--robustness", "--json",
            "--out", str(tmp_path / "K.nc")]
    assert main(argv) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)  # stdout is the report alone
    lines = captured.err.splitlines()
    phases = [line for line in lines if re.match(r"tetherdyn: \[\d\] ", line)]
    names = [re.sub(r"^tetherdyn: \[\d\] | \(\d+\.\d s so far\)$", "", line) for line in phases
             if "plant " not in line and "still working" not in line]
    assert names == ["steady state", "linearisation", "LQR design (Riccati)", "margins",
                     "linear gust responses", "robustness on the off-nominal plants"]
    n_plants = 1 + sum(len(values) for *_, values in CASES)
    plants = [line for line in lines if "plant " in line and "still working" not in line]
    assert len(plants) == n_plants
    assert f"plant {n_plants}/{n_plants}" in plants[-1] and "plant 1/" in plants[0]
    assert all(" s left" in line for line in plants[1:])  # the time left, once a plant is done
    assert all(re.search(r"\(\d+\.\d s so far\)$", line) for line in phases)
    assert lines[-1].startswith("tetherdyn: done in ")
    assert len({row["case"] for row in doc["robustness"]}) == 1 + len(CASES)


def test_a_silent_phase_says_it_is_still_working(monkeypatch, capsys):
    """A phase silent for HEARTBEAT s prints a 'still working' line (issue 16: no command
    silent for more than 2 s); after the block, no more lines."""
    import time

    from tetherdyn.cli import progress

    monkeypatch.setattr(progress, "HEARTBEAT", 0.2)
    monkeypatch.setattr(progress, "BAR_INTERVAL", 0.05)
    with progress.Phases() as phase:
        phase("a long solve")
        time.sleep(0.7)
    time.sleep(0.3)
    lines = capsys.readouterr().err.splitlines()
    beats = [line for line in lines if "a long solve: still working" in line]
    assert 2 <= len(beats) <= 4, lines
    assert lines[-1] == beats[-1]  # nothing printed after the block ended
