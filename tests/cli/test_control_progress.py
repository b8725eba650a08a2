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
             if "plant " not in line]
    assert names == ["steady state", "linearisation", "LQR design (Riccati)", "margins",
                     "linear gust responses", "robustness on the off-nominal plants"]
    n_plants = 1 + sum(len(values) for *_, values in CASES)
    plants = [line for line in lines if "plant " in line]
    assert len(plants) == n_plants
    assert f"plant {n_plants}/{n_plants}" in plants[-1] and "plant 1/" in plants[0]
    assert all(" s left" in line for line in plants[1:])  # the time left, once a plant is done
    assert all(re.search(r"\(\d+\.\d s so far\)$", line) for line in phases)
    assert lines[-1].startswith("tetherdyn: done in ")
    assert len({row["case"] for row in doc["robustness"]}) == 1 + len(CASES)
